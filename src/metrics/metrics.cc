#include "colonsim/metrics/metrics.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "colonsim/common/error.h"

namespace colonsim::metrics {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kMmPerCm = 10.0;

// one row of the key table: the file name of a metric and how to read it
struct MetricField {
  const char* key;
  double (*get)(const EpisodeMetrics&);
};

// the single place that fixes the names and order of the deterministic metrics
const std::vector<MetricField>& Fields() {
  static const std::vector<MetricField> kFields = {
      {"success", [](const EpisodeMetrics& m) { return m.success; }},
      {"toi_s", [](const EpisodeMetrics& m) { return m.toi_s; }},
      {"perforations", [](const EpisodeMetrics& m) { return m.perforations; }},
      {"escapes", [](const EpisodeMetrics& m) { return m.escapes; }},
      {"outside_steps", [](const EpisodeMetrics& m) { return m.outside_steps; }},
      {"normalized_distance", [](const EpisodeMetrics& m) { return m.normalized_distance; }},
      {"average_ld", [](const EpisodeMetrics& m) { return m.average_ld; }},
      {"detected_fraction", [](const EpisodeMetrics& m) { return m.detected_fraction; }},
      {"longest_blind_s", [](const EpisodeMetrics& m) { return m.longest_blind_s; }},
      {"jerk_index_cm_s3", [](const EpisodeMetrics& m) { return m.jerk_index_cm_s3; }},
      {"progress", [](const EpisodeMetrics& m) { return m.progress; }},
      {"steps", [](const EpisodeMetrics& m) { return m.steps; }},
      {"sim_time_s", [](const EpisodeMetrics& m) { return m.sim_time_s; }},
      {"path_mm", [](const EpisodeMetrics& m) { return m.path_mm; }},
      {"camera_path_mm", [](const EpisodeMetrics& m) { return m.camera_path_mm; }},
      {"max_wall_mm", [](const EpisodeMetrics& m) { return m.max_wall_mm; }},
      {"interventions_override", [](const EpisodeMetrics& m) { return m.interventions_override; }},
      {"interventions_demanded", [](const EpisodeMetrics& m) { return m.interventions_demanded; }},
      {"manual_time_s", [](const EpisodeMetrics& m) { return m.manual_time_s; }},
      {"manual_time_fraction", [](const EpisodeMetrics& m) { return m.manual_time_fraction; }},
      {"mean_reward", [](const EpisodeMetrics& m) { return m.mean_reward; }},
      {"return", [](const EpisodeMetrics& m) { return m.episode_return; }},
  };
  return kFields;
}

// centred moving average over full windows only: a truncated window at the
// ends would bias the derivative there, and the symmetric full window keeps
// cubics cubic (it adds only a linear term), so the jerk of a t^3 survives
std::vector<Eigen::Vector3d> Smooth(const std::vector<Eigen::Vector3d>& x, int window) {
  if (window <= 1) return x;
  const int half = window / 2;
  const int n = static_cast<int>(x.size());
  std::vector<Eigen::Vector3d> out;
  if (n < window) return out;
  out.reserve(n - 2 * half);
  for (int k = half; k < n - half; ++k) {
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    for (int j = -half; j <= half; ++j) sum += x[k + j];
    out.push_back(sum / (2 * half + 1));
  }
  return out;
}

}  // namespace

double PathLength(const std::vector<Eigen::Vector3d>& positions) {
  double length = 0;
  for (size_t k = 1; k < positions.size(); ++k) length += (positions[k] - positions[k - 1]).norm();
  return length;
}

double TimeOfInsertion(const Episode& episode, double motion_threshold_mm) {
  const auto& s = episode.steps;
  if (episode.end != EpisodeEnd::kCaecum || s.empty()) return kNaN;
  size_t first = s.size() - 1;  // never moved yet at the caecum: count the last step only
  for (size_t k = 0; k < s.size(); ++k) {
    if (s[k].insertion_mm_s != 0 || (s[k].tip_mm - s[0].tip_mm).norm() > motion_threshold_mm) {
      first = k;
      break;
    }
  }
  // time_s stamps the end of a step, so the motion began one dt before it
  return s.back().time_s - (s[first].time_s - episode.dt_s);
}

double RmsJerk(const std::vector<Eigen::Vector3d>& positions, double dt_s, int smoothing_window) {
  if (dt_s <= 0) return kNaN;
  if (smoothing_window < 1) smoothing_window = 1;
  if (smoothing_window % 2 == 0) ++smoothing_window;  // a centred window needs an odd size
  const std::vector<Eigen::Vector3d> x = Smooth(positions, smoothing_window);
  const int n = static_cast<int>(x.size());
  if (n < 5) return kNaN;
  const double denom = 2 * dt_s * dt_s * dt_s;
  double sum_sq = 0;
  for (int k = 2; k < n - 2; ++k) {
    const Eigen::Vector3d jerk = (x[k + 2] - 2 * x[k + 1] + 2 * x[k - 1] - x[k - 2]) / denom;
    sum_sq += jerk.squaredNorm();
  }
  return std::sqrt(sum_sq / (n - 4));
}

EpisodeMetrics ComputeMetrics(const Episode& episode, const MetricsOptions& options) {
  EpisodeMetrics m;
  m.index = episode.index;
  m.seed = episode.seed;
  m.end = episode.end;
  const auto& s = episode.steps;
  m.success = episode.end == EpisodeEnd::kCaecum ? 1 : 0;
  m.steps = static_cast<double>(s.size());
  m.sim_time_s = m.steps * episode.dt_s;
  m.wall_clock_s = episode.wall_clock_s;
  m.real_time_factor = episode.wall_clock_s > 0 ? m.sim_time_s / episode.wall_clock_s : kNaN;
  m.toi_s = TimeOfInsertion(episode, options.motion_threshold_mm);
  if (s.empty()) {
    m.normalized_distance = m.average_ld = m.detected_fraction = m.longest_blind_s = m.jerk_index_cm_s3 = kNaN;
    m.mean_reward = kNaN;
    return m;
  }

  double ld_sum = 0;
  int detected = 0;
  int blind_run = 0, longest_blind = 0;  // steps without a detected lumen, consecutive
  int perforations = 0, escapes = 0, outside = 0;
  bool checked = false;
  std::vector<Eigen::Vector3d> centers_mm, cameras_mm;
  centers_mm.reserve(s.size());
  cameras_mm.reserve(s.size());
  int previous_supervision = 0, manual_steps = 0;
  for (const StepRecord& r : s) {
    // an intervention is a switch from the controller to the user
    if (previous_supervision == 0 && r.supervision == 1) ++m.interventions_override;
    if (previous_supervision == 0 && r.supervision == 2) ++m.interventions_demanded;
    previous_supervision = r.supervision;
    manual_steps += r.supervision != 0;
    if (r.detected) {
      ld_sum += r.ld;
      ++detected;
    }
    blind_run = r.detected ? 0 : blind_run + 1;
    longest_blind = std::max(longest_blind, blind_run);
    // the count is cumulative; max guards against a reset mid-record
    perforations = std::max(perforations, r.perforations);
    escapes = std::max(escapes, r.escapes);
    checked = checked || r.outside >= 0;
    outside += r.outside > 0;
    m.progress = std::max(m.progress, r.progress);
    m.max_wall_mm = std::max(m.max_wall_mm, r.max_wall_displacement_mm);
    m.episode_return += r.reward;
    centers_mm.push_back(r.center_mm);
    cameras_mm.push_back(r.tip_mm);
  }
  // the body's centre, not the swinging camera point (metrics.h)
  m.path_mm = PathLength(centers_mm);
  m.camera_path_mm = PathLength(cameras_mm);
  m.normalized_distance = episode.centerline_mm > 0 ? m.path_mm / episode.centerline_mm : kNaN;
  m.perforations = perforations;
  m.escapes = escapes;
  m.outside_steps = checked ? outside : kNaN;
  m.average_ld = detected > 0 ? ld_sum / detected : kNaN;
  m.detected_fraction = static_cast<double>(detected) / s.size();
  m.longest_blind_s = longest_blind * episode.dt_s;
  m.manual_time_s = manual_steps * episode.dt_s;
  m.manual_time_fraction = static_cast<double>(manual_steps) / s.size();
  m.mean_reward = m.episode_return / s.size();
  // jerk is linear in the positions: mm/s^3 to cm/s^3 after the fact
  m.jerk_index_cm_s3 = RmsJerk(centers_mm, episode.dt_s, options.jerk_smoothing_window) / kMmPerCm;
  return m;
}

const std::vector<std::string>& MetricKeys() {
  static const std::vector<std::string> kKeys = [] {
    std::vector<std::string> keys;
    for (const MetricField& f : Fields()) keys.push_back(f.key);
    return keys;
  }();
  return kKeys;
}

double MetricValue(const EpisodeMetrics& m, const std::string& key) {
  for (const MetricField& f : Fields())
    if (key == f.key) return f.get(m);
  throw Error("unknown metric '" + key +
              "'; hint: one of success, toi_s, perforations, "
              "normalized_distance, average_ld, jerk_index_cm_s3, progress, ...");
}

namespace {

// Student's t at 97.5% with df degrees of freedom: exact to 3 decimals up to
// 30, then the Cornish-Fisher expansion around the normal's 1.96
double StudentT975(int df) {
  static constexpr double kTable[] = {12.706, 4.303, 3.182, 2.776, 2.571, 2.447, 2.365, 2.306, 2.262, 2.228,
                                      2.201,  2.179, 2.160, 2.145, 2.131, 2.120, 2.110, 2.101, 2.093, 2.086,
                                      2.080,  2.074, 2.069, 2.064, 2.060, 2.056, 2.052, 2.048, 2.045, 2.042};
  if (df <= 30) return kTable[df - 1];
  const double z = 1.959964, d = df;
  return z + (z * z * z + z) / (4 * d) + (5 * std::pow(z, 5) + 16 * z * z * z + 3 * z) / (96 * d * d);
}

}  // namespace

MetricStat Stat(const std::string& name, const std::vector<double>& values) {
  MetricStat st;
  st.name = name;
  double sum = 0;
  for (double v : values)
    if (!std::isnan(v)) {
      sum += v;
      ++st.n;
    }
  if (st.n == 0) {
    st.mean = st.std = st.ci95 = kNaN;
    return st;
  }
  st.mean = sum / st.n;
  double sq = 0;
  for (double v : values)
    if (!std::isnan(v)) sq += (v - st.mean) * (v - st.mean);
  st.std = st.n > 1 ? std::sqrt(sq / (st.n - 1)) : 0.0;
  st.ci95 = st.n > 1 ? StudentT975(st.n - 1) * st.std / std::sqrt(st.n) : kNaN;
  return st;
}

Summary Summarize(const std::vector<EpisodeMetrics>& episodes) {
  Summary sum;
  sum.episodes = static_cast<int>(episodes.size());
  for (EpisodeEnd e : AllEnds()) {
    int count = 0;
    for (const EpisodeMetrics& m : episodes) count += m.end == e;
    sum.end_counts.emplace_back(EndName(e), count);
    if (e == EpisodeEnd::kCaecum) sum.successes = count;
  }
  std::vector<double> values(episodes.size());
  for (const MetricField& f : Fields()) {
    for (size_t i = 0; i < episodes.size(); ++i) values[i] = f.get(episodes[i]);
    sum.metrics.push_back(Stat(f.key, values));
  }
  for (size_t i = 0; i < episodes.size(); ++i) {
    values[i] = episodes[i].real_time_factor;
    sum.timing.total_wall_s += episodes[i].wall_clock_s;
    sum.timing.total_steps += episodes[i].steps;
  }
  sum.timing.real_time_factor = Stat("real_time_factor", values);
  sum.timing.steps_per_s =
      sum.timing.total_wall_s > 0 ? sum.timing.total_steps / sum.timing.total_wall_s : kNaN;
  return sum;
}

const MetricStat* FindMetric(const Summary& summary, const std::string& name) {
  for (const MetricStat& st : summary.metrics)
    if (st.name == name) return &st;
  return nullptr;
}

}  // namespace colonsim::metrics
