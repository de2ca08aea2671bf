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

env::Action RandomController::Act(const Image&, const vision::Lumen&) {
  std::uniform_int_distribution<int> d(-1, 1);
  env::Action a;
  a.pitch = d(rng_);
  a.yaw = d(rng_);
  a.roll = d(rng_);
  return a;
}

}  // namespace colonsim::control
