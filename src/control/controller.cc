#include "colonsim/control/controller.h"

#include <algorithm>
#include <cmath>

#include "colonsim/render/view.h"

namespace colonsim::control {

RuleBasedConfig RuleBasedFromConfig(const Config& cfg) {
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

OracleConfig OracleFromConfig(const Config& cfg) {
  OracleConfig c;
  c.lookahead_mm = cfg.GetDouble("lookahead_mm", c.lookahead_mm, 1, 500);
  c.deadband_deg = cfg.GetDouble("deadband_deg", c.deadband_deg, 0, 45);
  c.insert_cone_deg = cfg.GetDouble("insert_cone_deg", c.insert_cone_deg, 1, 90);
  c.detector_insertion = cfg.GetBool("detector_insertion", c.detector_insertion);
  c.centre_lumen_deg = cfg.GetDouble("centre_lumen_deg", c.centre_lumen_deg, 0, 90);
  return c;
}

PolicyConfig PolicyFromConfig(const Config& cfg) {
  PolicyConfig c;
  c.deterministic = cfg.GetBool("deterministic", c.deterministic);
  return c;
}

env::Action SteerAt(const geometry::Pose& tip, const Eigen::Vector3d& target_mm, double deadband_deg) {
  const Eigen::Vector3d d = target_mm - tip.position_mm;
  const double ex = std::atan2(d.dot(tip.Right()), d.dot(tip.Forward()));
  const double ey = std::atan2(d.dot(tip.Down()), d.dot(tip.Forward()));
  const double dead = deadband_deg * M_PI / 180.0;
  env::Action a;
  a.yaw = ex > dead ? 1 : ex < -dead ? -1 : 0;
  a.pitch = ey > dead ? 1 : ey < -dead ? -1 : 0;
  return a;
}

env::Action SteerAtCenterline(const env::ColonEnv& env, double lookahead_mm, double deadband_deg) {
  const env::EnvInfo& info = env.info();
  const auto& cl = env.model().centerline;
  return SteerAt(info.tip, cl.PointAt(std::min(info.arc_mm + lookahead_mm, cl.length_mm())), deadband_deg);
}

namespace {

// whether the detector sees a lumen whose centre, seen from the camera, lies
// within `max_deg` of the centreline 40 mm past the camera: the way on, not
// a dark fold beside it
bool LumenLiesAhead(const env::ColonEnv& env, double max_deg) {
  constexpr double kSightMm = 40;  // a lumen in view lies a few centimetres on (ours)
  const vision::Lumen& lumen = env.info().lumen;
  if (!lumen.detected) return false;
  const auto& cl = env.model().centerline;
  const Eigen::Vector3d target_mm = cl.PointAt(std::min(env.info().arc_mm + kSightMm, cl.length_mm()));
  const Image& frame = env.observation();
  const geometry::Pose& camera = env.info().tip;
  // the pinhole ray through the lumen's centre
  const double f_px = render::FocalLengthPx(env.config().camera, frame.width);
  const Eigen::Vector3d ray = camera.Forward() + (lumen.center_px.x() - 0.5 * (frame.width - 1)) / f_px * camera.Right() +
                              (lumen.center_px.y() - 0.5 * (frame.height - 1)) / f_px * camera.Down();
  const Eigen::Vector3d to_target = target_mm - camera.position_mm;
  const double cos_apart = ray.normalized().dot(to_target.normalized());
  return std::acos(std::clamp(cos_apart, -1.0, 1.0)) <= max_deg * M_PI / 180.0;
}

}  // namespace

env::Action OracleController::ActOn(const env::ColonEnv& env) {
  constexpr int kTrackWindow = 6;  // segments (a CT centreline: ~1 mm each) searched around the last one
  const auto& cl = env.model().centerline;
  // the capsule's centre, not its tip: pressed into the outer wall of a bend
  // the tip lies nearer the centreline beyond the bend, and a target ahead of
  // that point pulls the capsule's body across the inner wall
  geometry::Pose body = env.info().tip;
  body.position_mm = env.world().capsule_center_mm();
  // the first step, and after the world moved the capsule back: from the env's projection
  geometry::CenterlineProjection here;
  if (segment_ >= 0) here = cl.ProjectNear(body.position_mm, segment_, kTrackWindow);
  if (segment_ < 0 || here.distance_mm > 2.0 * env.model().RestRadiusAt(here.arc_mm) + 10.0)
    here = cl.ProjectNear(cl.PointAt(env.info().arc_mm), 0, static_cast<int>(cl.points_mm().size()));
  segment_ = here.segment;
  // the body's axis turns towards the centreline ahead of its centre: it lies
  // along the chord of the bend it is in
  const Eigen::Vector3d target = cl.PointAt(std::min(here.arc_mm + config_.lookahead_mm, cl.length_mm()));
  env::Action a = SteerAt(body, target, config_.deadband_deg);
  // the paper's rule, insert while the lumen is seen, with the true lumen:
  // the centreline ahead lies within the view's central cone
  const Eigen::Vector3d d = target - body.position_mm;
  const double off_deg = std::acos(std::clamp(d.normalized().dot(body.Forward()), -1.0, 1.0)) * 180.0 / M_PI;
  if (config_.centre_lumen_deg > 0 && LumenLiesAhead(env, config_.centre_lumen_deg)) {
    const env::Action c = centring_.Act(env.observation(), env.info().lumen);
    a.pitch = c.pitch, a.yaw = c.yaw;
  }
  a.insertion = off_deg <= config_.insert_cone_deg ? env::Action::Insertion::kPush : env::Action::Insertion::kHold;
  if (config_.detector_insertion) a.insertion = env::Action::Insertion::kAuto;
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
