#include "colonsim/metrics/report.h"

#include <charconv>
#include <cmath>
#include <limits>

#include "colonsim/common/csv.h"
#include "colonsim/common/error.h"
#include "colonsim/common/fs.h"

namespace colonsim::metrics {
namespace {

using nlohmann::ordered_json;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr int kSignificantDigits = 10;

// the trajectory columns, in file order
const std::vector<std::string>& TrajectoryColumns() {
  static const std::vector<std::string> kColumns = {
      "time_s", "x_mm",   "y_mm",        "z_mm",         "qw",       "qx",
      "qy",     "qz",     "ld",          "detected",     "a_pitch",  "a_yaw",
      "a_roll", "reward", "max_wall_mm", "perforations", "progress", "insertion_mm_s",
      "supervision", "escapes", "outside", "cx_mm", "cy_mm", "cz_mm", "light"};
  return kColumns;
}

// rounding to the file's precision before nlohmann prints the shortest form:
// last-bit differences (e.g. FMA on another machine) then rarely reach the text
ordered_json JsonNumber(double v) {
  if (!std::isfinite(v)) return nullptr;  // JSON has no NaN; the reader maps null back
  double rounded = v;
  ParseDouble(FormatDouble(v), &rounded);
  return rounded;
}

double JsonToDouble(const ordered_json& j) { return j.is_number() ? j.get<double>() : kNaN; }

ordered_json StatJson(const MetricStat& st) {
  ordered_json j;
  j["mean"] = JsonNumber(st.mean);
  j["std"] = JsonNumber(st.std);
  j["ci95"] = JsonNumber(st.ci95);
  j["n"] = st.n;
  return j;
}

MetricStat StatFromJson(const std::string& name, const ordered_json& j) {
  MetricStat st;
  st.name = name;
  st.mean = j.contains("mean") ? JsonToDouble(j["mean"]) : kNaN;
  st.std = j.contains("std") ? JsonToDouble(j["std"]) : kNaN;
  st.ci95 = j.contains("ci95") ? JsonToDouble(j["ci95"]) : kNaN;
  st.n = j.contains("n") && j["n"].is_number() ? j["n"].get<int>() : 0;
  return st;
}

}  // namespace

// ------------------------------- plumbing ----------------------------------

std::string FormatDouble(double v) {
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  char buf[64];
  auto res =
      std::to_chars(buf, buf + sizeof buf, v, std::chars_format::general, kSignificantDigits);
  return std::string(buf, res.ptr);
}

std::string TrajectoryPath(const std::string& dir, int episode_index) {
  std::string p = dir;
  if (!p.empty() && p.back() != '/') p += '/';
  return p + "trajectory_" + std::to_string(episode_index) + ".csv";
}

// ------------------------------- episodes.csv ------------------------------

std::string EpisodesCsvText(const std::vector<EpisodeMetrics>& episodes) {
  // appends only: GCC 12 misreads `"," + std::string` as overlapping (-Wrestrict)
  std::string out = "index,seed,end";
  for (const std::string& key : MetricKeys()) out.append(",").append(key);
  out += ",wall_clock_s,real_time_factor\n";
  for (const EpisodeMetrics& m : episodes) {
    out.append(std::to_string(m.index)).append(",").append(std::to_string(m.seed));
    out.append(",").append(EndName(m.end));
    for (const std::string& key : MetricKeys())
      out.append(",").append(FormatDouble(MetricValue(m, key)));
    out.append(",").append(FormatDouble(m.wall_clock_s));
    out.append(",").append(FormatDouble(m.real_time_factor)).append("\n");
  }
  return out;
}

void WriteEpisodesCsv(const std::string& path, const std::vector<EpisodeMetrics>& episodes) {
  WriteFileAtomic(path, EpisodesCsvText(episodes));
}

// ---------------------------- trajectory_<k>.csv ---------------------------

std::string TrajectoryCsvText(const std::vector<StepRecord>& steps) {
  std::string out;
  out.reserve(160 * (steps.size() + 1));
  for (size_t c = 0; c < TrajectoryColumns().size(); ++c)
    out.append(c ? "," : "").append(TrajectoryColumns()[c]);
  out += '\n';
  for (const StepRecord& r : steps) {
    const Eigen::Quaterniond& q = r.tip_orientation;
    const double row[] = {r.time_s, r.tip_mm.x(), r.tip_mm.y(), r.tip_mm.z(), q.w(),
                          q.x(),    q.y(),        q.z(),        r.ld};
    for (size_t c = 0; c < std::size(row); ++c)
      out.append(c ? "," : "").append(FormatDouble(row[c]));
    out += r.detected ? ",1" : ",0";
    for (int a : r.action) out.append(",").append(std::to_string(a));
    out.append(",").append(FormatDouble(r.reward));
    out.append(",").append(FormatDouble(r.max_wall_displacement_mm));
    out.append(",").append(std::to_string(r.perforations));
    out.append(",").append(FormatDouble(r.progress));
    out.append(",").append(FormatDouble(r.insertion_mm_s));
    out.append(",").append(std::to_string(r.supervision));
    out.append(",").append(std::to_string(r.escapes));
    out.append(",").append(std::to_string(r.outside));
    for (int i = 0; i < 3; ++i) out.append(",").append(FormatDouble(r.center_mm[i]));
    out.append(",").append(FormatDouble(r.light));
    out += '\n';
  }
  return out;
}

void WriteTrajectoryCsv(const std::string& path, const std::vector<StepRecord>& steps) {
  WriteFileAtomic(path, TrajectoryCsvText(steps));
}

std::vector<StepRecord> ReadTrajectoryCsv(const std::string& path) {
  const CsvFile f = CsvFile::Read(path, "trajectory", "expected a trajectory_<k>.csv from colonsim eval");
  // column index of every known name; those after `progress` are optional
  constexpr size_t kRequiredColumns = 17;
  std::vector<int> col(TrajectoryColumns().size(), -1);
  for (size_t c = 0; c < col.size(); ++c)
    col[c] = c < kRequiredColumns ? f.Column(TrajectoryColumns()[c]) : f.FindColumn(TrajectoryColumns()[c]);
  // the centre comes as a whole: with cx_mm the file must have cy_mm and cz_mm too
  constexpr int kCenterColumn = 21;
  const bool has_center = col[kCenterColumn] >= 0;
  if (has_center)
    for (int c = kCenterColumn + 1; c < kCenterColumn + 3; ++c) col[c] = f.Column(TrajectoryColumns()[c]);
  std::vector<StepRecord> steps(f.num_rows());
  for (size_t i = 0; i < f.num_rows(); ++i) {
    auto num = [&](int c) { return col[c] < 0 ? 0.0 : f.Double(i, col[c]); };
    auto integer = [&](int c, int absent) { return col[c] < 0 ? absent : static_cast<int>(f.Int(i, col[c])); };
    StepRecord& r = steps[i];
    r.time_s = num(0);
    r.tip_mm = Eigen::Vector3d(num(1), num(2), num(3));
    r.tip_orientation = Eigen::Quaterniond(num(4), num(5), num(6), num(7));
    r.ld = num(8);
    r.detected = integer(9, 0) != 0;
    for (int a = 0; a < 3; ++a) r.action[a] = integer(10 + a, 0);
    r.reward = num(13);
    r.max_wall_displacement_mm = num(14);
    r.perforations = integer(15, 0);
    r.progress = num(16);
    r.insertion_mm_s = num(17);
    r.supervision = integer(18, 0);
    r.escapes = integer(19, 0);
    r.outside = integer(20, -1);
    // a file without the centre gives the camera point in its place
    r.center_mm = has_center ? Eigen::Vector3d(num(21), num(22), num(23)) : r.tip_mm;
    r.light = col[24] < 0 ? 1.0 : num(24);  // a file from a camera without light control: full light
  }
  return steps;
}

// ------------------------------- summary.json ------------------------------

ordered_json MetricsJson(const Summary& summary) {
  ordered_json j = ordered_json::object();
  for (const MetricStat& st : summary.metrics) j[st.name] = StatJson(st);
  return j;
}

ordered_json SummaryJson(const Summary& summary, const RunInfo& run) {
  ordered_json j;
  j["metrics"] = MetricsJson(summary);
  ordered_json counts;
  counts["episodes"] = summary.episodes;
  counts["success"] = summary.successes;
  for (const auto& [name, n] : summary.end_counts) counts[name] = n;
  j["counts"] = counts;
  ordered_json timing;
  timing["total_s"] = JsonNumber(summary.timing.total_wall_s);
  timing["total_steps"] = JsonNumber(summary.timing.total_steps);
  timing["steps_per_s"] = JsonNumber(summary.timing.steps_per_s);
  timing["real_time_factor"] = StatJson(summary.timing.real_time_factor);
  j["timing"] = timing;
  j["config"] = run.config;
  j["version"] = run.version;
  j["episodes"] = summary.episodes;
  j["controller"] = run.controller;
  j["colon"] = run.colon;
  return j;
}

std::string SummaryJsonText(const Summary& summary, const RunInfo& run) {
  return SummaryJson(summary, run).dump(2) + "\n";
}

void WriteSummaryJson(const std::string& path, const Summary& summary, const RunInfo& run) {
  WriteFileAtomic(path, SummaryJsonText(summary, run));
}

SummaryFile ReadSummaryJson(const std::string& path) {
  const std::string text = ReadFile(path, "summary");
  ordered_json j = ordered_json::parse(text, nullptr, /*allow_exceptions=*/false);
  if (j.is_discarded() || !j.is_object())
    throw Error(path + ": not valid JSON; hint: expected a summary.json from colonsim eval");
  if (!j.contains("metrics") || !j["metrics"].is_object())
    throw Error(path + ": no \"metrics\" object; hint: expected a summary.json from colonsim eval");
  SummaryFile f;
  for (const auto& [name, stat] : j["metrics"].items()) {
    if (!stat.is_object())
      throw Error(path + ": metric '" + name + "' is not an object; hint: {mean, std, n}");
    f.summary.metrics.push_back(StatFromJson(name, stat));
  }
  if (j.contains("counts") && j["counts"].is_object()) {
    for (const auto& [name, n] : j["counts"].items()) {
      if (!n.is_number_integer()) continue;
      if (name == "episodes") continue;
      if (name == "success")
        f.summary.successes = n.get<int>();
      else
        f.summary.end_counts.emplace_back(name, n.get<int>());
    }
  }
  if (j.contains("episodes") && j["episodes"].is_number_integer())
    f.summary.episodes = j["episodes"].get<int>();
  if (j.contains("timing") && j["timing"].is_object()) {
    const ordered_json& t = j["timing"];
    if (t.contains("total_s")) f.summary.timing.total_wall_s = JsonToDouble(t["total_s"]);
    if (t.contains("total_steps")) f.summary.timing.total_steps = JsonToDouble(t["total_steps"]);
    if (t.contains("steps_per_s")) f.summary.timing.steps_per_s = JsonToDouble(t["steps_per_s"]);
    if (t.contains("real_time_factor") && t["real_time_factor"].is_object())
      f.summary.timing.real_time_factor = StatFromJson("real_time_factor", t["real_time_factor"]);
  }
  auto str = [&j](const char* key) {
    return j.contains(key) && j[key].is_string() ? j[key].get<std::string>() : std::string();
  };
  f.run.version = str("version");
  f.run.controller = str("controller");
  f.run.colon = str("colon");
  if (j.contains("config")) f.run.config = j["config"];
  return f;
}

}  // namespace colonsim::metrics
