#include "colonsim/control/controller.h"

#include <algorithm>
#include <cmath>

namespace colonsim::control {

RuleBasedConfig RuleBasedConfigFromYaml(const Config& cfg) {
  RuleBasedConfig c;
  c.beta_per_px = cfg.GetDouble("beta_per_px", c.beta_per_px, 0, 10);
  c.continuous = cfg.GetBool("continuous", c.continuous);
  return c;
}

env::Action RuleBasedController::Act(const Image& frame, const vision::Lumen& lumen) {
  env::Action a;
  if (!lumen.detected) return a;
  // eq. (1) in pixels of a 128-px image, whatever the frame size
  const double scale = 128.0 / frame.width;
  const double ex = scale * (lumen.center_px.x() - 0.5 * (frame.width - 1));
  const double ey = scale * (lumen.center_px.y() - 0.5 * (frame.height - 1));
  a.yaw = std::clamp(config_.beta_per_px * ex, -1.0, 1.0);
  a.pitch = std::clamp(config_.beta_per_px * ey, -1.0, 1.0);
  if (!config_.continuous) {
    // onto {-1, 0, +1}: nearest, so |error| < 0.5 / beta is left alone
    a.yaw = std::round(a.yaw);
    a.pitch = std::round(a.pitch);
  }
  return a;
}

OracleConfig OracleConfigFromYaml(const Config& cfg) {
  OracleConfig c;
  c.lookahead_mm = cfg.GetDouble("lookahead_mm", c.lookahead_mm, 1, 500);
  c.deadband_deg = cfg.GetDouble("deadband_deg", c.deadband_deg, 0, 45);
  return c;
}

env::Action SteerAtCenterline(const env::ColonEnv& env, double lookahead_mm, double deadband_deg) {
  const env::EnvInfo& info = env.info();
  const auto& cl = env.model().centerline;
  const Eigen::Vector3d target = cl.PointAt(std::min(info.arc_mm + lookahead_mm, cl.length_mm()));
  const Eigen::Vector3d d = target - info.tip.position_mm;
  const double ex = std::atan2(d.dot(info.tip.Right()), d.dot(info.tip.Forward()));
  const double ey = std::atan2(d.dot(info.tip.Down()), d.dot(info.tip.Forward()));
  const double dead = deadband_deg * M_PI / 180.0;
  env::Action a;
  a.yaw = ex > dead ? 1 : ex < -dead ? -1 : 0;
  a.pitch = ey > dead ? 1 : ey < -dead ? -1 : 0;
  return a;
}

env::Action OracleController::ActOn(const env::ColonEnv& env) {
  return SteerAtCenterline(env, config_.lookahead_mm, config_.deadband_deg);
}

env::Action RandomController::Act(const Image&, const vision::Lumen&) {
  std::uniform_int_distribution<int> d(-1, 1);
  env::Action a;
  a.pitch = d(rng_);
  a.yaw = d(rng_);
  a.roll = d(rng_);
  return a;
}

}  // namespace colonsim::control
