// A training run: the stages of a curriculum, each as PPO iterations
// (collect, GAE, update) on a vectorised env, with a learning curve and
// checkpoints from which --resume continues the same run.
//
// Run folder: config.yaml (a copy), learning_curve.csv, checkpoints/ (the
// network + Adam, and trainer state), latest.txt (the newest checkpoint's
// name, written last), policy.ckpt (the final network).
//
// Resume gives the same curve: a checkpoint is taken between iterations, and
// at each checkpoint (and stage change) every env starts a new episode with a
// zero memory, seeded by the segment; the network, Adam, both RNGs and the
// counters are saved. So a run killed after a checkpoint and resumed repeats
// exactly what the uninterrupted run does from there.
//
// --from branches: a new run starts from another run's checkpoint (its
// network, Adam, counters and curve so far) and goes on with its own config,
// e.g. DVC_C0+C1 from DVC_C0's 1M-step checkpoint, kept for that by
// ppo.keep_checkpoint_every_steps.
#ifndef COLONSIM_RL_TRAINER_H_
#define COLONSIM_RL_TRAINER_H_

#include <atomic>
#include <functional>
#include <string>
#include <vector>

#include "colonsim/rl/ppo_config.h"

namespace colonsim::rl {

// one row of learning_curve.csv
struct CurveRow {
  int64_t steps = 0;           // env steps so far (all stages)
  int stage = 0;
  int64_t episodes = 0;        // finished so far
  double reward_norm = 0;      // mean over the row's episodes of return / length, in [-1, 1] (NaN: none)
  double success = 0;          // share of the row's episodes that reached the caecum (NaN: none)
  double episode_length = 0;   // mean steps (NaN: none)
  double progress = 0;         // mean furthest centreline fraction (NaN: none)
  double back_at_start = 0;    // share of the row's episodes that ended back at the start (NaN: none)
  double failure = 0;          // share that failed (perforated heavily) (NaN: none)
  double perforations = 0;     // mean perforation events per episode (NaN: none)
  double policy_loss = 0, value_loss = 0, entropy = 0, approx_kl = 0, clip_fraction = 0, grad_norm = 0;
  double learning_rate = 0;
  double steps_per_s = 0;      // wall-clock figures (not deterministic)
  double env_s = 0, infer_s = 0, learn_s = 0;  // time in the row's window
};

struct TrainOptions {
  std::string config_path;
  std::string out_dir;
  bool resume = false;
  std::string from_checkpoint;  // --from: start this new run from another run's checkpoint
  int64_t seed_override = -1;  // --seed
  int64_t max_steps = -1;      // stop early (smoke tests); -1: the stages' total
  int rows_every_iterations = 10;
};

// runs (or resumes) the training; `stop` ends it after a checkpoint;
// `on_checkpoint` runs after each checkpoint (the app redraws the curve PNG)
// throws Error on a bad config, stage colon or checkpoint before any work
void Train(const TrainOptions& options, const std::atomic<bool>* stop,
           const std::function<void(const std::string& out_dir)>& on_checkpoint);

// the learning curve read back
std::vector<CurveRow> ReadCurve(const std::string& path);

}  // namespace colonsim::rl

#endif  // COLONSIM_RL_TRAINER_H_
