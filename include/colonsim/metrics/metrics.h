// The paper's navigation metrics (Table "Navigation parameters": TOI,
// perforations, normalised distance, average LD; the jerk index of Results)
// and our extras (success, progress, real-time factor), per episode and
// summarised over a run.
//
// Definitions (also in summary.json's reader's hands, so keep them stable):
//   toi_s          time of insertion: from the start of the first step in which
//                  the tip moved (> motion_threshold_mm from its first recorded
//                  position, or a nonzero commanded insertion) to the end of the
//                  step that reached the caecum. Failed episodes: NaN, so they
//                  are left out of the mean (the paper measures TOI only to the
//                  caecum); the summary's "n" of toi_s is the number of successes.
//   normalized_distance  path_mm / centreline length. path_mm is the path
//                  length (sum of step-to-step distances) of the capsule body's
//                  centre (StepRecord::center_mm): the paper measures the
//                  position of the endoscope tip body. The camera point at the
//                  capsule's front swings sideways with every steering step, so
//                  its path (camera_path_mm, reported beside) is longer.
//   average_ld     mean LD over the steps with the lumen detected (NaN if none).
//   escapes        steps in which the capsule's centre or front ended outside the
//                  deformed wall and the world put it back (physics::WallState).
//   outside_steps  steps whose end state has the capsule centre or the camera
//                  outside the deformed wall by a brute-force ray-parity test over
//                  every triangle (eval --check-inside); NaN when not checked.
//   jerk_index_cm_s3  RMS jerk: sqrt(mean_k |x'''(t_k)|^2), the square root of
//                  Shadmehr's jerk cost (integral of squared jerk) divided by its
//                  duration, so it stays in cm/s^3. x is the capsule centre (the
//                  body position, as for normalized_distance) smoothed
//                  by a centred moving average of jerk_smoothing_window samples
//                  (only full windows); x''' is the central difference
//                  (x[k+2] - 2x[k+1] + 2x[k-1] - x[k-2]) / (2 dt^3). Both steps are
//                  exact for cubics, so x = a t^3 gives 6a. NaN if too few steps.
//   Summary std    sample standard deviation (n - 1); 0 when n == 1.
#ifndef COLONSIM_METRICS_METRICS_H_
#define COLONSIM_METRICS_METRICS_H_

#include <cstdint>
#include <string>
#include <vector>

#include "colonsim/metrics/trajectory.h"

namespace colonsim::metrics {

struct MetricsOptions {
  double motion_threshold_mm = 1.0;  // displacement that counts as "the tip moved" (TOI start)
  int jerk_smoothing_window = 5;     // odd; 1 = no smoothing (5 samples = 1/6 s at 30 Hz)
};

struct EpisodeMetrics {
  int index = 0;
  uint64_t seed = 0;
  EpisodeEnd end = EpisodeEnd::kHorizon;
  // deterministic (a function of seed and config)
  double success = 0;              // 1 if the caecum was reached
  double toi_s = 0;                // NaN if not successful
  double perforations = 0;         // final cumulative count
  double escapes = 0;              // capsule escapes through the wall the world caught and undid
  double outside_steps = 0;        // steps ending outside the wall by the independent check (NaN: unchecked)
  double normalized_distance = 0;  // path_mm (the capsule centre's) / centreline length
  double average_ld = 0;           // over detected steps only
  double detected_fraction = 0;    // share of steps with the lumen detected
  double longest_blind_s = 0;      // longest stretch of consecutive steps without a detected lumen
  double jerk_index_cm_s3 = 0;
  double progress = 0;  // furthest centreline fraction reached
  double steps = 0;
  double sim_time_s = 0;      // steps * dt
  double path_mm = 0;         // path length of the capsule's centre
  double camera_path_mm = 0;  // path length of the camera point at the capsule's front
  double max_wall_mm = 0;     // largest wall displacement of the episode
  // supervision (0 without it)
  double interventions_override = 0;  // times the user took over on unsafe motion
  double interventions_demanded = 0;  // times the controller asked for the user
  double manual_time_s = 0;           // time the user drove (a workload proxy)
  double manual_time_fraction = 0;    // its share of the episode
  double mean_reward = 0;
  double episode_return = 0;  // undiscounted sum of rewards
  // wall-clock (not deterministic; never in summary.json "metrics")
  double wall_clock_s = 0;
  double real_time_factor = 0;  // sim_time_s / wall_clock_s
};

// mean and spread of one metric over the episodes where it is not NaN
struct MetricStat {
  std::string name;
  double mean = 0;  // NaN when n == 0
  double std = 0;   // sample std; 0 when n == 1, NaN when n == 0
  int n = 0;
  double ci95 = 0;  // half-width of the mean's 95% confidence interval (Student's t); NaN when n < 2
};

struct TimingStats {
  double total_wall_s = 0;  // sum of the episodes' wall-clock time
  double total_steps = 0;
  double steps_per_s = 0;       // total_steps / total_wall_s
  MetricStat real_time_factor;  // over episodes
};

struct Summary {
  int episodes = 0;
  int successes = 0;
  std::vector<std::pair<std::string, int>> end_counts;  // every EndName, in AllEnds order
  std::vector<MetricStat> metrics;                      // MetricKeys() order
  TimingStats timing;
};

// ---------------------------------------------------------------------------
//                              per episode
// ---------------------------------------------------------------------------

// every metric of one episode
EpisodeMetrics ComputeMetrics(const Episode& episode, const MetricsOptions& options = {});

// sum of the distances between consecutive positions (units of the positions)
double PathLength(const std::vector<Eigen::Vector3d>& positions);

// TOI as defined above, NaN when `episode` did not reach the caecum
double TimeOfInsertion(const Episode& episode, double motion_threshold_mm = 1.0);

// RMS jerk (units of the positions / s^3) of positions sampled every dt_s;
// NaN when there are fewer than smoothing_window + 4 samples
double RmsJerk(const std::vector<Eigen::Vector3d>& positions, double dt_s, int smoothing_window);

// ---------------------------------------------------------------------------
//                              over a run
// ---------------------------------------------------------------------------

// the deterministic metric keys in file order (summary.json "metrics", episodes.csv)
const std::vector<std::string>& MetricKeys();

// the value of the metric `key` of `m`; throws colonsim::Error on an unknown key
double MetricValue(const EpisodeMetrics& m, const std::string& key);

// mean +- sample std of `values`, skipping NaNs
MetricStat Stat(const std::string& name, const std::vector<double>& values);

// mean and std of every metric (NaNs skipped), end counts and timing
Summary Summarize(const std::vector<EpisodeMetrics>& episodes);

// the stat called `name`, or nullptr
const MetricStat* FindMetric(const Summary& summary, const std::string& name);

}  // namespace colonsim::metrics

#endif  // COLONSIM_METRICS_METRICS_H_
