#include "colonsim/env/colon_env.h"

#include <algorithm>
#include <cmath>

namespace colonsim::env {

const char* EndReasonName(EndReason r) {
  switch (r) {
    case EndReason::kNone: return "none";
    case EndReason::kCaecum: return "caecum";
    case EndReason::kBackAtStart: return "back_at_start";
    case EndReason::kHorizon: return "horizon";
    case EndReason::kFailure: return "failure";
  }
  return "?";
}

ColonEnv::ColonEnv(std::shared_ptr<const geometry::ColonModel> model, const EnvConfig& config)
    : model_(std::move(model)),
      config_(config),
      world_(*model_, config.physics),
      renderer_(model_->mesh, model_->vertex_arc_mm, config.image_size, config.image_size, config.camera),
      detector_(config.lumen) {
  domain_.camera = config_.camera;
}

double ColonEnv::CentringReward(const vision::Lumen& lumen) const {
  if (!lumen.detected) return config_.reward.lost_reward;
  // lumen.ld is |P_L - P_c| / (width / 2); rescale to the configured D_max
  const double d_px = lumen.ld * 0.5 * config_.image_size;
  const double d_max_px = config_.reward.d_max_fraction * config_.image_size;
  return config_.reward.centring_scale * (1.0 - d_px / d_max_px);
}

const Image& ColonEnv::Reset(uint64_t seed) {
  rng_.seed(seed);
  domain_ = DrawDomain(config_.randomization, config_.camera, seed);
  world_.SetVariation(domain_.wall);
  renderer_.SetConfig(domain_.camera, domain_.noise_seed);
  if (view_renderer_) view_renderer_->SetConfig(domain_.camera, ~domain_.noise_seed);
  const auto& cl = model_->centerline;
  start_arc_mm_ = std::min(config_.start_arc_mm + domain_.start_arc_add_mm, 0.5 * cl.length_mm());
  // start on the centreline pointing along it, perturbed
  std::normal_distribution<double> n(0.0, 1.0);
  if (config_.random_start_fraction > 0) {
    // training starts all along the colon, so every bend is met early on
    const double hi = std::max(start_arc_mm_, config_.random_start_fraction * cl.length_mm());
    start_arc_mm_ = std::uniform_real_distribution<double>(start_arc_mm_, hi)(rng_);
  }
  // the capsule body lies behind the camera: point along the chord from a
  // capsule length back to a little ahead, not along the local tangent,
  // which a CT centreline's kinks make point into the wall
  const double body_mm = config_.physics.capsule.length_mm;
  const Eigen::Vector3d t =
      (cl.PointAt(start_arc_mm_ + 10.0) - cl.PointAt(std::max(0.0, start_arc_mm_ - body_mm))).normalized();
  const Eigen::Vector3d u = t.unitOrthogonal(), w = t.cross(u);
  const double noise = config_.reset_position_noise_mm;
  geometry::Pose tip;
  tip.position_mm = cl.PointAt(start_arc_mm_) + noise * (n(rng_) * u + n(rng_) * w);
  const double deg = M_PI / 180.0 * config_.reset_angle_noise_deg;
  Eigen::Vector3d forward = (t + std::tan(deg * n(rng_)) * u + std::tan(deg * n(rng_)) * w).normalized();
  if (domain_.start_tilt_rad > 0) {
    const double az = domain_.start_tilt_azimuth_rad;
    forward = Eigen::AngleAxisd(domain_.start_tilt_rad, std::cos(az) * u + std::sin(az) * w) * forward;
  }
  // the roll about the forward axis is free: draw it uniformly
  std::uniform_real_distribution<double> roll(-M_PI, M_PI);
  tip.orientation = Eigen::AngleAxisd(roll(rng_), forward) *
                    Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), forward);
  world_.Reset(tip);
  info_ = EnvInfo();
  segment_hint_ = cl.Project(tip.position_mm).segment;
  done_ = false;
  Observe();
  return *observation_;
}

void ColonEnv::PlaceTip(const geometry::Pose& tip) {
  world_.Reset(tip);
  segment_hint_ = model_->centerline.Project(tip.position_mm).segment;
  Observe();
}

void ColonEnv::UpdateProgress() {
  // search near the last projection: loops of the colon lie close to each
  // other and a global nearest point could jump between them
  const auto pr = model_->centerline.ProjectNear(info_.tip.position_mm, segment_hint_, 40);
  segment_hint_ = pr.segment;
  info_.arc_mm = pr.arc_mm;
  info_.progress = pr.arc_mm / model_->centerline.length_mm();
  info_.max_progress = std::max(info_.max_progress, info_.progress);
}

void ColonEnv::Observe() {
  info_.tip = world_.tip();
  info_.wall = world_.wall();
  UpdateProgress();
  renderer_.UpdateVertices(world_.surface_vertices_mm());
  info_.light = renderer_.auto_light();
  observation_ = &renderer_.Render(info_.tip);
  info_.lumen = detector_.Detect(*observation_);
}

StepResult ColonEnv::Step(const Action& action) {
  StepResult r;
  if (done_) {
    r.done = true;
    return r;
  }
  // the paper's action strategy: insert only while the lumen is in view
  physics::TipCommand cmd;
  const double rate = config_.rotation_deg_s * M_PI / 180.0;
  auto clamp1 = [](double v) { return std::clamp(v, -1.0, 1.0); };
  // view down = rotation about body x towards +y, i.e. negative about +x
  cmd.pitch_rad_s = -rate * clamp1(action.pitch);
  cmd.yaw_rad_s = rate * clamp1(action.yaw);
  cmd.roll_rad_s = rate * clamp1(action.roll);
  const bool insert = action.insertion == Action::Insertion::kPush ||
                      (action.insertion == Action::Insertion::kAuto &&
                       (info_.lumen.detected || !config_.insertion_needs_lumen));
  cmd.insertion_mm_s = insert ? config_.insertion_mm_s : 0.0;
  world_.Step(cmd, config_.dt_s());
  ++info_.step;
  info_.time_s = info_.step * config_.dt_s();
  info_.insertion_mm_s = cmd.insertion_mm_s;
  const double len = model_->centerline.length_mm();
  const double reached_mm = info_.max_progress * len;
  Observe();

  r.reward = CentringReward(info_.lumen);
  // new ground only: driving back and forth earns nothing
  r.reward += config_.reward.progress_reward_per_mm * (info_.max_progress * len - reached_mm);
  if (info_.arc_mm >= len - config_.caecum_margin_mm) {
    r.end = EndReason::kCaecum;
    r.reward += config_.reward.caecum_reward;
  } else if ((info_.max_progress * len >= start_arc_mm_ + config_.back_at_start_advance_mm &&
              info_.arc_mm <= start_arc_mm_) ||
             (config_.reversal_end_mm > 0 && info_.max_progress * len - info_.arc_mm > config_.reversal_end_mm)) {
    r.end = EndReason::kBackAtStart;
    r.reward += config_.reward.back_at_start_reward;
  } else if (info_.wall.perforations >= config_.failure_perforations ||
             info_.wall.max_displacement_mm >= config_.failure_displacement_mm) {
    r.end = EndReason::kFailure;
    r.reward += config_.reward.failure_reward;
  } else if (info_.step >= config_.horizon_steps) {
    r.end = EndReason::kHorizon;
  }
  r.done = done_ = r.end != EndReason::kNone;
  return r;
}

const Image& ColonEnv::RenderView(int size) {
  if (!view_renderer_ || view_renderer_->width() != size) {
    view_renderer_ = std::make_unique<render::Renderer>(model_->mesh, model_->vertex_arc_mm, size, size,
                                                        domain_.camera);
    view_renderer_->SetConfig(domain_.camera, ~domain_.noise_seed);
  }
  view_renderer_->UpdateVertices(world_.surface_vertices_mm());
  return view_renderer_->Render(info_.tip);
}

}  // namespace colonsim::env
