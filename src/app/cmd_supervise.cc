// colonsim supervise --controller rule-based|policy:PATH --colon C1,C2,C3
//                    --episodes N --seed S --out DIR [--config FILE] [--threads T]
// The paper's supervision study ("Supervision", control strategies 2 and 3)
// with a simulated user: an eval folder per colon (DIR/<colon>), every
// episode together in DIR/summary.json, and the interventions per episode
// beside the paper's novices (DIR/supervision.md, DIR/supervision.csv).
#include <cstdio>
#include <filesystem>

#include "colonsim/app/commands.h"
#include "colonsim/app/evaluation.h"
#include "colonsim/common/error.h"
#include "colonsim/metrics/report.h"
#include "colonsim/metrics/table.h"

namespace colonsim::app {
namespace fs = std::filesystem;
namespace {

// the study's columns: interventions, workload, then the navigation outcome
std::vector<metrics::TableColumn> SupervisionColumns() {
  return {{"interventions_override", "Overrides", 1, 2}, {"interventions_demanded", "Demanded", 1, 2},
          {"manual_time_s", "Manual time (s)", 1, 1},    {"manual_time_fraction", "Manual share", 1, 2},
          {"success", "Success", 1, 2},                  {"toi_s", "TOI (min)", 1.0 / 60, 2},
          {"perforations", "Perforation", 1, 2}};
}

// the paper's 20 novices over C1-C3 (its "Supervision" results); it reports
// only the two intervention counts, the first two columns
struct PaperRow {
  const char* label;
  metrics::TableCell overrides, demanded;
};
const PaperRow kPaper[] = {
    {"paper: rule-based (20 novices)", {5.0, 1.8, 1}, {2.5, 1.5, 1}},
    {"paper: DVC_C0 (20 novices)", {0.1, 0.5, 1}, {0.05, 0.2, 1}},
};

// a run's row: its metrics in the table's columns, scaled ("-" when absent)
std::vector<metrics::TableCell> Cells(const metrics::Summary& s) {
  std::vector<metrics::TableCell> out;
  for (const metrics::TableColumn& c : SupervisionColumns()) {
    const metrics::MetricStat* m = metrics::FindMetric(s, c.key);
    metrics::TableCell cell;
    if (m && m->n > 0) cell = {m->mean * c.scale, m->std * c.scale, m->n};
    out.push_back(cell);
  }
  return out;
}

// the colons' rows, then every episode pooled and the paper's, set apart
metrics::ComparisonTable SupervisionTable(const std::string& controller,
                                          const std::vector<std::pair<std::string, metrics::Summary>>& colons,
                                          const metrics::Summary& all) {
  metrics::ComparisonTable t;
  t.controllers = {controller};
  t.columns = SupervisionColumns();
  t.row_title = "Run";
  t.note =
      "per episode, mean +- std; an intervention is a switch from the controller to the user: by override "
      "(unsafe motion) or on demand (the controller lost the lumen); manual time is the workload proxy";
  t.caption = "Supervision with a simulated user: " + t.note + ".";
  auto add = [&t](const std::string& label, std::vector<metrics::TableCell> cells) {
    t.rows.push_back(label);
    t.cells.push_back({std::move(cells)});
  };
  for (const auto& [name, summary] : colons) add(name, Cells(summary));
  add("all (" + std::to_string(all.episodes) + " episodes)", Cells(all));
  for (const PaperRow& p : kPaper) {
    std::vector<metrics::TableCell> cells(t.columns.size());
    cells[0] = p.overrides;
    cells[1] = p.demanded;
    add(p.label, cells);
  }
  t.summary_rows = 1 + std::size(kPaper);
  return t;
}

void WriteSupervisionTable(const metrics::ComparisonTable& table, const std::string& dir) {
  std::printf("%s", metrics::FormatTableText(table).c_str());
  metrics::WriteTableMarkdown((fs::path(dir) / "supervision.md").string(), table);
  metrics::WriteTableCsv((fs::path(dir) / "supervision.csv").string(), table);
  std::printf("table: %s/supervision.md, %s/supervision.csv\n", dir.c_str(), dir.c_str());
}

}  // namespace

void AddSuperviseCommand(CLI::App& app) {
  struct Args {
    std::string colons = "C1,C2,C3", controller = "rule-based", out, config;
    int episodes = 10, threads = 2;
    uint64_t seed = 0;
  };
  auto a = std::make_shared<Args>();
  auto* s = app.add_subcommand(
      "supervise", "The paper's supervision study: a simulated user takes over when the controller asks or "
                   "moves unsafely; interventions beside the paper's");
  s->add_option("--controller", a->controller, "rule-based | random | policy:PATH")->capture_default_str();
  s->add_option("--colon", a->colons, "C0..C3 or mesh paths, with commas")->capture_default_str();
  s->add_option("--episodes", a->episodes, "episodes per colon")->capture_default_str();
  s->add_option("--seed", a->seed, "run seed: same seed, same episodes")->capture_default_str();
  s->add_option("--out", a->out, "output folder")->required();
  s->add_option("--config", a->config, "YAML config (default configs/env.yaml; its supervision: section)");
  s->add_option("--threads", a->threads, "episodes run in parallel")->capture_default_str();
  s->callback([a] {
    const Config root = LoadRootConfig(a->config);
    const auto colons = SplitComma(a->colons);
    if (colons.empty()) throw Error("--colon: give at least one colon (C0..C3 or a mesh path)");
    InstallStopHandler();
    std::vector<std::pair<std::string, metrics::Summary>> rows;
    std::vector<metrics::EpisodeMetrics> pooled;
    std::vector<std::string> names;
    for (const auto& colon : colons) {
      EvalRequest req;
      req.colon = colon;
      req.controller = a->controller;
      req.episodes = a->episodes;
      req.seed = a->seed;
      req.out_dir = (fs::path(a->out) / fs::path(colon).stem()).string();
      req.threads = a->threads;
      req.supervised = true;
      const EvalResult r = Evaluate(req, root, &StopRequested());
      rows.push_back({fs::path(colon).stem().string(), r.summary});
      pooled.insert(pooled.end(), r.episodes.begin(), r.episodes.end());
      names.push_back(fs::path(colon).stem().string());
      if (r.interrupted) break;
    }
    // every episode of every colon: the layout of eval's summary.json
    metrics::RunInfo run;
    run.controller = a->controller;
    for (const auto& n : names) run.colon += (run.colon.empty() ? "" : ",") + n;
    run.config = root.Dump();
    const metrics::Summary all = metrics::Summarize(pooled);
    metrics::WriteSummaryJson((fs::path(a->out) / "summary.json").string(), all, run);
    std::printf("supervision of %s (simulated user), %s\n", a->controller.c_str(), run.colon.c_str());
    WriteSupervisionTable(SupervisionTable(a->controller, rows, all), a->out);
    if (StopRequested()) throw Error("interrupted: the finished episodes and their summary are kept in " + a->out);
  });
}

}  // namespace colonsim::app
