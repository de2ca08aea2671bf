// colonsim's CSV files, read strictly: a header row naming the columns, then
// rows of exactly as many comma-separated fields (no quoting: the files hold
// numbers and plain names). Blank lines are skipped and a line's trailing CR
// is ignored. A number must fill its whole field. Every error names the
// file, the row (its line in the file) and the column, and ends with the
// caller's hint.
#ifndef COLONSIM_COMMON_CSV_H_
#define COLONSIM_COMMON_CSV_H_

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace colonsim {

// the whole of `text` as a double ("nan", "inf" and a leading '+' included);
// false on anything else, e.g. "2.5x", " 2" or ""
bool ParseDouble(std::string_view text, double* v);
// the whole of `text` as a decimal integer; false on anything else
bool ParseInt64(std::string_view text, int64_t* v);

class CsvFile {
 public:
  // reads `path`; `what` names the kind of file in errors ("trajectory") and
  // `hint` ends them ("expected a trajectory_<k>.csv from colonsim eval")
  static CsvFile Read(const std::string& path, std::string what, std::string hint);
  // the same from text already in memory, named `path` in errors
  static CsvFile Parse(std::string_view text, std::string path, std::string what, std::string hint);

  const std::vector<std::string>& header() const { return header_; }
  size_t num_rows() const { return rows_.size(); }

  // the index of the column named `name`, or -1
  int FindColumn(std::string_view name) const;
  // the same for a column the file must have; throws Error naming it
  int Column(std::string_view name) const;

  // field `column` of data row `row` (0 = the first row after the header)
  const std::string& Text(size_t row, int column) const;
  // that field as a number; throws Error naming file, row and column
  double Double(size_t row, int column) const;
  int64_t Int(size_t row, int column) const;

  // throws Error "<what> <path>: row R, column 'C': <problem>; hint: ...", for
  // the caller's own checks of a field (e.g. "is not finite")
  [[noreturn]] void Fail(size_t row, int column, const std::string& problem) const;

 private:
  struct Row {
    int line;  // in the file, from 1 (the header's)
    std::vector<std::string> fields;
  };
  [[noreturn]] void FailFile(const std::string& problem) const;
  std::string path_, what_, hint_;
  std::vector<std::string> header_;
  std::vector<Row> rows_;
};

}  // namespace colonsim

#endif  // COLONSIM_COMMON_CSV_H_
