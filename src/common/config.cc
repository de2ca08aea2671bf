#include "colonsim/common/config.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <sstream>

#include "colonsim/common/error.h"

namespace colonsim {

namespace {

// "= v is out of range [lo, hi]", the problem of a value outside its bounds
template <class T, class U>
std::string OutOfRange(T v, U lo, U hi) {
  std::ostringstream s;
  s << "= " << v << " is out of range [" << lo << ", " << hi << "]";
  return s.str();
}

// the whole scalar as a decimal integer that fits in T; yaml-cpp's own
// conversion would read 010 as octal and wrap a negative value round into an
// unsigned one
template <class T>
bool ParseDecimal(const YAML::Node& node, T* v) {
  if (!node.IsScalar()) return false;
  const std::string& text = node.Scalar();
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), *v);
  return ec == std::errc() && end == text.data() + text.size();
}

}  // namespace

struct Config::Impl {
  YAML::Node node;
};

Config::Config() : Config(std::make_shared<Impl>(), "<defaults>") {}

Config::Config(std::shared_ptr<Impl> impl, std::string where)
    : impl_(std::move(impl)),
      where_(std::move(where)),
      used_(std::make_shared<std::set<std::string>>()),
      children_(std::make_shared<std::vector<Config>>()) {}

Config Config::LoadFile(const std::string& path) {
  auto impl = std::make_shared<Impl>();
  try {
    impl->node = YAML::LoadFile(path);
  } catch (const YAML::BadFile&) {
    throw colonsim::Error("config " + path + ": cannot open the file (check the path)");
  } catch (const YAML::Exception& e) {
    throw colonsim::Error("config " + path + ": not valid YAML: " + e.what());
  }
  if (!impl->node.IsNull() && !impl->node.IsMap())
    throw colonsim::Error("config " + path + ": the top level must be a map of keys");
  return Config(impl, path);
}

Config Config::LoadString(const std::string& yaml, const std::string& origin) {
  auto impl = std::make_shared<Impl>();
  try {
    impl->node = YAML::Load(yaml);
  } catch (const YAML::Exception& e) {
    throw colonsim::Error("config " + origin + ": not valid YAML: " + e.what());
  }
  return Config(impl, origin);
}

void Config::Error(const std::string& key, const std::string& problem) const {
  throw colonsim::Error("config " + where_ + ": key '" + key + "' " + problem);
}

bool Config::Has(const std::string& key) const {
  return impl_->node.IsMap() && impl_->node[key].IsDefined() && !impl_->node[key].IsNull();
}

double Config::GetDouble(const std::string& key, double fallback, double lo, double hi) const {
  used_->insert(key);
  if (!Has(key)) return fallback;
  double v;
  try {
    v = impl_->node[key].as<double>();
  } catch (const YAML::Exception&) {
    Error(key, "must be a number");
  }
  if (!std::isfinite(v) || v < lo || v > hi) {
    std::ostringstream s;
    s << "= " << v << " is out of range [" << lo << ", " << hi << "]";
    Error(key, s.str());
  }
  return v;
}

int Config::GetInt(const std::string& key, int fallback, int lo, int hi) const {
  used_->insert(key);
  if (!Has(key)) return fallback;
  long long v;
  try {
    v = impl_->node[key].as<long long>();
  } catch (const YAML::Exception&) {
    Error(key, "must be an integer");
  }
  if (v < lo || v > hi) Error(key, OutOfRange(v, lo, hi));
  return static_cast<int>(v);
}

int64_t Config::GetInt64(const std::string& key, int64_t fallback, int64_t lo, int64_t hi) const {
  used_->insert(key);
  if (!Has(key)) return fallback;
  int64_t v = fallback;
  if (!ParseDecimal(impl_->node[key], &v))
    Error(key, "must be an integer (digits only, e.g. 1500000, not 1.5e6)");
  if (v < lo || v > hi) Error(key, OutOfRange(v, lo, hi));
  return v;
}

uint64_t Config::GetUint64(const std::string& key, uint64_t fallback, uint64_t lo, uint64_t hi) const {
  used_->insert(key);
  if (!Has(key)) return fallback;
  uint64_t v = fallback;
  if (!ParseDecimal(impl_->node[key], &v))
    Error(key, "must be a non-negative integer (digits only, e.g. 1000, not 1e3)");
  if (v < lo || v > hi) Error(key, OutOfRange(v, lo, hi));
  return v;
}

bool Config::GetBool(const std::string& key, bool fallback) const {
  used_->insert(key);
  if (!Has(key)) return fallback;
  try {
    return impl_->node[key].as<bool>();
  } catch (const YAML::Exception&) {
    Error(key, "must be true or false");
  }
  return fallback;
}

std::string Config::GetString(const std::string& key, const std::string& fallback) const {
  used_->insert(key);
  if (!Has(key)) return fallback;
  if (!impl_->node[key].IsScalar()) Error(key, "must be a string");
  return impl_->node[key].as<std::string>();
}

std::string Config::GetChoice(const std::string& key, const std::string& fallback,
                              const std::vector<std::string>& choices) const {
  std::string v = GetString(key, fallback);
  if (std::find(choices.begin(), choices.end(), v) == choices.end()) {
    std::string all;
    for (const auto& c : choices) all += (all.empty() ? "" : ", ") + c;
    Error(key, "= '" + v + "' is not one of: " + all);
  }
  return v;
}

Config Config::Section(const std::string& key) const {
  used_->insert(key);
  auto impl = std::make_shared<Impl>();
  if (Has(key)) {
    if (!impl_->node[key].IsMap()) Error(key, "must be a map of keys");
    impl->node = impl_->node[key];
  }
  Config child(impl, where_ + (where_.find(':') == std::string::npos ? ": " : ".") + key);
  children_->push_back(child);
  return child;
}

std::vector<Config> Config::List(const std::string& key) const {
  used_->insert(key);
  std::vector<Config> out;
  if (!Has(key)) return out;
  const YAML::Node list = impl_->node[key];
  if (!list.IsSequence()) Error(key, "must be a list");
  for (size_t i = 0; i < list.size(); ++i) {
    if (!list[i].IsMap()) Error(key, "element " + std::to_string(i) + " must be a map of keys");
    auto impl = std::make_shared<Impl>();
    impl->node = list[i];
    Config child(impl, where_ + (where_.find(':') == std::string::npos ? ": " : ".") + key +
                           "[" + std::to_string(i) + "]");
    children_->push_back(child);
    out.push_back(child);
  }
  return out;
}

void Config::CheckAllUsed() const {
  if (impl_->node.IsMap()) {
    for (const auto& kv : impl_->node) {
      const std::string key = kv.first.as<std::string>();
      if (!used_->count(key)) {
        std::string known;
        for (const auto& k : *used_) known += (known.empty() ? "" : ", ") + k;
        throw colonsim::Error("config " + where_ + ": unknown key '" + key +
                              "' (known here: " + known + "; check the spelling)");
      }
    }
  }
  for (const auto& c : *children_) c.CheckAllUsed();
}

std::string Config::Dump() const {
  YAML::Emitter out;
  out << impl_->node;
  return out.c_str();
}

}  // namespace colonsim
