// colonsim train --config configs/dvc_c0.yaml --out runs/NAME [--resume | --from CKPT] [--seed S]
// mpirun -np K colonsim train ...: the same run, data-parallel over K ranks
// colonsim curves RUN... --out PNG [--metric success]
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "colonsim/app/commands.h"
#include "colonsim/app/plots.h"
#include "colonsim/common/error.h"
#include "colonsim/rl/collective.h"
#include "colonsim/rl/run_store.h"
#include "colonsim/rl/trainer.h"

namespace colonsim::app {
namespace fs = std::filesystem;
namespace {

// trailing mean over the last `window` finite values: a row holds only the
// few episodes that ended in it, so the raw curve is mostly noise
std::vector<double> TrailingMean(const std::vector<double>& y, int window) {
  std::vector<double> out(y.size(), NAN);
  std::vector<double> kept;
  double sum = 0;
  for (size_t i = 0; i < y.size(); ++i) {
    if (std::isfinite(y[i])) {
      kept.push_back(y[i]);
      sum += y[i];
      if (static_cast<int>(kept.size()) > window) sum -= kept[kept.size() - 1 - window];
    }
    const int n = std::min<int>(window, static_cast<int>(kept.size()));
    if (n > 0) out[i] = sum / n;
  }
  return out;
}

// the run folder against --resume / --from, in the flags' words (the trainer
// refuses the same in its own)
void CheckRunFlags(const rl::TrainOptions& o) {
  const bool holds_run = rl::RunStore::HoldsRun(o.out_dir);
  if (o.resume && !holds_run)
    throw Error("--resume: " + o.out_dir + " has no checkpoint yet (latest.txt); hint: start it without --resume");
  if (!o.resume && holds_run)
    throw Error("--out " + o.out_dir +
                " already holds a run; hint: continue it with --resume, or choose another folder");
}

}  // namespace

// learning_curve.png beside learning_curve.csv: the paper's normalised
// cumulative reward and the success rate against env steps
void PlotLearningCurve(const std::string& run_dir) {
  const auto rows = rl::ReadCurve((fs::path(run_dir) / "learning_curve.csv").string());
  constexpr int kWindow = 25;
  Series reward{"reward (normalised, per step)", {}, {}}, success{"success rate", {}, {}},
      progress{"progress (furthest centreline fraction)", {}, {}}, back{"ended back at the start", {}, {}};
  for (const auto& r : rows) {
    for (Series* s : {&reward, &success, &progress, &back}) s->x.push_back(r.steps / 1e6);
    reward.y.push_back(r.reward_norm);
    success.y.push_back(r.success);
    progress.y.push_back(r.progress);
    back.y.push_back(r.back_at_start);
  }
  for (Series* s : {&reward, &success, &progress, &back}) s->y = TrailingMean(s->y, kWindow);
  PlotLines((fs::path(run_dir) / "learning_curve.png").string(), {reward, success, progress, back},
            "learning curve: " + run_dir + " (trailing mean of " + std::to_string(kWindow) + " rows)",
            "env steps (millions)", "");
}

// one metric of a curve row, by its CSV column name (reward: reward_norm)
double CurveMetric(const rl::CurveRow& r, const std::string& metric) {
  if (metric == "success") return r.success;
  if (metric == "reward") return r.reward_norm;
  if (metric == "progress") return r.progress;
  if (metric == "perforations") return r.perforations;
  if (metric == "episode_length") return r.episode_length;
  if (metric == "entropy") return r.entropy;
  if (metric == "teacher_loss") return r.teacher_loss;
  throw Error("curves: unknown metric '" + metric +
              "'; choose success, reward, progress, perforations, episode_length, entropy or teacher_loss");
}

void PlotRunCurves(const std::vector<std::string>& run_dirs, const std::string& metric,
                   const std::string& png_path) {
  constexpr int kWindow = 25;
  std::vector<Series> series;
  for (const auto& dir : run_dirs) {
    const fs::path csv = fs::path(dir) / "learning_curve.csv";
    if (!fs::exists(csv))
      throw Error("curves: " + csv.string() + " does not exist; give run folders of `colonsim train`");
    std::string name = fs::path(dir).lexically_normal().filename().string();
    if (name.empty()) name = fs::path(dir).lexically_normal().parent_path().filename().string();
    std::replace(name.begin(), name.end(), '_', ' ');  // seed_2 -> seed 2
    Series s{name, {}, {}};
    for (const auto& r : rl::ReadCurve(csv.string()))
      s.x.push_back(r.steps / 1e6), s.y.push_back(CurveMetric(r, metric));
    s.y = TrailingMean(s.y, kWindow);
    series.push_back(std::move(s));
  }
  PlotLines(png_path, series, metric + " while training (trailing mean of " + std::to_string(kWindow) + " rows)",
            "env steps (millions)", "");
}

void AddCurvesCommand(CLI::App& app) {
  struct Args {
    std::vector<std::string> runs;
    std::string metric = "success", out;
  };
  auto a = std::make_shared<Args>();
  auto* c = app.add_subcommand("curves", "Draw one learning-curve metric of several runs on one chart");
  c->add_option("runs", a->runs, "run folders of `colonsim train`")->required();
  c->add_option("--metric", a->metric, "success | reward | progress | perforations | episode_length | entropy | teacher_loss")
      ->capture_default_str();
  c->add_option("--out", a->out, "PNG file")->required();
  c->callback([a] {
    PlotRunCurves(a->runs, a->metric, a->out);
    std::printf("curves: %s\n", a->out.c_str());
  });
}

namespace {

// the run on this rank; rank 0 alone checks the folder and reports
void RunTrain(const rl::TrainOptions& opt, const rl::Collective& ranks) {
  const bool root = ranks.rank() == 0;
  if (root) CheckRunFlags(opt);
  const rl::TrainSummary run = rl::Train(opt, &StopRequested(), PlotLearningCurve);
  if (!root) return;
  if (run.ranks > 1)
    std::fprintf(stderr,
                 "[train] %d ranks hold the same parameters (FNV-1a %016llx); rank 0: %lld updates, "
                 "%.3f s each, %.1f%% of it in the gradient allreduce\n",
                 run.ranks, static_cast<unsigned long long>(run.params_hash), static_cast<long long>(run.updates),
                 run.learn_s / std::max<int64_t>(1, run.updates), 100 * run.allreduce_s / std::max(1e-9, run.learn_s));
  if (run.stopped)
    std::fprintf(stderr, "[train] stopped at %lld steps; --resume continues the run\n",
                 static_cast<long long>(run.steps));
  PlotLearningCurve(opt.out_dir);  // also when --resume found the run finished
  const std::string& out = opt.out_dir;
  std::printf("run: %s\n", out.c_str());
  if (std::filesystem::exists(out + "/policy.ckpt"))  // not after a stop: the run goes on
    std::printf("policy: %s/policy.ckpt\n", out.c_str());
  std::printf("curve: %s/learning_curve.png\n", out.c_str());
}

}  // namespace

void AddTrainCommand(CLI::App& app) {
  auto opt = std::make_shared<rl::TrainOptions>();
  opt->config_path = std::string(COLONSIM_ROOT) + "/configs/dvc_c0.yaml";
  auto* t = app.add_subcommand("train", "Train a DVC policy by PPO (in process)");
  t->add_option("--config", opt->config_path, "training config (YAML)")->capture_default_str();
  t->add_option("--out", opt->out_dir, "run folder")->required();
  auto* resume = t->add_flag("--resume", opt->resume, "continue the run in --out from its last checkpoint");
  t->add_option("--from", opt->from_checkpoint,
                "start the new run in --out from another run's checkpoint (RUN/checkpoints/step_N.ckpt)")
      ->excludes(resume);
  t->add_option("--seed", opt->seed_override, "run seed (overrides ppo.seed)");
  t->add_option("--max-steps", opt->max_steps, "stop after this many env steps (smoke tests)");
  t->add_option("--curve-every", opt->rows_every_iterations, "PPO iterations per learning-curve row")
      ->check(CLI::Range(1, 100000))
      ->capture_default_str();
  t->callback([opt] {
    // a segment that ends within the grace is checkpointed; otherwise the run
    // goes on from the last checkpoint, where --resume would restart anyway
    InstallStopHandler("--resume continues the run in " + opt->out_dir + " from its last checkpoint");
    const rl::MpiRuntime mpi;  // a rank of a job under mpirun; else one process
    const rl::Collective& ranks = rl::Collective::World();
    try {
      RunTrain(*opt, ranks);
    } catch (const std::exception& e) {
      // one failing rank ends them all (none waits on it), naming itself
      ranks.Abort(std::string(StopRequested() ? "" : "error: ") + e.what(), 1);
      throw;  // a single process: main reports it
    }
  });
}

}  // namespace colonsim::app
