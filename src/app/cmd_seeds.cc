// colonsim seeds --config configs/dvc_c0.yaml --out runs/NAME --seeds K
//                [--episodes N] [--colons C0,C1,C2,C3]
// K training runs (seeds 1..K), each evaluated on the colons, and the paper's
// Table I layout as mean +- std over the seeds (the paper trained 10 seeds).
// Rerun the same command to continue: finished seeds are not trained again,
// finished evaluations are read back.
#include <cstdio>
#include <filesystem>
#include <map>
#include <optional>

#include "colonsim/app/commands.h"
#include "colonsim/app/evaluation.h"
#include "colonsim/common/error.h"
#include "colonsim/metrics/report.h"
#include "colonsim/metrics/table.h"
#include "colonsim/rl/run_store.h"
#include "colonsim/rl/trainer.h"

namespace colonsim::app {
namespace fs = std::filesystem;
namespace {

// this seed's evaluation on a colon, if already done with the same policy,
// eval config and episode count (a rerun after an interruption, or the table
// again): read back, not run again
std::optional<metrics::Summary> DoneEval(const fs::path& dir, const std::string& controller,
                                         const fs::path& policy, const Config& eval_cfg, int episodes) {
  const fs::path json = dir / "summary.json";
  std::error_code ec;
  if (!fs::exists(json) || fs::last_write_time(json, ec) < fs::last_write_time(policy, ec)) return {};
  const metrics::SummaryFile f = metrics::ReadSummaryJson(json.string());
  if (f.summary.episodes != episodes || f.run.controller != controller || !f.run.config.is_string() ||
      f.run.config.get<std::string>() != eval_cfg.Dump())
    return {};
  return f.summary;
}

}  // namespace

void AddSeedsCommand(CLI::App& app) {
  struct Args {
    std::string config = std::string(COLONSIM_ROOT) + "/configs/dvc_c0.yaml", out, colons = "C0,C1,C2,C3",
                eval_config;
    int seeds = 3, episodes = 10, threads = 2;
    int64_t max_steps = -1;
  };
  auto a = std::make_shared<Args>();
  auto* s = app.add_subcommand("seeds", "Train K seeds, evaluate each, print Table I as mean +- std over seeds");
  s->add_option("--config", a->config, "training config")->capture_default_str();
  s->add_option("--out", a->out, "folder: seed_<k>/ per seed, table.md/csv, learning_curves.png")->required();
  s->add_option("--seeds", a->seeds, "number of seeds (1..K)")->check(CLI::Range(1, 100))->capture_default_str();
  s->add_option("--episodes", a->episodes, "eval episodes per colon and seed")->capture_default_str();
  s->add_option("--colons", a->colons, "eval colons")->capture_default_str();
  s->add_option("--eval-config", a->eval_config, "YAML config for the evaluations (default configs/env.yaml)");
  s->add_option("--threads", a->threads, "eval episodes in parallel")->capture_default_str();
  s->add_option("--max-steps", a->max_steps, "cap each training (smoke tests)");
  s->callback([a] {
    InstallStopHandler("rerun the same command to continue");
    const std::string eval_path =
        a->eval_config.empty() ? std::string(COLONSIM_ROOT) + "/configs/env.yaml" : a->eval_config;
    const auto colons = SplitComma(a->colons);
    const Config eval_cfg = Config::LoadFile(eval_path);  // a bad file fails before any training
    // per colon and metric, the per-seed means
    std::map<std::string, std::map<std::string, std::vector<double>>> means;
    for (int k = 1; k <= a->seeds; ++k) {
      const fs::path run = fs::path(a->out) / ("seed_" + std::to_string(k));
      if (!fs::exists(run / "policy.ckpt")) {
        rl::TrainOptions t;
        t.config_path = a->config;
        t.out_dir = run.string();
        t.seed_override = k;
        t.max_steps = a->max_steps;
        t.resume = rl::RunStore::HoldsRun(t.out_dir);  // a killed run continues
        rl::Train(t, &StopRequested(), PlotLearningCurve);
        if (StopRequested()) throw Error("interrupted: rerun the same command to continue");
      }
      for (const auto& colon : colons) {
        const fs::path eval_dir = run / "eval" / fs::path(colon).stem();
        const std::string controller = "policy:" + (run / "policy.ckpt").string();
        if (auto done = DoneEval(eval_dir, controller, run / "policy.ckpt", eval_cfg, a->episodes)) {
          std::fprintf(stderr, "[seeds] seed %d on %s: evaluated before, read from %s/summary.json\n", k,
                       colon.c_str(), eval_dir.c_str());
          for (const auto& m : done->metrics) means[fs::path(colon).stem().string()][m.name].push_back(m.mean);
          continue;
        }
        EvalRequest req;
        req.colon = colon;
        req.controller = controller;
        req.episodes = a->episodes;
        req.seed = static_cast<uint64_t>(k);
        req.threads = a->threads;
        req.out_dir = eval_dir.string();
        const EvalResult r = Evaluate(req, eval_cfg, &StopRequested());
        if (r.interrupted) throw Error("interrupted: rerun the same command to continue");
        for (const auto& m : r.summary.metrics) means[fs::path(colon).stem().string()][m.name].push_back(m.mean);
      }
    }
    std::vector<std::string> runs;
    for (int k = 1; k <= a->seeds; ++k) runs.push_back((fs::path(a->out) / ("seed_" + std::to_string(k))).string());
    PlotRunCurves(runs, "success", (fs::path(a->out) / "learning_curves.png").string());
    std::vector<metrics::TableEntry> entries;
    for (const auto& colon : colons) {
      const std::string name = fs::path(colon).stem().string();
      metrics::TableEntry e;
      e.controller = "DVC (" + std::to_string(a->seeds) + " seeds)";
      e.colon = name;
      for (const auto& [key, values] : means[name]) e.metrics.push_back(metrics::Stat(key, values));
      entries.push_back(e);
    }
    auto table = metrics::BuildComparisonTable(entries);
    table.note = "mean +- sample std over seeds of each seed's mean over its episodes; Mean row: mean of the "
                 "colon means +- std across colons; TOI in minutes over successful episodes only";
    std::printf("%s", metrics::FormatTableText(table).c_str());
    metrics::WriteTableMarkdown((fs::path(a->out) / "table.md").string(), table);
    metrics::WriteTableCsv((fs::path(a->out) / "table.csv").string(), table);
  });
}

}  // namespace colonsim::app
