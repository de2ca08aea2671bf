#include "colonsim/control/supervisor.h"

#include <algorithm>
#include <cmath>

namespace colonsim::control {

SupervisionConfig SupervisionConfigFromYaml(const Config& cfg) {
  SupervisionConfig c;
  c.search_steps = cfg.GetInt("search_steps", c.search_steps, 0, 100000);
  c.search_steps_rule_based = cfg.GetInt("search_steps_rule_based", c.search_steps_rule_based, 0, 100000);
  c.unsafe_wall_mm = cfg.GetDouble("unsafe_wall_mm", c.unsafe_wall_mm, 0.1, 1000);
  c.reversal_mm = cfg.GetDouble("reversal_mm", c.reversal_mm, 0.1, 10000);
  c.handback_ld = cfg.GetDouble("handback_ld", c.handback_ld, 0, 1);
  c.lookahead_mm = cfg.GetDouble("lookahead_mm", c.lookahead_mm, 1, 500);
  c.deadband_deg = cfg.GetDouble("deadband_deg", c.deadband_deg, 0, 45);
  return c;
}

void Supervisor::Reset() {
  mode_ = Mode::kAutonomous;
  lost_steps_ = 0;
  overrides_ = 0;
  demands_ = 0;
}

bool Supervisor::Unsafe(const env::EnvInfo& info, double behind_mm) const {
  // pressing the wall, or the motion reversed (behind the furthest point)
  return info.wall.max_displacement_mm > config_.unsafe_wall_mm || behind_mm > config_.reversal_mm;
}

env::Action Supervisor::UserAction(const env::ColonEnv& env) const {
  // the user turns the view towards the centreline a little ahead, one
  // discrete step per axis, as with a joystick
  const env::EnvInfo& info = env.info();
  const auto& cl = env.model().centerline;
  const Eigen::Vector3d target = cl.PointAt(std::min(info.arc_mm + config_.lookahead_mm, cl.length_mm()));
  const Eigen::Vector3d d = target - info.tip.position_mm;
  const double ex = std::atan2(d.dot(info.tip.Right()), d.dot(info.tip.Forward()));
  const double ey = std::atan2(d.dot(info.tip.Down()), d.dot(info.tip.Forward()));
  const double dead = config_.deadband_deg * M_PI / 180.0;
  env::Action a;
  a.manual_insertion = true;
  a.yaw = ex > dead ? 1 : ex < -dead ? -1 : 0;
  a.pitch = ey > dead ? 1 : ey < -dead ? -1 : 0;
  return a;
}

env::Action Supervisor::Filter(const env::ColonEnv& env, const env::Action& autonomous) {
  const env::EnvInfo& info = env.info();
  const auto& cl = env.model().centerline;
  const double behind_mm = info.max_progress * cl.length_mm() - info.arc_mm;
  const bool facing_back = info.tip.Forward().dot(cl.TangentAt(info.arc_mm)) < 0;
  lost_steps_ = info.lumen.detected ? 0 : lost_steps_ + 1;

  if (mode_ == Mode::kAutonomous) {
    if (Unsafe(info, behind_mm)) {
      mode_ = Mode::kOverride;
      ++overrides_;
    } else if (lost_steps_ > search_steps_) {
      mode_ = Mode::kDemanded;
      ++demands_;
    }
  } else {
    // hand back once the lumen is in view near the centre, the wall is let
    // go, and the tip looks and is back on its way in
    const bool settled = info.lumen.detected && info.lumen.ld <= config_.handback_ld &&
                         info.wall.max_displacement_mm <= 0.5 * config_.unsafe_wall_mm &&
                         !facing_back && behind_mm <= 0.5 * config_.reversal_mm;
    if (settled) mode_ = Mode::kAutonomous;
  }
  return mode_ == Mode::kAutonomous ? autonomous : UserAction(env);
}

}  // namespace colonsim::control
