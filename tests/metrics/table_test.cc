#include "colonsim/metrics/table.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <sstream>

#include "colonsim/common/error.h"

namespace colonsim::metrics {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// a summary's metrics with the table's keys (toi_s in seconds)
std::vector<MetricStat> Metrics(double ld, double perf, double toi_s, double nd, double success = 1,
                                double progress = 1) {
  return {{"success", success, 0, 10},     {"toi_s", toi_s, 3, std::isnan(toi_s) ? 0 : 10},
          {"perforations", perf, 0.5, 10}, {"normalized_distance", nd, 0.02, 10},
          {"average_ld", ld, 0.01, 10},    {"progress", progress, 0, 10}};
}

// 2 colons x 2 controllers, given out of order (C1 before C0)
std::vector<TableEntry> TwoByTwo() {
  return {{"DVC_C0", "C1", Metrics(0.31, 3.3, 105.0, 0.88)},
          {"DVC_C0", "C0", Metrics(0.27, 0.5, 82.2, 0.84)},
          {"DVC_C0+C1", "C0", Metrics(0.24, 1.0, 79.2, 0.84)},
          {"DVC_C0+C1", "C1", Metrics(0.25, 3.3, kNaN, 0.82, 0, 0.6)}};
}

TEST(TableTest, BuildsRowsGroupsAndMeanRow) {
  const ComparisonTable t = BuildComparisonTable(TwoByTwo());
  EXPECT_EQ(t.rows, (std::vector<std::string>{"C0", "C1", "Mean"}));
  EXPECT_EQ(t.controllers, (std::vector<std::string>{"DVC_C0", "DVC_C0+C1"}));
  ASSERT_EQ(t.columns.size(), 7u);
  EXPECT_EQ(t.columns[6].title, "Escapes");
  EXPECT_EQ(t.columns[0].title, "Average LD");
  EXPECT_EQ(t.columns[2].title, "TOI (min)");
  // TOI shown in minutes
  EXPECT_NEAR(t.cells[0][0][2].mean, 82.2 / 60, 1e-12);
  EXPECT_NEAR(t.cells[0][0][2].std, 3.0 / 60, 1e-12);
  // Mean row: mean of the colon means, sample std across colons
  const TableCell& ld = t.cells[2][0][0];
  EXPECT_NEAR(ld.mean, 0.29, 1e-12);
  EXPECT_NEAR(ld.std, std::sqrt(2 * 0.02 * 0.02), 1e-12);
  EXPECT_EQ(ld.n, 2);
  // a colon without a successful episode has no TOI and leaves the Mean to the rest
  EXPECT_EQ(t.cells[1][1][2].n, 0);
  EXPECT_EQ(t.cells[2][1][2].n, 1);
  EXPECT_NEAR(t.cells[2][1][2].mean, 79.2 / 60, 1e-12);
}

TEST(TableTest, FormatsCells) {
  EXPECT_EQ(FormatCell({0.274, 0.0149, 10}, 2), "0.27+-0.01");
  EXPECT_EQ(FormatCell({3.33, 1.5, 10}, 1, " ± "), "3.3 ± 1.5");
  EXPECT_EQ(FormatCell({}, 2), "-");
}

TEST(TableTest, TextLayout) {
  const std::string text = FormatTableText(BuildComparisonTable(TwoByTwo()));
  // check the structure and the alignment rather than every space
  std::istringstream in(text);
  std::string groups, titles, rule, c0, c1, rule2, mean, note;
  std::getline(in, groups);
  std::getline(in, titles);
  std::getline(in, rule);
  std::getline(in, c0);
  std::getline(in, c1);
  std::getline(in, rule2);
  std::getline(in, mean);
  std::getline(in, note);
  EXPECT_NE(groups.find("DVC_C0"), std::string::npos);
  EXPECT_LT(groups.find("DVC_C0"), groups.find("DVC_C0+C1"));
  EXPECT_EQ(titles.rfind("Colon", 0), 0u);
  EXPECT_EQ(rule, std::string(titles.size(), '-'));
  EXPECT_EQ(rule2, rule);
  EXPECT_EQ(c0.rfind("C0 ", 0), 0u);
  EXPECT_EQ(mean.rfind("Mean ", 0), 0u);
  EXPECT_NE(c0.find("0.27+-0.01"), std::string::npos) << c0;
  EXPECT_NE(c0.find("1.37+-0.05"), std::string::npos) << c0;  // 82.2 s = 1.37 min
  EXPECT_NE(c1.find("0.25+-0.01  3.3+-0.5"), std::string::npos) << c1;
  EXPECT_NE(mean.find("0.29+-0.03"), std::string::npos) << mean;  // 0.29 +- 0.0283
  EXPECT_NE(note.find("minutes"), std::string::npos);
  // columns line up: every cell of column k starts at the same offset
  const size_t at = titles.find("TOI (min)");
  EXPECT_EQ(c0.substr(at, 4), "1.37");
  EXPECT_EQ(c1.substr(at, 4), "1.75");
  EXPECT_EQ(mean.substr(at, 4), "1.56");  // (82.2 + 105) / 2 s
  const size_t at2 = titles.rfind("TOI (min)");
  EXPECT_EQ(c1.substr(at2, 1), "-");
  EXPECT_EQ(mean.substr(at2, 4), "1.32");
}

TEST(TableTest, MarkdownAndCsv) {
  const ComparisonTable t = BuildComparisonTable(TwoByTwo());
  const std::string md = FormatTableMarkdown(t);
  EXPECT_NE(md.find("| Colon | DVC_C0: Average LD | DVC_C0: Perforation | DVC_C0: TOI (min) |"),
            std::string::npos)
      << md;
  EXPECT_NE(md.find("| C0 | 0.27 ± 0.01 | 0.5 ± 0.5 | 1.37 ± 0.05 | 0.84 ± 0.02 |"),
            std::string::npos)
      << md;
  EXPECT_NE(md.find("| **Mean** | 0.29 ± 0.03 |"), std::string::npos) << md;
  EXPECT_NE(md.find("|---|---:|"), std::string::npos);

  const std::string csv = FormatTableCsv(t);
  std::istringstream in(csv);
  std::string header, c0, c1, mean, extra;
  std::getline(in, header);
  std::getline(in, c0);
  std::getline(in, c1);
  std::getline(in, mean);
  EXPECT_FALSE(std::getline(in, extra));
  EXPECT_EQ(header.rfind("colon,DVC_C0: Average LD,DVC_C0: Perforation,DVC_C0: TOI (min),", 0), 0u)
      << header;
  EXPECT_NE(header.find(",DVC_C0+C1: Progress"), std::string::npos);
  EXPECT_EQ(c0,
            "C0,0.27+-0.01,0.5+-0.5,1.37+-0.05,0.84+-0.02,1.00+-0.00,1.00+-0.00,-,"
            "0.24+-0.01,1.0+-0.5,1.32+-0.05,0.84+-0.02,1.00+-0.00,1.00+-0.00,-");
  // no escapes recorded in these summaries: "-"
  const std::string c1_tail = ",0.25+-0.01,3.3+-0.5,-,0.82+-0.02,0.00+-0.00,0.60+-0.00,-";
  EXPECT_EQ(c1.substr(c1.size() - c1_tail.size()), c1_tail) << c1;
  EXPECT_EQ(mean.rfind("Mean,0.29+-0.03,", 0), 0u) << mean;
}

TEST(TableTest, SingleControllerHasPlainTitles) {
  const ComparisonTable t =
      BuildComparisonTable({{"rule-based", "C3", Metrics(0.3, 1, 60, 1)},
                            {"rule-based", "ct00090", Metrics(0.4, 2, 120, 1.2)},
                            {"rule-based", "C0", Metrics(0.2, 0, 30, 0.9)}});
  EXPECT_EQ(t.rows, (std::vector<std::string>{"C0", "C3", "ct00090", "Mean"}));
  EXPECT_NE(FormatTableMarkdown(t).find("| Colon | Average LD | Perforation |"), std::string::npos);
}

TEST(TableTest, RowTitleCaptionAndSeveralSummaryRows) {
  ComparisonTable t;
  t.controllers = {"rule-based"};
  t.columns = {{"interventions_override", "Overrides", 1, 2}, {"success", "Success", 1, 1}};
  t.rows = {"C1", "all (2 episodes)", "paper"};
  t.cells = {{{{5, 1, 2}, {1, 0, 2}}}, {{{5, 1, 2}, {1, 0, 2}}}, {{{5, 1.8, 1}, {}}}};
  t.row_title = "Run";
  t.summary_rows = 2;
  t.note = "per episode";
  t.caption = "Supervision: per episode.";
  const std::string md = FormatTableMarkdown(t);
  EXPECT_EQ(md.rfind("Supervision: per episode.\n\n| Run | Overrides | Success |\n", 0), 0u) << md;
  EXPECT_NE(md.find("| C1 | 5.00 ± 1.00 |"), std::string::npos) << md;
  EXPECT_NE(md.find("| **all (2 episodes)** |"), std::string::npos) << md;
  EXPECT_NE(md.find("| **paper** | 5.00 ± 1.80 | - |"), std::string::npos) << md;
  EXPECT_EQ(FormatTableCsv(t), "run,rule-based: Overrides,rule-based: Success\nC1,5.00+-1.00,1.0+-0.0\n"
                               "all (2 episodes),5.00+-1.00,1.0+-0.0\npaper,5.00+-1.80,-\n");
  // the rule sets both summary rows apart
  std::istringstream in(FormatTableText(t));
  std::vector<std::string> lines;
  for (std::string l; std::getline(in, l);) lines.push_back(l);
  ASSERT_EQ(lines.size(), 8u);
  EXPECT_EQ(lines[1].rfind("Run", 0), 0u);
  EXPECT_EQ(lines[3].rfind("C1 ", 0), 0u);
  EXPECT_EQ(lines[4], lines[2]);
  EXPECT_EQ(lines[5].rfind("all (2 episodes)", 0), 0u);
  EXPECT_EQ(lines[7], "(per episode)");
}

TEST(TableTest, DuplicateEntryThrows) {
  auto e = TwoByTwo();
  e.push_back(e[0]);
  EXPECT_THROW(BuildComparisonTable(e), Error);
}

TEST(TableTest, EntryFromSummaryFile) {
  SummaryFile f;
  f.run.controller = "random";
  f.run.colon = "C2";
  f.summary.metrics = Metrics(0.5, 7, kNaN, 2.0, 0, 0.2);
  const TableEntry e = ToTableEntry(f);
  EXPECT_EQ(e.controller, "random");
  EXPECT_EQ(e.colon, "C2");
  EXPECT_EQ(e.metrics.size(), 6u);
}

}  // namespace
}  // namespace colonsim::metrics
