// The navigation task's settings: the paper's MDP by default, every value a
// config key (configs/env.yaml) so the authors' code's variant can be run too.
#ifndef COLONSIM_ENV_ENV_CONFIG_H_
#define COLONSIM_ENV_ENV_CONFIG_H_

#include "colonsim/common/config.h"
#include "colonsim/env/randomization.h"
#include "colonsim/physics/world_config.h"
#include "colonsim/render/camera_config.h"
#include "colonsim/vision/lumen.h"

namespace colonsim::env {

struct RewardConfig {
  double centring_scale = 1.0;        // C in C (1 - |P_L - P_c| / D_max) (paper; authors' code: 3)
  double d_max_fraction = 0.5;        // D_max as a fraction of the image width: 64 px at 128 (paper)
  double lost_reward = -1.0;          // reward per step with no lumen detected (paper; authors' code: -3)
  double caecum_reward = 10.0;        // bonus at the caecum, ends the episode (paper; authors' code: 5000)
  double back_at_start_reward = -10.0;  // penalty when back at the start, ends it (paper; authors' code: 0)
  double failure_reward = 0.0;        // added when the episode fails (ours: the paper gives none)
  double progress_reward_per_mm = 0.0;  // per mm of centreline reached for the first time (ours; paper: 0)
  bool operator==(const RewardConfig&) const = default;
};

struct EnvConfig {
  // ---------------------------------- MDP ------------------------------------
  int image_size = 128;               // px, square observation (paper; authors' code: 84)
  double control_hz = 30.0;           // control and camera rate (paper: 30 fps)
  int horizon_steps = 10000;          // episode length limit (paper)
  double insertion_mm_s = 10.0;       // forward speed while the lumen is detected (paper)
  bool insertion_needs_lumen = true;  // insert only while the lumen is detected (paper); false: always, the advancing task (ours)
  double rotation_deg_s = 30.0;       // tip rotation rate of an action of +-1 (ours)
  // ------------------------------ episode ends -------------------------------
  double caecum_margin_mm = 70.0;     // reached once the tip is in the caecum, this close to the pole (ours)
  double start_arc_mm = 40.0;         // reset places the tip this far along the centreline (ours)
  double back_at_start_advance_mm = 20.0;  // "back at the start" only after this much progress (ours)
  double random_start_fraction = 0.0;  // training: start anywhere up to this fraction of the centreline (ours; paper: 0)
  double reversal_end_mm = 0.0;        // end as "back at the start" this far behind the furthest arc (ours; 0: off)
  // the paper's "perforated heavily enough to destabilise the model"
  int failure_perforations = 10;      // distinct perforation events that end the episode (ours)
  double failure_displacement_mm = 60.0;  // wall displacement that ends it at once (ours: 2x perforation)
  // -------------------------------- reset ------------------------------------
  double reset_position_noise_mm = 2.0;  // std of the start position perturbation (ours)
  double reset_angle_noise_deg = 5.0;    // std of the start direction perturbation (ours)

  RewardConfig reward;
  RandomizationConfig randomization;
  physics::WorldConfig physics;
  render::CameraConfig camera;
  vision::LumenConfig lumen;

  double dt_s() const { return 1.0 / control_hz; }
  bool operator==(const EnvConfig&) const = default;
};

// reads the sections env, reward, randomization, physics, camera and lumen of a config
// file's root (keys as in configs/env.yaml); absent keys keep the defaults above
EnvConfig FromConfig(const Config& root);

}  // namespace colonsim::env

#endif  // COLONSIM_ENV_ENV_CONFIG_H_
