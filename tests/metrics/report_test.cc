#include "colonsim/metrics/report.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>

#include "colonsim/common/csv.h"
#include "colonsim/common/error.h"
#include "colonsim/common/fs.h"

namespace colonsim::metrics {
namespace {

namespace fs = std::filesystem;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// a fresh directory per test, removed afterwards
class ReportTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("colonsim_metrics_" +
            std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()) + "_" +
            std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override {
    fs::permissions(dir_, fs::perms::owner_all, fs::perm_options::add);
    fs::remove_all(dir_);
  }
  std::string Path(const std::string& name) const { return (dir_ / name).string(); }
  static std::string Slurp(const std::string& path) {
    std::ifstream in(path);
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
  }
  fs::path dir_;
};

std::vector<StepRecord> SampleSteps() {
  std::vector<StepRecord> steps;
  for (int k = 0; k < 40; ++k) {
    StepRecord r;
    r.time_s = (k + 1) / 30.0;
    r.tip_mm = Eigen::Vector3d(0.1 * k, -123.456789 + k / 7.0, 1e-5 * k * k);
    r.center_mm = r.tip_mm - Eigen::Vector3d(0.3, 17.5 + 0.01 * k, -2.0);
    r.tip_orientation =
        Eigen::Quaterniond(Eigen::AngleAxisd(0.01 * k, Eigen::Vector3d(0, 1, 1).normalized()));
    r.detected = k % 3 != 0;
    r.ld = r.detected ? 0.01 * k : 0;
    r.action[0] = k % 3 - 1;
    r.action[1] = (k / 3) % 3 - 1;
    r.action[2] = -(k % 2);
    r.reward = r.detected ? 1 - r.ld : -1;
    r.max_wall_displacement_mm = 0.5 * k;
    r.perforations = k / 10;
    r.progress = k / 40.0;
    r.insertion_mm_s = r.detected ? 10 : 0;
    r.supervision = k % 3;
    r.light = 1.0 / (1 + k);
    steps.push_back(r);
  }
  return steps;
}

Summary SampleSummary(double wall_clock) {
  Episode e;
  e.steps = SampleSteps();
  e.end = EpisodeEnd::kCaecum;
  e.centerline_mm = 1234.5;
  e.wall_clock_s = wall_clock;
  std::vector<EpisodeMetrics> eps = {ComputeMetrics(e)};
  e.index = 1;
  e.end = EpisodeEnd::kHorizon;
  eps.push_back(ComputeMetrics(e));
  return Summarize(eps);
}

TEST_F(ReportTest, TrajectoryCsvRoundTrip) {
  const std::vector<StepRecord> steps = SampleSteps();
  const std::string path = TrajectoryPath(dir_.string(), 3);
  EXPECT_EQ(fs::path(path).filename(), "trajectory_3.csv");
  WriteTrajectoryCsv(path, steps);
  EXPECT_FALSE(fs::exists(path + ".tmp"));
  const std::string text = Slurp(path);
  EXPECT_EQ(text.substr(0, text.find('\n')),
            "time_s,x_mm,y_mm,z_mm,qw,qx,qy,qz,ld,detected,a_pitch,a_yaw,a_roll,reward,"
            "max_wall_mm,perforations,progress,insertion_mm_s,supervision,escapes,outside,"
            "cx_mm,cy_mm,cz_mm,light");
  const std::vector<StepRecord> back = ReadTrajectoryCsv(path);
  ASSERT_EQ(back.size(), steps.size());
  for (size_t k = 0; k < steps.size(); ++k) {
    const StepRecord &a = steps[k], &b = back[k];
    EXPECT_NEAR(b.time_s, a.time_s, 1e-9);
    EXPECT_NEAR((b.tip_mm - a.tip_mm).norm(), 0, 1e-7);
    EXPECT_NEAR((b.center_mm - a.center_mm).norm(), 0, 1e-7);
    EXPECT_NEAR(b.tip_orientation.angularDistance(a.tip_orientation), 0, 1e-7);
    EXPECT_EQ(b.detected, a.detected);
    EXPECT_NEAR(b.ld, a.ld, 1e-12);
    for (int i = 0; i < 3; ++i) EXPECT_EQ(b.action[i], a.action[i]);
    EXPECT_NEAR(b.reward, a.reward, 1e-9);
    EXPECT_NEAR(b.max_wall_displacement_mm, a.max_wall_displacement_mm, 1e-9);
    EXPECT_EQ(b.perforations, a.perforations);
    EXPECT_NEAR(b.progress, a.progress, 1e-12);
    EXPECT_EQ(b.insertion_mm_s, a.insertion_mm_s);
    EXPECT_EQ(b.supervision, a.supervision);
    EXPECT_NEAR(b.light, a.light, 1e-9 * a.light);  // 10 significant digits
  }
  // reading back and writing again gives the same text
  EXPECT_EQ(TrajectoryCsvText(back), text);
}

TEST_F(ReportTest, TrajectoryWithoutCentreReadsTheCameraAsCentre) {
  // a file written before the centre and light columns existed: everything up to outside
  const std::string text = TrajectoryCsvText(SampleSteps());
  std::string old_text, half_text;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) {
    for (int c = 0; c < 4; ++c) line.erase(line.rfind(','));
    old_text += line + '\n';
    half_text += line + (half_text.empty() ? ",cx_mm\n" : ",1\n");
  }
  ASSERT_TRUE(old_text.substr(0, old_text.find('\n')).ends_with(",outside"));
  WriteFileAtomic(Path("old.csv"), old_text);
  const std::vector<StepRecord> back = ReadTrajectoryCsv(Path("old.csv"));
  ASSERT_EQ(back.size(), SampleSteps().size());
  for (const StepRecord& r : back) {
    EXPECT_EQ(r.center_mm, r.tip_mm);
    EXPECT_EQ(r.light, 1.0);  // no light control: full light
  }
  // the centre is all three columns or none
  WriteFileAtomic(Path("half.csv"), half_text);
  try {
    ReadTrajectoryCsv(Path("half.csv"));
    FAIL() << "no throw";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("cy_mm"), std::string::npos) << e.what();
  }
}

TEST_F(ReportTest, TrajectoryReaderNamesTheProblem) {
  EXPECT_THROW(ReadTrajectoryCsv(Path("missing.csv")), Error);
  WriteFileAtomic(Path("nocol.csv"), "time_s,x_mm\n0,1\n");
  try {
    ReadTrajectoryCsv(Path("nocol.csv"));
    FAIL() << "no throw";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("y_mm"), std::string::npos) << e.what();
  }
  std::string text = TrajectoryCsvText(SampleSteps());
  const size_t row2 = text.find('\n') + 1;
  text.replace(row2, text.find(',', row2) - row2, "abc");  // corrupt line 2's time
  WriteFileAtomic(Path("bad.csv"), text);
  try {
    ReadTrajectoryCsv(Path("bad.csv"));
    FAIL() << "no throw";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("bad.csv: row 2, column 'time_s'"), std::string::npos) << e.what();
  }
  // a row with a field too many is refused too, not read in part
  text = TrajectoryCsvText(SampleSteps());
  text.insert(text.size() - 1, ",9");
  WriteFileAtomic(Path("long.csv"), text);
  try {
    ReadTrajectoryCsv(Path("long.csv"));
    FAIL() << "no throw";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("has 26 fields, the header 25"), std::string::npos) << e.what();
  }
}

TEST_F(ReportTest, UnwritableDirectoryThrowsNamingThePath) {
  const std::string path = Path("no/such/dir/episodes.csv");
  try {
    WriteEpisodesCsv(path, {});
    FAIL() << "no throw";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("hint"), std::string::npos) << e.what();
  }
  if (::geteuid() != 0) {  // root ignores permissions
    fs::create_directories(dir_ / "ro");
    fs::permissions(dir_ / "ro", fs::perms::owner_read | fs::perms::owner_exec);
    EXPECT_THROW(WriteFileAtomic(Path("ro/summary.json"), "{}"), Error);
    fs::permissions(dir_ / "ro", fs::perms::owner_all);
  }
}

TEST_F(ReportTest, AtomicWriteReplacesWholeFile) {
  WriteFileAtomic(Path("f.txt"), "a long first version\n");
  WriteFileAtomic(Path("f.txt"), "short\n");
  EXPECT_EQ(Slurp(Path("f.txt")), "short\n");
}

TEST_F(ReportTest, EpisodesCsvHasHeaderAndARowPerEpisode) {
  EpisodeMetrics a;
  a.index = 0;
  a.seed = 42;
  a.end = EpisodeEnd::kCaecum;
  a.toi_s = 81.5;
  EpisodeMetrics b = a;
  b.index = 1;
  b.seed = 18446744073709551615ull;
  b.end = EpisodeEnd::kBackAtStart;
  b.toi_s = kNaN;
  WriteEpisodesCsv(Path("episodes.csv"), {a, b});
  std::istringstream in(Slurp(Path("episodes.csv")));
  std::string header, row0, row1, extra;
  std::getline(in, header);
  std::getline(in, row0);
  std::getline(in, row1);
  EXPECT_FALSE(std::getline(in, extra));
  EXPECT_EQ(header.rfind("index,seed,end,success,toi_s,perforations,", 0), 0u) << header;
  EXPECT_EQ(header.substr(header.size() - 29), "wall_clock_s,real_time_factor");
  EXPECT_EQ(row0.rfind("0,42,caecum,0,81.5,", 0), 0u) << row0;
  EXPECT_EQ(row1.rfind("1,18446744073709551615,back_at_start,0,nan,", 0), 0u) << row1;
  auto commas = [](const std::string& s) { return std::count(s.begin(), s.end(), ','); };
  EXPECT_EQ(commas(row0), commas(header));
}

TEST_F(ReportTest, MetricsSectionIsDeterministicAndFreeOfWallClock) {
  // same episodes, different wall-clock time: identical metrics text
  const Summary a = SampleSummary(1.0), b = SampleSummary(7.3);
  EXPECT_EQ(MetricsJson(a).dump(2), MetricsJson(b).dump(2));
  RunInfo run;
  run.controller = "rule-based";
  run.colon = "C0";
  run.config = nlohmann::ordered_json::parse(R"({"env": {"horizon": 10000}})");
  EXPECT_EQ(SummaryJsonText(a, run), SummaryJsonText(SampleSummary(1.0), run));
  EXPECT_NE(SummaryJsonText(a, run), SummaryJsonText(b, run));  // timing differs
  const std::string metrics = MetricsJson(a).dump();
  EXPECT_EQ(metrics.find("real_time_factor"), std::string::npos);
  EXPECT_EQ(metrics.find("wall_clock"), std::string::npos);
}

TEST_F(ReportTest, SummaryJsonLayoutAndReadBack) {
  const Summary s = SampleSummary(2.0);
  RunInfo run;
  run.controller = "rule-based";
  run.colon = "C2";
  run.config = "env:\n  horizon: 10000\n";  // the YAML text form
  WriteSummaryJson(Path("summary.json"), s, run);
  const auto j = nlohmann::ordered_json::parse(Slurp(Path("summary.json")));
  std::vector<std::string> top;
  for (const auto& [k, v] : j.items()) top.push_back(k);
  EXPECT_EQ(top, (std::vector<std::string>{"metrics", "counts", "timing", "config", "version",
                                           "episodes", "controller", "colon"}));
  EXPECT_EQ(j["metrics"].begin().key(), "success");
  EXPECT_EQ(j["metrics"]["success"]["mean"], 0.5);
  EXPECT_EQ(j["metrics"]["toi_s"]["n"], 1);
  EXPECT_EQ(j["metrics"]["toi_s"]["std"], 0.0);
  EXPECT_EQ(j["counts"]["caecum"], 1);
  EXPECT_EQ(j["counts"]["horizon"], 1);
  EXPECT_EQ(j["episodes"], 2);
  EXPECT_TRUE(j["config"].is_string());
  EXPECT_TRUE(j["timing"]["real_time_factor"].is_object());

  const SummaryFile f = ReadSummaryJson(Path("summary.json"));
  EXPECT_EQ(f.run.controller, "rule-based");
  EXPECT_EQ(f.run.colon, "C2");
  EXPECT_EQ(f.summary.episodes, 2);
  EXPECT_EQ(f.summary.successes, 1);
  ASSERT_EQ(f.summary.metrics.size(), s.metrics.size());
  for (size_t i = 0; i < s.metrics.size(); ++i) {
    EXPECT_EQ(f.summary.metrics[i].name, s.metrics[i].name);
    EXPECT_EQ(f.summary.metrics[i].n, s.metrics[i].n);
    if (std::isnan(s.metrics[i].mean)) {
      EXPECT_TRUE(std::isnan(f.summary.metrics[i].mean));
    } else {
      EXPECT_NEAR(f.summary.metrics[i].mean, s.metrics[i].mean,
                  1e-9 * (1 + std::abs(s.metrics[i].mean)));
    }
  }
  EXPECT_NEAR(f.summary.timing.total_wall_s, 4.0, 1e-12);
  // writing what was read gives the same metrics text
  EXPECT_EQ(MetricsJson(f.summary).dump(), MetricsJson(s).dump());
}

TEST_F(ReportTest, NanBecomesNullAndBack) {
  Summary s;
  s.metrics.push_back(Stat("toi_s", {kNaN, kNaN}));
  EXPECT_EQ(MetricsJson(s).dump(), R"({"toi_s":{"mean":null,"std":null,"ci95":null,"n":0}})");
  WriteSummaryJson(Path("s.json"), s, RunInfo{});
  EXPECT_TRUE(std::isnan(ReadSummaryJson(Path("s.json")).summary.metrics[0].mean));
}

TEST_F(ReportTest, SummaryReaderRejectsBadFiles) {
  EXPECT_THROW(ReadSummaryJson(Path("none.json")), Error);
  WriteFileAtomic(Path("bad.json"), "{not json");
  EXPECT_THROW(ReadSummaryJson(Path("bad.json")), Error);
  WriteFileAtomic(Path("nometrics.json"), R"({"episodes": 3})");
  EXPECT_THROW(ReadSummaryJson(Path("nometrics.json")), Error);
}

TEST(FormatDoubleTest, StableTenDigitsThatParseDoubleReadsBack) {
  EXPECT_EQ(FormatDouble(0.1), "0.1");
  EXPECT_EQ(FormatDouble(1.0 / 3.0), "0.3333333333");
  EXPECT_EQ(FormatDouble(12345678901.0), "1.23456789e+10");
  EXPECT_EQ(FormatDouble(kNaN), "nan");
  EXPECT_EQ(FormatDouble(-std::numeric_limits<double>::infinity()), "-inf");
  double v = 0;
  EXPECT_TRUE(ParseDouble("nan", &v));
  EXPECT_TRUE(std::isnan(v));
  EXPECT_TRUE(ParseDouble("+2.5e1", &v));
  EXPECT_EQ(v, 25);
  EXPECT_FALSE(ParseDouble("2.5x", &v));
  EXPECT_FALSE(ParseDouble("", &v));
}

}  // namespace
}  // namespace colonsim::metrics
