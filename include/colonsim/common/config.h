// Strict YAML configs: every key a module reads is declared where it is read,
// with its range; a key nobody read is an error (a typo must not
// silently fall back to a default). Not thread-safe, even for reads (reads
// record the key as used): read configs on one thread, hand structs to workers.
//
// Each module reads its section into its struct with `<module>::FromConfig(
// section)` (env::FromConfig and rl::FromConfig take the file's root); control,
// which has several, names them after the struct: control::RuleBasedFromConfig,
// OracleFromConfig, PolicyFromConfig, SupervisionFromConfig. The defaults are
// the structs' member initialisers, and the readers pass them as fallbacks.
#ifndef COLONSIM_COMMON_CONFIG_H_
#define COLONSIM_COMMON_CONFIG_H_

#include <cstdint>
#include <memory>
#include <set>
#include <string>
#include <vector>

namespace colonsim {

class Config {
 public:
  // an empty config: every Get returns its default
  Config();
  // parses a YAML file; throws Error naming the file on a missing file or bad YAML
  static Config LoadFile(const std::string& path);
  // parses YAML text (tests, inline overrides); `origin` names it in errors
  static Config LoadString(const std::string& yaml, const std::string& origin);

  // ---------------------------------- values ---------------------------------
  // each returns the key's value or `fallback` when absent; throws Error on a
  // wrong type or a value outside [lo, hi]
  double GetDouble(const std::string& key, double fallback, double lo, double hi) const;
  int GetInt(const std::string& key, int fallback, int lo, int hi) const;
  // 64-bit integers (seeds, step counts): the YAML scalar must be written as
  // an integer (no 1e6, no 1.5), so every value is read exactly
  int64_t GetInt64(const std::string& key, int64_t fallback, int64_t lo, int64_t hi) const;
  uint64_t GetUint64(const std::string& key, uint64_t fallback, uint64_t lo, uint64_t hi) const;
  bool GetBool(const std::string& key, bool fallback) const;
  std::string GetString(const std::string& key, const std::string& fallback) const;
  // a string that must be one of `choices`
  std::string GetChoice(const std::string& key, const std::string& fallback,
                        const std::vector<std::string>& choices) const;

  // ------------------------------- structure --------------------------------
  bool Has(const std::string& key) const;
  // a sub-section; absent -> empty config (all defaults)
  Config Section(const std::string& key) const;
  // the elements of a list of sections (e.g. curriculum stages)
  std::vector<Config> List(const std::string& key) const;
  // throws Error listing keys present in the file that no Get/Section read,
  // in this section and every section taken from it
  void CheckAllUsed() const;
  // the YAML text of this section as read (for summary.json / run folders)
  std::string Dump() const;
  // "file.yaml: env.reward" — for messages
  const std::string& where() const { return where_; }

 private:
  struct Impl;
  Config(std::shared_ptr<Impl> impl, std::string where);
  void Error(const std::string& key, const std::string& problem) const;
  std::shared_ptr<Impl> impl_;
  std::string where_;
  std::shared_ptr<std::set<std::string>> used_;
  std::shared_ptr<std::vector<Config>> children_;
};

}  // namespace colonsim

#endif  // COLONSIM_COMMON_CONFIG_H_
