#include "colonsim/metrics/metrics.h"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <limits>

#include "colonsim/common/error.h"

namespace colonsim::metrics {
namespace {

constexpr double kDt = 1.0 / 30.0;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// an episode of `n` steps whose capsule (centre and camera alike) follows
// x(t) (mm), stamped at the end of each step
Episode MakeEpisode(int n, const std::function<Eigen::Vector3d(double)>& x,
                    EpisodeEnd end = EpisodeEnd::kCaecum, double centerline_mm = 1000) {
  Episode e;
  e.dt_s = kDt;
  e.end = end;
  e.centerline_mm = centerline_mm;
  e.wall_clock_s = 2.0;
  for (int k = 0; k < n; ++k) {
    StepRecord r;
    r.time_s = (k + 1) * kDt;
    r.tip_mm = x(r.time_s);
    r.center_mm = r.tip_mm;
    r.detected = true;
    r.ld = 0.25;
    r.insertion_mm_s = 10;
    r.reward = 0.5;
    e.steps.push_back(r);
  }
  return e;
}

TEST(MetricsTest, StraightLineAtConstantSpeed) {
  // 10 mm/s along a fixed direction for 300 steps (10 s): 100 mm of path
  const Eigen::Vector3d dir = Eigen::Vector3d(1, 2, 2).normalized();
  Episode e = MakeEpisode(
      300, [&](double t) -> Eigen::Vector3d { return Eigen::Vector3d(5, 0, 0) + 10 * t * dir; },
      EpisodeEnd::kCaecum, 200);
  const EpisodeMetrics m = ComputeMetrics(e);
  // path from the first to the last record: 299 intervals of 1/3 mm
  EXPECT_NEAR(m.path_mm, 299 * 10 * kDt, 1e-9);
  EXPECT_NEAR(m.normalized_distance, 299 * 10 * kDt / 200, 1e-12);
  EXPECT_NEAR(m.jerk_index_cm_s3, 0.0, 1e-6);
  EXPECT_EQ(m.success, 1);
  EXPECT_NEAR(m.toi_s, 10.0, 1e-9);  // insertion from the first step: all 300 steps
  EXPECT_NEAR(m.sim_time_s, 10.0, 1e-12);
  EXPECT_NEAR(m.real_time_factor, 5.0, 1e-12);
  EXPECT_NEAR(m.episode_return, 150.0, 1e-9);
  EXPECT_NEAR(m.mean_reward, 0.5, 1e-12);
  EXPECT_EQ(m.steps, 300);
}

TEST(MetricsTest, DistanceAndJerkFollowTheCentreNotTheSwingingCamera) {
  // the centre goes straight at 10 mm/s; the camera, 18 mm ahead, swings
  // 0.4 mm sideways every step as steering turns the capsule back and forth
  constexpr int kSteps = 300;
  Episode e = MakeEpisode(
      kSteps, [](double t) { return Eigen::Vector3d(0, 0, 10 * t); }, EpisodeEnd::kCaecum, 100);
  for (int k = 0; k < kSteps; ++k)
    e.steps[k].tip_mm = e.steps[k].center_mm + Eigen::Vector3d(k % 2 ? 0.4 : -0.4, 0, 18);
  const EpisodeMetrics m = ComputeMetrics(e);
  const double straight_mm = (kSteps - 1) * 10 * kDt;
  EXPECT_NEAR(m.path_mm, straight_mm, 1e-9);
  EXPECT_NEAR(m.normalized_distance, straight_mm / 100, 1e-12);
  EXPECT_NEAR(m.jerk_index_cm_s3, 0.0, 1e-6);
  // each camera step: 1/3 mm ahead and 0.8 mm across
  EXPECT_NEAR(m.camera_path_mm, (kSteps - 1) * std::hypot(10 * kDt, 0.8), 1e-9);
  EXPECT_GT(m.camera_path_mm, 2 * m.path_mm);
  EXPECT_EQ(MetricValue(m, "camera_path_mm"), m.camera_path_mm);
}

TEST(MetricsTest, JerkOfCubicIsSixA) {
  // x(t) = a t^3 in cm has jerk 6a cm/s^3 everywhere; positions are in mm
  const double a_cm = 0.7;
  Episode e =
      MakeEpisode(200, [&](double t) { return Eigen::Vector3d(10 * a_cm * t * t * t, 3, 0); });
  for (int window : {1, 5, 9}) {
    MetricsOptions opt;
    opt.jerk_smoothing_window = window;
    EXPECT_NEAR(ComputeMetrics(e, opt).jerk_index_cm_s3, 6 * a_cm, 1e-4 * 6 * a_cm) << window;
  }
}

TEST(MetricsTest, JerkOfCubicAlongDiagonalAddsInQuadrature) {
  // same cubic on two axes: |jerk| = sqrt(2) * 6a
  const double a_cm = 0.2;
  Episode e = MakeEpisode(150, [&](double t) {
    const double x = 10 * a_cm * t * t * t;
    return Eigen::Vector3d(x, x, 0);
  });
  EXPECT_NEAR(ComputeMetrics(e).jerk_index_cm_s3, std::sqrt(2.0) * 6 * a_cm, 1e-4);
}

TEST(MetricsTest, JerkIsRootMeanSquare) {
  // x = A sin(w t) has jerk -A w^3 cos(w t), whose RMS is A w^3 / sqrt(2)
  // (a mean-magnitude index would give 2 A w^3 / pi instead)
  const double amp_cm = 1.0, w = 2.0;
  std::vector<Eigen::Vector3d> x;
  const int n = 30 * 2 * 314;  // ~200 periods, so the sampled mean is the analytic one
  for (int k = 0; k < n; ++k) x.emplace_back(amp_cm * std::sin(w * k * kDt), 0, 0);
  EXPECT_NEAR(RmsJerk(x, kDt, 1), amp_cm * w * w * w / std::sqrt(2.0), 0.02);
}

TEST(MetricsTest, JerkNeedsEnoughSamples) {
  std::vector<Eigen::Vector3d> x(8, Eigen::Vector3d::Zero());
  EXPECT_TRUE(std::isnan(RmsJerk(x, kDt, 5)));  // 8 < 5 + 4
  x.resize(9, Eigen::Vector3d::Zero());
  EXPECT_EQ(RmsJerk(x, kDt, 5), 0.0);
  EXPECT_TRUE(std::isnan(RmsJerk(x, 0.0, 5)));
}

TEST(MetricsTest, ToiStartsAtFirstMotionAfterStationaryLeadIn) {
  // 60 stationary steps (no insertion, tip still), then 240 steps at 10 mm/s
  Episode e = MakeEpisode(300, [](double t) {
    const double t0 = 60 * kDt;
    return Eigen::Vector3d(t > t0 ? 10 * (t - t0) : 0, 0, 0);
  });
  for (int k = 0; k < 60; ++k) e.steps[k].insertion_mm_s = 0;
  EXPECT_NEAR(ComputeMetrics(e).toi_s, 240 * kDt, 1e-9);
}

TEST(MetricsTest, ToiStartsWhenTheTipDriftsWithoutInsertion) {
  // no commanded insertion at all, the tip drifts 0.15 mm per step: step 7 is
  // the first more than 1 mm (1.05) from the first record
  Episode e = MakeEpisode(100, [](double t) { return Eigen::Vector3d(0, 0, 4.5 * t); });
  for (auto& s : e.steps) s.insertion_mm_s = 0;
  EXPECT_NEAR(ComputeMetrics(e).toi_s, (100 - 7) * kDt, 1e-9);
}

TEST(MetricsTest, ToiIsNanForFailedEpisodes) {
  for (EpisodeEnd end : {EpisodeEnd::kBackAtStart, EpisodeEnd::kHorizon, EpisodeEnd::kFailure,
                         EpisodeEnd::kInterrupted}) {
    Episode e = MakeEpisode(
        50, [](double t) { return Eigen::Vector3d(t, 0, 0); }, end);
    const EpisodeMetrics m = ComputeMetrics(e);
    EXPECT_TRUE(std::isnan(m.toi_s)) << EndName(end);
    EXPECT_EQ(m.success, 0);
  }
}

TEST(MetricsTest, AverageLdOnlyOverDetectedSteps) {
  Episode e = MakeEpisode(10, [](double) { return Eigen::Vector3d::Zero(); });
  for (int k = 0; k < 10; ++k) {
    e.steps[k].detected = k % 2 == 0;                       // 5 detected steps with ld 0.1..0.5
    e.steps[k].ld = k % 2 == 0 ? 0.1 * (k / 2 + 1) : 0.99;  // lost steps carry junk
  }
  const EpisodeMetrics m = ComputeMetrics(e);
  EXPECT_NEAR(m.average_ld, 0.3, 1e-12);
  EXPECT_NEAR(m.detected_fraction, 0.5, 1e-12);
  for (auto& s : e.steps) s.detected = false;
  EXPECT_TRUE(std::isnan(ComputeMetrics(e).average_ld));
}

TEST(MetricsTest, LongestBlindIsTheLongestRunWithoutALumen) {
  // lost at steps 1-2, 4-7 and 9: the longest run is 4 steps
  Episode e = MakeEpisode(10, [](double) { return Eigen::Vector3d::Zero(); });
  const bool seen[] = {true, false, false, true, false, false, false, false, true, false};
  for (int k = 0; k < 10; ++k) e.steps[k].detected = seen[k];
  EXPECT_NEAR(ComputeMetrics(e).longest_blind_s, 4 * kDt, 1e-12);
  for (auto& s : e.steps) s.detected = true;
  EXPECT_EQ(ComputeMetrics(e).longest_blind_s, 0);
  for (auto& s : e.steps) s.detected = false;
  EXPECT_NEAR(ComputeMetrics(e).longest_blind_s, 10 * kDt, 1e-12);
}

TEST(MetricsTest, PerforationsProgressAndWallAreFinalOrMax) {
  Episode e = MakeEpisode(6, [](double) { return Eigen::Vector3d::Zero(); });
  const int perf[] = {0, 1, 1, 2, 3, 3};
  const double prog[] = {0.1, 0.3, 0.25, 0.5, 0.45, 0.4};
  const double wall[] = {0, 5, 31, 12, 40, 2};
  for (int k = 0; k < 6; ++k) {
    e.steps[k].perforations = perf[k];
    e.steps[k].progress = prog[k];
    e.steps[k].max_wall_displacement_mm = wall[k];
  }
  const EpisodeMetrics m = ComputeMetrics(e);
  EXPECT_EQ(m.perforations, 3);
  EXPECT_EQ(m.progress, 0.5);
  EXPECT_EQ(m.max_wall_mm, 40);
}

TEST(MetricsTest, EmptyEpisodeIsNanNotACrash) {
  Episode e;
  e.end = EpisodeEnd::kInterrupted;
  const EpisodeMetrics m = ComputeMetrics(e);
  EXPECT_EQ(m.steps, 0);
  EXPECT_TRUE(std::isnan(m.normalized_distance));
  EXPECT_TRUE(std::isnan(m.jerk_index_cm_s3));
  EXPECT_TRUE(std::isnan(m.toi_s));
}

TEST(MetricsTest, UnknownCentrelineGivesNanDistance) {
  Episode e = MakeEpisode(
      10, [](double t) { return Eigen::Vector3d(t, 0, 0); }, EpisodeEnd::kHorizon, 0);
  EXPECT_TRUE(std::isnan(ComputeMetrics(e).normalized_distance));
}

TEST(SummaryTest, StatIsSampleStdAndSkipsNans) {
  const MetricStat st = Stat("x", {1, kNaN, 2, 3, kNaN, 4});
  EXPECT_EQ(st.n, 4);
  EXPECT_DOUBLE_EQ(st.mean, 2.5);
  EXPECT_NEAR(st.std, std::sqrt(5.0 / 3.0), 1e-12);  // sum of squares 5, n - 1 = 3
  EXPECT_NEAR(st.ci95, 3.182 * std::sqrt(5.0 / 3.0) / 2.0, 1e-9);  // t(0.975, 3) std / sqrt(4)
  std::vector<double> many(100);
  for (int i = 0; i < 100; ++i) many[i] = i % 2;  // std 0.5025; t(0.975, 99) = 1.984
  EXPECT_NEAR(Stat("x", many).ci95, 1.984 * Stat("x", many).std / 10.0, 1e-3);
  const MetricStat one = Stat("x", {7, kNaN});
  EXPECT_EQ(one.n, 1);
  EXPECT_EQ(one.mean, 7);
  EXPECT_EQ(one.std, 0);
  EXPECT_TRUE(std::isnan(one.ci95));
  const MetricStat none = Stat("x", {kNaN});
  EXPECT_EQ(none.n, 0);
  EXPECT_TRUE(std::isnan(none.mean));
}

TEST(SummaryTest, SummarizesEveryMetricAndCountsEnds) {
  std::vector<EpisodeMetrics> eps(3);
  eps[0].end = EpisodeEnd::kCaecum;
  eps[0].success = 1;
  eps[0].toi_s = 100;
  eps[0].perforations = 1;
  eps[1].end = EpisodeEnd::kCaecum;
  eps[1].success = 1;
  eps[1].toi_s = 120;
  eps[1].perforations = 3;
  eps[2].end = EpisodeEnd::kHorizon;
  eps[2].toi_s = kNaN;
  eps[2].perforations = 5;
  for (auto& m : eps) {
    m.steps = 300;
    m.wall_clock_s = 1.5;
    m.real_time_factor = 10.0 / 1.5;
  }
  const Summary s = Summarize(eps);
  EXPECT_EQ(s.episodes, 3);
  EXPECT_EQ(s.successes, 2);
  ASSERT_EQ(s.metrics.size(), MetricKeys().size());
  for (size_t i = 0; i < s.metrics.size(); ++i) EXPECT_EQ(s.metrics[i].name, MetricKeys()[i]);
  const MetricStat* toi = FindMetric(s, "toi_s");
  ASSERT_NE(toi, nullptr);
  EXPECT_EQ(toi->n, 2);
  EXPECT_DOUBLE_EQ(toi->mean, 110);
  EXPECT_NEAR(toi->std, std::sqrt(200.0), 1e-9);
  const MetricStat* perf = FindMetric(s, "perforations");
  EXPECT_DOUBLE_EQ(perf->mean, 3);
  EXPECT_DOUBLE_EQ(perf->std, 2);
  EXPECT_NEAR(FindMetric(s, "success")->mean, 2.0 / 3.0, 1e-12);
  EXPECT_EQ(FindMetric(s, "no_such_metric"), nullptr);
  EXPECT_EQ(s.end_counts[0], std::make_pair(std::string("caecum"), 2));
  EXPECT_EQ(s.end_counts[2], std::make_pair(std::string("horizon"), 1));
  EXPECT_DOUBLE_EQ(s.timing.total_wall_s, 4.5);
  EXPECT_DOUBLE_EQ(s.timing.steps_per_s, 200);
  EXPECT_NEAR(s.timing.real_time_factor.mean, 10.0 / 1.5, 1e-12);
}

TEST(SummaryTest, RequiredKeysArePresentAndWallClockIsNot) {
  const auto& keys = MetricKeys();
  for (const char* k : {"success", "toi_s", "perforations", "normalized_distance", "average_ld",
                        "jerk_index_cm_s3", "progress"})
    EXPECT_NE(std::find(keys.begin(), keys.end(), k), keys.end()) << k;
  EXPECT_EQ(std::find(keys.begin(), keys.end(), "real_time_factor"), keys.end());
  EXPECT_EQ(std::find(keys.begin(), keys.end(), "wall_clock_s"), keys.end());
  EXPECT_THROW(MetricValue(EpisodeMetrics{}, "bogus"), Error);
}

}  // namespace
}  // namespace colonsim::metrics
