#include "train_progress.h"

#include <algorithm>
#include <cstdio>
#include <filesystem>

namespace colonsim::rl {

TrainProgress::TrainProgress(int64_t total_steps, int64_t steps_at_start, int num_stages)
    : total_(total_steps), steps_at_start_(steps_at_start), num_stages_(num_stages) {}

void TrainProgress::Started(const RunStart& start, bool resumed) {
  const std::string from =
      resumed ? std::filesystem::path(start.checkpoint).stem().string() : start.checkpoint;
  std::fprintf(stderr, "[train] %s %s at %lld steps (stage %d)\n", resumed ? "resumed" : "continued from",
               from.c_str(), static_cast<long long>(start.state.steps), start.state.stage);
}

void TrainProgress::Row(const CurveRow& row, const std::string& stage_name) {
  const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  if (!status_.Due(elapsed)) return;
  const double rate = (row.steps - steps_at_start_) / std::max(elapsed, 1e-9);
  char line[512];
  std::snprintf(line, sizeof line,
                "[train %s %d/%d] steps %lld/%lld  %.0f steps/s  reward %.3f  success %.2f  episodes %lld  ETA %s",
                stage_name.c_str(), row.stage + 1, num_stages_, static_cast<long long>(row.steps),
                static_cast<long long>(total_), rate, row.reward_norm, row.success,
                static_cast<long long>(row.episodes), FormatEta((total_ - row.steps) / std::max(rate, 1e-9)).c_str());
  status_.Print(elapsed, line);
}

void TrainProgress::StopRequested(int64_t segment_end, int64_t segment_start) {
  if (stop_said_) return;
  stop_said_ = true;
  std::fprintf(stderr,
               "\n[train] stopping at the next checkpoint, step %lld; a second stop quits at once "
               "(the run then goes on from step %lld)\n",
               static_cast<long long>(segment_end), static_cast<long long>(segment_start));
}

void TrainProgress::Finish() { status_.Finish(); }

}  // namespace colonsim::rl
