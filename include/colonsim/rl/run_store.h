// A training run's folder, and the only code that knows its layout:
//   config.yaml          the run's config as given (a branch: "# continued from" first)
//   learning_curve.csv   one CurveRow per line
//   checkpoints/step_N.ckpt  the network and Adam after N env steps
//   checkpoints/step_N.json  the trainer's counters and RNG states then (TrainerState)
//   latest.txt           the newest checkpoint's name, written after its files
//   policy.ckpt          the final network
//
// It lives in rl, not in the app: a run that resumes to the bit needs the
// trainer's state saved with the network, so the folder is part of the
// trainer's contract, and any driver of the trainer (the CLI, a test, a
// script) gets the same resumable runs. What a command line calls these
// operations (flags) stays in the app; errors here name files and folders.
#ifndef COLONSIM_RL_RUN_STORE_H_
#define COLONSIM_RL_RUN_STORE_H_

#include <cstdint>
#include <fstream>
#include <string>
#include <vector>

#include "colonsim/nn/net.h"
#include "colonsim/nn/optim.h"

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
  double teacher_loss = 0;     // cross-entropy to the teacher's actions (nats; 0: no teacher)
  double learning_rate = 0;
  double steps_per_s = 0;      // wall-clock figures (not deterministic)
  double env_s = 0, infer_s = 0, learn_s = 0;  // time in the row's window
};

// the learning curve read back; columns by name, so a curve without a later
// column reads it as NaN. Throws Error naming the file, row and column.
std::vector<CurveRow> ReadCurve(const std::string& path);

// the trainer's counters and RNG states at a checkpoint
struct TrainerState {
  int stage = 0;
  int64_t steps = 0, stage_steps = 0, iteration = 0, episodes = 0, segment = 0, curve_rows = 0;
  int64_t kept_steps = -1;  // the newest checkpoint kept by keep_every_steps
  std::string collect_rng, learn_rng;  // std::mt19937_64 as text (collect_rng: rank 0's)
  // a data-parallel job's ranks and the collector RNGs of ranks 1..ranks-1
  int ranks = 1;
  std::vector<std::string> rank_collect_rngs;
};

// the state as the JSON text of step_N.json, and back; parsing throws
// nlohmann::json::exception on a malformed text
std::string TrainerStateText(const TrainerState& state);
TrainerState ParseTrainerState(const std::string& text);

// where a resumed or branched run starts: the checkpoint's trainer state
struct RunStart {
  TrainerState state;
  std::string checkpoint;  // the .ckpt it came from
};

class RunStore {
 public:
  // whether `dir` holds a run: a checkpoint named in latest.txt
  static bool HoldsRun(const std::string& dir);

  // creates `dir` and its checkpoints/ folder if need be; throws Error when
  // it cannot be created or written
  explicit RunStore(std::string dir);

  const std::string& dir() const { return dir_; }

  // a new run: config.yaml, and a curve with only its header; throws Error
  // if the folder holds a run already
  void StartNew(const std::string& config_text);
  // the run's newest checkpoint loaded into `net` and `adam`, the curve cut to
  // the rows it had seen; throws Error if the folder holds no run or the
  // checkpoint is corrupt
  RunStart Resume(nn::Net* net, nn::Adam* adam);
  // a new run from another run's checkpoint (its step_N.ckpt, or that path
  // without the extension) loaded into `net` and `adam`: copies it in,
  // writes config.yaml with a first line naming it, and the other run's
  // curve up to it (for a shipped NAME.ckpt, NAME_learning_curve.csv beside
  // it). Throws Error, before writing anything, if the folder holds a run or
  // the checkpoint is missing or corrupt.
  RunStart Branch(const std::string& checkpoint, const std::string& config_text, nn::Net* net, nn::Adam* adam);

  // saves step_N (N = state->steps) with `net` and `adam` and names it in
  // latest.txt. The previous checkpoint goes unless it was the first past a
  // multiple of `keep_every_steps` (> 0), a point to branch from; state's
  // kept_steps tracks those. `final` also writes policy.ckpt.
  void SaveCheckpoint(const nn::Net& net, nn::Adam* adam, int64_t keep_every_steps, bool final,
                      TrainerState* state);
  bool HasPolicy() const;

  // appends a row to learning_curve.csv and flushes it
  void AppendCurveRow(const CurveRow& row);

 private:
  std::string Path(const std::string& name) const;            // dir/name
  std::string CheckpointPath(const std::string& name) const;  // dir/checkpoints/name
  std::string LatestName() const;  // latest.txt's checkpoint name; "" when there is none
  // fails if the folder holds a run: a new one would overwrite it
  void CheckHoldsNoRun() const;
  // the checkpoint `ckpt` loaded into `net` and `adam`, with its state;
  // `corrupt_hint` ends the error when the state cannot be read
  RunStart Load(const std::string& ckpt, const std::string& corrupt_hint, nn::Net* net, nn::Adam* adam) const;
  // learning_curve.csv: the header and the first `rows` rows of the curve
  // at `source` (none if it does not exist)
  void KeepCurveRows(const std::string& source, int64_t rows);

  std::string dir_;
  std::ofstream curve_;  // learning_curve.csv, opened to append at the first row
};

}  // namespace colonsim::rl

#endif  // COLONSIM_RL_RUN_STORE_H_
