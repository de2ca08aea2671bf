// The navigation MDP as one small class (envpool style): Reset(seed) and
// Step(action), its own RNG, no allocation in the hot path. One ColonEnv owns
// its physics world, camera and detector, and must be used by one thread.
#ifndef COLONSIM_ENV_COLON_ENV_H_
#define COLONSIM_ENV_COLON_ENV_H_

#include <cstdint>
#include <memory>
#include <random>

#include "colonsim/common/image.h"
#include "colonsim/env/env_config.h"
#include "colonsim/geometry/colon.h"
#include "colonsim/physics/world.h"
#include "colonsim/render/renderer.h"
#include "colonsim/vision/lumen.h"

namespace colonsim::env {

// rotation commands in [-1, 1] per axis, scaled by rotation_deg_s; discrete
// policies use {-1, 0, +1}. pitch +1 turns the view down (image +y), yaw +1
// turns it right (image +x), roll +1 turns the image clockwise.
struct Action {
  double pitch = 0, yaw = 0, roll = 0;
  // kAuto: the paper's rule, insert while the lumen is detected. A person at
  // the joystick (the supervision protocol's manual control) pushes or holds
  // whatever the detector says; agents never set it.
  enum class Insertion { kAuto, kPush, kHold };
  Insertion insertion = Insertion::kAuto;
};

enum class EndReason { kNone, kCaecum, kBackAtStart, kHorizon, kFailure };
const char* EndReasonName(EndReason r);

// what one step did
struct StepResult {
  double reward = 0;
  bool done = false;
  EndReason end = EndReason::kNone;
};

// the state after the last Reset/Step, for controllers, metrics and videos
struct EnvInfo {
  int step = 0;
  double time_s = 0;
  geometry::Pose tip;
  vision::Lumen lumen;             // detection on the current observation
  double insertion_mm_s = 0;       // insertion commanded in the last step
  double light = 1;                // share of the tip light the observation was lit with (camera.auto_light_level; 1: full)
  double arc_mm = 0;               // tip's centreline projection
  double progress = 0;             // arc / centreline length
  double max_progress = 0;
  physics::WallState wall;
};

class ColonEnv {
 public:
  // the model is shared read-only between envs
  ColonEnv(std::shared_ptr<const geometry::ColonModel> model, const EnvConfig& config);

  // ---------------------------------- MDP ------------------------------------
  // a new episode: tip at the rectum on the centreline, pointing along it,
  // perturbed by the seed's RNG; returns the first observation
  const Image& Reset(uint64_t seed);
  // one control step: rotate, insert while the lumen is seen, physics,
  // render, detect, reward, end checks
  StepResult Step(const Action& action);
  bool IsDone() const { return done_; }

  // ------------------------------- observation -------------------------------
  const Image& observation() const { return *observation_; }
  const EnvInfo& info() const { return info_; }
  const geometry::ColonModel& model() const { return *model_; }
  const EnvConfig& config() const { return config_; }
  // the physical world (its deformed wall, for checks and videos)
  const physics::World& world() const { return world_; }
  // this episode's look, sensor, tissue and start (domain randomisation)
  const EpisodeDomain& domain() const { return domain_; }
  // the current view at another size (e.g. 1024 for people); created on first use
  const Image& RenderView(int size);

  // --------------------------------- testing ---------------------------------
  // places the tip (keeps the episode's counters); for end-condition tests
  void PlaceTip(const geometry::Pose& tip);
  // the dense reward of a detection, the paper's eq. (2)
  double CentringReward(const vision::Lumen& lumen) const;

 private:
  void Observe();
  void UpdateProgress();

  std::shared_ptr<const geometry::ColonModel> model_;
  EnvConfig config_;
  physics::World world_;
  render::Renderer renderer_;
  std::unique_ptr<render::Renderer> view_renderer_;
  vision::LumenDetector detector_;
  std::mt19937_64 rng_;
  const Image* observation_ = nullptr;
  EnvInfo info_;
  int segment_hint_ = 0;
  double start_arc_mm_ = 0;
  EpisodeDomain domain_;
  bool done_ = false;
};

}  // namespace colonsim::env

#endif  // COLONSIM_ENV_COLON_ENV_H_
