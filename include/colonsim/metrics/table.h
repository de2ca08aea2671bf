// The results table in the layout of the paper's Table "Comparison between
// DVC and Endoscopists": a row per colon model plus a Mean row, a column group
// per controller, cells "mean +- std". The Mean row is, as in the paper, the
// mean of the colon rows' means +- their (sample) std across colons.
// TOI is shown in minutes (the paper's 1.37 for C0 can only be minutes at
// 10 mm/s insertion) and, like toi_s, only over successful episodes.
#ifndef COLONSIM_METRICS_TABLE_H_
#define COLONSIM_METRICS_TABLE_H_

#include <string>
#include <vector>

#include "colonsim/metrics/metrics.h"
#include "colonsim/metrics/report.h"

namespace colonsim::metrics {

struct TableColumn {
  std::string key;    // metric key in summary.json
  std::string title;  // header, with the unit when it is not the key's
  double scale = 1;   // file value * scale = shown value (toi_s -> minutes)
  int decimals = 2;
};

// one evaluation run: a controller on a colon
struct TableEntry {
  std::string controller;
  std::string colon;
  std::vector<MetricStat> metrics;
};

struct TableCell {
  double mean = 0;  // already scaled
  double std = 0;
  int n = 0;  // episodes (colon rows) or colons (Mean row); 0 = no data
};

struct ComparisonTable {
  std::vector<std::string> controllers;  // column groups, in first-seen order
  std::vector<std::string> rows;         // C0..C3 first, other colons first-seen, then "Mean"
  std::vector<TableColumn> columns;      // the same in every group
  std::vector<std::vector<std::vector<TableCell>>> cells;  // [row][controller][column]
  // how the values were computed, printed with the table
  std::string note =
      "mean +- sample std over episodes; Mean row: mean of the colon means +- std across "
      "colons; TOI in minutes over successful episodes only";
  std::string row_title = "Colon";  // the rows' column (lower case in CSV)
  size_t summary_rows = 1;          // the last rows, set apart (the Mean row)
  std::string caption;              // Markdown's first line; empty: "Comparison of ..."
};

// ---------------------------------------------------------------------------
//                                 building
// ---------------------------------------------------------------------------

// the paper's four columns (Average LD, Perforation, TOI (min), Normalised
// distance) followed by ours (Success, Progress)
std::vector<TableColumn> PaperColumns();

// the entry of a summary.json read back (controller and colon from its run info)
TableEntry ToTableEntry(const SummaryFile& file);

// arranges `entries` into rows and column groups and adds the Mean row;
// throws colonsim::Error on two entries for the same controller and colon
ComparisonTable BuildComparisonTable(const std::vector<TableEntry>& entries,
                                     const std::vector<TableColumn>& columns = PaperColumns());

// ---------------------------------------------------------------------------
//                                formatting
// ---------------------------------------------------------------------------

// "0.27+-0.01" (or with `pm` as the separator); "-" for a cell without data
std::string FormatCell(const TableCell& cell, int decimals, const std::string& pm = "+-");

// aligned plain text for the terminal, the group names over their columns,
// a rule above the summary rows, and a note on how the values were computed
std::string FormatTableText(const ComparisonTable& table);

// a GitHub Markdown table with a caption line; columns "controller: title"
// when there is more than one controller; the summary rows in bold
std::string FormatTableMarkdown(const ComparisonTable& table);

// CSV: header "<row title>,<controller>: <title>,...", cells "mean+-std"
std::string FormatTableCsv(const ComparisonTable& table);

// the two files, written atomically (Error on an unwritable path)
void WriteTableMarkdown(const std::string& path, const ComparisonTable& table);
void WriteTableCsv(const std::string& path, const ComparisonTable& table);

}  // namespace colonsim::metrics

#endif  // COLONSIM_METRICS_TABLE_H_
