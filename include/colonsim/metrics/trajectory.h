// The raw record of an evaluation episode, as the env/eval loop hands it to the
// metrics: one StepRecord per 30 Hz control step. Plain data, no behaviour
// beyond naming the end reasons.
#ifndef COLONSIM_METRICS_TRAJECTORY_H_
#define COLONSIM_METRICS_TRAJECTORY_H_

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <string>
#include <vector>

namespace colonsim::metrics {

// one control step; every value is the state *after* the step was applied
struct StepRecord {
  double time_s = 0;  // sim time at the end of the step: (k + 1) * dt
  Eigen::Vector3d tip_mm = Eigen::Vector3d::Zero();     // the camera, at the capsule's front
  Eigen::Vector3d center_mm = Eigen::Vector3d::Zero();  // the capsule body's centre (path and jerk)
  Eigen::Quaterniond tip_orientation = Eigen::Quaterniond::Identity();
  bool detected = false;      // lumen detected in this step's frame
  double ld = 0;              // lumen distance in [0,1] (meaningful when detected)
  int action[3] = {0, 0, 0};  // pitch, yaw, roll in {-1, 0, 1}
  double reward = 0;
  double max_wall_displacement_mm = 0;  // largest wall node displacement this step
  int perforations = 0;                 // cumulative count of distinct perforation events
  int escapes = 0;                      // cumulative count of steps the world undid an escape
  int outside = -1;                     // capsule centre or camera outside the deformed wall by an
                                        // independent brute-force test: 1, inside 0, not tested -1
  double progress = 0;                  // centreline arc of the tip / centreline length, [0,1]
  double insertion_mm_s = 0;            // commanded insertion speed this step
  int supervision = 0;                  // who drove: 0 the controller, 1 the user after an override,
                                        // 2 the user after the controller asked (control::Supervisor)
  double light = 1;                     // share of the tip light the frame was lit with (automatic light control; 1: full)
};

enum class EpisodeEnd { kCaecum, kBackAtStart, kHorizon, kFailure, kInterrupted };

struct Episode {
  int index = 0;
  uint64_t seed = 0;
  std::vector<StepRecord> steps;
  EpisodeEnd end = EpisodeEnd::kHorizon;
  double centerline_mm = 0;  // length of the colon's centreline
  double wall_clock_s = 0;   // real time the episode took (not deterministic)
  double dt_s = 1.0 / 30.0;  // control period
};

// ---------------------------------------------------------------------------
//                              end reasons
// ---------------------------------------------------------------------------

// the file name of an end reason: caecum, back_at_start, horizon, failure, interrupted
const char* EndName(EpisodeEnd end);

// the reverse of EndName; throws colonsim::Error on an unknown name
EpisodeEnd ParseEnd(const std::string& name);

// every end reason in declaration order (for counting tables)
const std::vector<EpisodeEnd>& AllEnds();

}  // namespace colonsim::metrics

#endif  // COLONSIM_METRICS_TRAJECTORY_H_
