// What a training run tells the person watching it, on stderr: where it
// starts, a status line (colonsim::StatusLine) after each learning-curve row,
// and that a requested stop waits for the next checkpoint.
#ifndef COLONSIM_RL_TRAIN_PROGRESS_H_
#define COLONSIM_RL_TRAIN_PROGRESS_H_

#include <chrono>
#include <cstdint>
#include <string>

#include "colonsim/common/progress.h"
#include "colonsim/rl/run_store.h"

namespace colonsim::rl {

class TrainProgress {
 public:
  // a run of `total_steps` in `num_stages` stages, now at `steps_at_start`
  TrainProgress(int64_t total_steps, int64_t steps_at_start, int num_stages);

  // "resumed step_N at ..." or "continued from PATH at ..."
  static void Started(const RunStart& start, bool resumed);
  // the status line after curve row `row` of stage `stage_name`, when due
  void Row(const CurveRow& row, const std::string& stage_name);
  // once per run: the stop waits for the checkpoint at step `segment_end`;
  // a harder stop goes back to `segment_start`, the last one
  void StopRequested(int64_t segment_end, int64_t segment_start);
  // ends the status line
  void Finish();

 private:
  int64_t total_, steps_at_start_;
  int num_stages_;
  std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now();
  StatusLine status_{/*tty_every_s=*/1.0, /*log_every_s=*/30.0};
  bool stop_said_ = false;
};

}  // namespace colonsim::rl

#endif  // COLONSIM_RL_TRAIN_PROGRESS_H_
