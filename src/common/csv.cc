#include "colonsim/common/csv.h"

#include <algorithm>
#include <charconv>

#include "colonsim/common/error.h"
#include "colonsim/common/fs.h"

namespace colonsim {
namespace {

std::vector<std::string> SplitFields(std::string_view line) {
  std::vector<std::string> fields;
  for (size_t start = 0;;) {
    const size_t comma = line.find(',', start);
    fields.emplace_back(line.substr(start, comma - start));
    if (comma == std::string_view::npos) return fields;
    start = comma + 1;
  }
}

// the next line of `text` from `*pos`, without its newline and trailing CR
std::string_view NextLine(std::string_view text, size_t* pos) {
  const size_t end = std::min(text.find('\n', *pos), text.size());
  std::string_view line = text.substr(*pos, end - *pos);
  *pos = end + 1;
  if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
  return line;
}

// `text` as a T when the whole of it is one; from_chars refuses a leading '+'
template <typename T>
bool ParseWhole(std::string_view text, T* v) {
  const bool plus = !text.empty() && text.front() == '+';
  if (plus) text.remove_prefix(1);
  if (text.empty() || (plus && text.front() == '-')) return false;
  const auto res = std::from_chars(text.data(), text.data() + text.size(), *v);
  return res.ec == std::errc() && res.ptr == text.data() + text.size();
}

}  // namespace

bool ParseDouble(std::string_view text, double* v) { return ParseWhole(text, v); }

bool ParseInt64(std::string_view text, int64_t* v) { return ParseWhole(text, v); }

CsvFile CsvFile::Read(const std::string& path, std::string what, std::string hint) {
  std::string text;
  try {
    text = ReadFile(path, what);
  } catch (const Error& e) {
    throw Error(std::string(e.what()) + "; " + hint);
  }
  return Parse(text, path, std::move(what), std::move(hint));
}

CsvFile CsvFile::Parse(std::string_view text, std::string path, std::string what, std::string hint) {
  CsvFile f;
  f.path_ = std::move(path), f.what_ = std::move(what), f.hint_ = std::move(hint);
  size_t pos = 0;
  int line_no = 0;
  bool have_header = false;
  while (pos < text.size()) {
    const std::string_view line = NextLine(text, &pos);
    ++line_no;
    if (line.empty()) continue;
    if (!have_header) {
      f.header_ = SplitFields(line);
      have_header = true;
      continue;
    }
    Row row{line_no, SplitFields(line)};
    if (row.fields.size() != f.header_.size())
      f.FailFile("row " + std::to_string(line_no) + " has " + std::to_string(row.fields.size()) +
                 " fields, the header " + std::to_string(f.header_.size()));
    f.rows_.push_back(std::move(row));
  }
  if (!have_header) f.FailFile("the file is empty (no header row)");
  return f;
}

int CsvFile::FindColumn(std::string_view name) const {
  for (size_t c = 0; c < header_.size(); ++c)
    if (header_[c] == name) return static_cast<int>(c);
  return -1;
}

int CsvFile::Column(std::string_view name) const {
  const int c = FindColumn(name);
  if (c < 0) FailFile("no column '" + std::string(name) + "' in its header");
  return c;
}

const std::string& CsvFile::Text(size_t row, int column) const { return rows_.at(row).fields.at(column); }

double CsvFile::Double(size_t row, int column) const {
  double v;
  if (!ParseDouble(Text(row, column), &v)) Fail(row, column, "'" + Text(row, column) + "' is not a number");
  return v;
}

int64_t CsvFile::Int(size_t row, int column) const {
  int64_t v;
  if (!ParseInt64(Text(row, column), &v)) Fail(row, column, "'" + Text(row, column) + "' is not an integer");
  return v;
}

void CsvFile::Fail(size_t row, int column, const std::string& problem) const {
  FailFile("row " + std::to_string(rows_.at(row).line) + ", column '" + header_.at(column) + "': " + problem);
}

void CsvFile::FailFile(const std::string& problem) const {
  throw Error(what_ + " " + path_ + ": " + problem + "; hint: " + hint_);
}

}  // namespace colonsim
