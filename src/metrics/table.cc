#include "colonsim/metrics/table.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>

#include "colonsim/common/error.h"
#include "colonsim/common/fs.h"

namespace colonsim::metrics {
namespace {

constexpr char kMeanRow[] = "Mean";

int IndexOf(const std::vector<std::string>& v, const std::string& s) {
  auto it = std::find(v.begin(), v.end(), s);
  return it == v.end() ? -1 : static_cast<int>(it - v.begin());
}

// the paper's models first, in their order, then any other colon as it came
std::vector<std::string> OrderRows(const std::vector<TableEntry>& entries) {
  std::vector<std::string> rows;
  for (const char* paper : {"C0", "C1", "C2", "C3"})
    for (const TableEntry& e : entries)
      if (e.colon == paper) {
        rows.push_back(paper);
        break;
      }
  for (const TableEntry& e : entries)
    if (IndexOf(rows, e.colon) < 0) rows.push_back(e.colon);
  return rows;
}

std::string Header(const ComparisonTable& t, int group, int column, bool prefix) {
  return prefix ? t.controllers[group] + ": " + t.columns[column].title : t.columns[column].title;
}

std::string CsvField(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string out = "\"";
  for (char c : s) out += c == '"' ? std::string("\"\"") : std::string(1, c);
  return out + "\"";
}

std::string Pad(const std::string& s, size_t width, bool centre = false) {
  if (s.size() >= width) return s;
  const size_t space = width - s.size();
  const size_t left = centre ? space / 2 : 0;
  return std::string(left, ' ') + s + std::string(space - left, ' ');
}

}  // namespace

std::vector<TableColumn> PaperColumns() {
  return {
      {"average_ld", "Average LD", 1.0, 2},  {"perforations", "Perforation", 1.0, 1},
      {"toi_s", "TOI (min)", 1.0 / 60.0, 2}, {"normalized_distance", "Normalised distance", 1.0, 2},
      {"success", "Success", 1.0, 2},        {"progress", "Progress", 1.0, 2},
      {"escapes", "Escapes", 1.0, 1}};
}

TableEntry ToTableEntry(const SummaryFile& file) {
  return {file.run.controller, file.run.colon, file.summary.metrics};
}

ComparisonTable BuildComparisonTable(const std::vector<TableEntry>& entries,
                                     const std::vector<TableColumn>& columns) {
  ComparisonTable t;
  t.columns = columns;
  for (const TableEntry& e : entries)
    if (IndexOf(t.controllers, e.controller) < 0) t.controllers.push_back(e.controller);
  t.rows = OrderRows(entries);
  const size_t n_colons = t.rows.size();
  t.rows.push_back(kMeanRow);
  t.cells.assign(t.rows.size(), std::vector<std::vector<TableCell>>(
                                    t.controllers.size(), std::vector<TableCell>(columns.size())));
  std::vector<std::vector<bool>> seen(n_colons, std::vector<bool>(t.controllers.size(), false));
  for (const TableEntry& e : entries) {
    const int r = IndexOf(t.rows, e.colon);
    const int g = IndexOf(t.controllers, e.controller);
    if (seen[r][g])
      throw Error("two results for controller '" + e.controller + "' on colon '" + e.colon +
                  "'; hint: pass each summary.json once");
    seen[r][g] = true;
    for (size_t c = 0; c < columns.size(); ++c) {
      TableCell& cell = t.cells[r][g][c];
      for (const MetricStat& st : e.metrics) {
        if (st.name != columns[c].key || st.n == 0 || std::isnan(st.mean)) continue;
        cell.mean = st.mean * columns[c].scale;
        cell.std = std::isnan(st.std) ? 0.0 : st.std * std::abs(columns[c].scale);
        cell.n = st.n;
      }
    }
  }
  // the paper's Mean row: the spread is across colons, not across all episodes
  for (size_t g = 0; g < t.controllers.size(); ++g)
    for (size_t c = 0; c < columns.size(); ++c) {
      std::vector<double> means;
      for (size_t r = 0; r < n_colons; ++r)
        if (t.cells[r][g][c].n > 0) means.push_back(t.cells[r][g][c].mean);
      const MetricStat st = Stat(columns[c].key, means);
      if (st.n > 0) t.cells[n_colons][g][c] = {st.mean, st.std, st.n};
    }
  return t;
}

std::string FormatCell(const TableCell& cell, int decimals, const std::string& pm) {
  if (cell.n == 0) return "-";
  char buf[96];
  std::snprintf(buf, sizeof buf, "%.*f%s%.*f", decimals, cell.mean, pm.c_str(), decimals, cell.std);
  return buf;
}

std::string FormatTableText(const ComparisonTable& t) {
  const size_t groups = t.controllers.size(), cols = t.columns.size();
  // every cell's text first, then the widths that fit them
  std::vector<std::vector<std::string>> grid(t.rows.size());
  for (size_t r = 0; r < t.rows.size(); ++r)
    for (size_t g = 0; g < groups; ++g)
      for (size_t c = 0; c < cols; ++c)
        grid[r].push_back(FormatCell(t.cells[r][g][c], t.columns[c].decimals));
  size_t label = t.row_title.size();
  for (const std::string& r : t.rows) label = std::max(label, r.size());
  std::vector<size_t> width(groups * cols);
  for (size_t k = 0; k < width.size(); ++k) {
    width[k] = t.columns[k % cols].title.size();
    for (const auto& row : grid) width[k] = std::max(width[k], row[k].size());
  }
  const std::string gap = "  ", group_gap = "  |  ";
  // a group wider by its name than its columns gets the slack on its last column
  for (size_t g = 0; g < groups; ++g) {
    size_t span = 0;
    for (size_t c = 0; c < cols; ++c) span += width[g * cols + c] + (c ? gap.size() : 0);
    if (cols > 0 && t.controllers[g].size() > span)
      width[g * cols + cols - 1] += t.controllers[g].size() - span;
  }
  auto line = [&](const std::string& first, auto cell_text) {
    std::string out = Pad(first, label);
    for (size_t k = 0; k < groups * cols; ++k)
      out += (k % cols == 0 ? group_gap : gap) + Pad(cell_text(k), width[k]);
    while (!out.empty() && out.back() == ' ') out.pop_back();
    return out + "\n";
  };
  std::string out = Pad("", label);
  for (size_t g = 0; g < groups; ++g) {
    size_t span = 0;
    for (size_t c = 0; c < cols; ++c) span += width[g * cols + c] + (c ? gap.size() : 0);
    out += group_gap + Pad(t.controllers[g], span, /*centre=*/true);
  }
  while (!out.empty() && out.back() == ' ') out.pop_back();
  out += "\n";
  const std::string titles = line(t.row_title, [&](size_t k) { return t.columns[k % cols].title; });
  out += titles;
  const std::string header_rule(titles.size() - 1, '-');
  out += header_rule + "\n";
  for (size_t r = 0; r < t.rows.size(); ++r) {
    if (r + t.summary_rows == t.rows.size()) out += header_rule + "\n";
    out += line(t.rows[r], [&](size_t k) { return grid[r][k]; });
  }
  return out + "(" + t.note + ")\n";
}

std::string FormatTableMarkdown(const ComparisonTable& t) {
  const bool prefix = t.controllers.size() > 1;
  std::string out = t.caption;
  if (out.empty()) {
    out = "Comparison of ";
    for (size_t g = 0; g < t.controllers.size(); ++g)
      out.append(g ? ", `" : "`").append(t.controllers[g]).append("`");
    out.append(" (").append(t.note).append(").");
  }
  out.append("\n\n| ").append(t.row_title).append(" |");
  std::string rule = "|---|";
  for (size_t g = 0; g < t.controllers.size(); ++g)
    for (size_t c = 0; c < t.columns.size(); ++c) {
      out.append(" ").append(Header(t, g, c, prefix)).append(" |");
      rule += "---:|";
    }
  out.append("\n").append(rule).append("\n");
  for (size_t r = 0; r < t.rows.size(); ++r) {
    const bool mean = r + t.summary_rows >= t.rows.size();
    out.append(mean ? "| **" : "| ").append(t.rows[r]).append(mean ? "** |" : " |");
    for (size_t g = 0; g < t.controllers.size(); ++g)
      for (size_t c = 0; c < t.columns.size(); ++c)
        out.append(" ")
            .append(FormatCell(t.cells[r][g][c], t.columns[c].decimals, " ± "))
            .append(" |");
    out += "\n";
  }
  return out;
}

std::string FormatTableCsv(const ComparisonTable& t) {
  std::string out = t.row_title;
  std::transform(out.begin(), out.end(), out.begin(), [](unsigned char c) { return std::tolower(c); });
  out = CsvField(out);
  for (size_t g = 0; g < t.controllers.size(); ++g)
    for (size_t c = 0; c < t.columns.size(); ++c)
      out.append(",").append(CsvField(Header(t, g, c, true)));
  out += "\n";
  for (size_t r = 0; r < t.rows.size(); ++r) {
    out += CsvField(t.rows[r]);
    for (size_t g = 0; g < t.controllers.size(); ++g)
      for (size_t c = 0; c < t.columns.size(); ++c)
        out.append(",").append(FormatCell(t.cells[r][g][c], t.columns[c].decimals));
    out += "\n";
  }
  return out;
}

void WriteTableMarkdown(const std::string& path, const ComparisonTable& table) {
  WriteFileAtomic(path, FormatTableMarkdown(table));
}

void WriteTableCsv(const std::string& path, const ComparisonTable& table) {
  WriteFileAtomic(path, FormatTableCsv(table));
}

}  // namespace colonsim::metrics
