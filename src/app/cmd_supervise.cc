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

struct Column {
  const char* key;
  const char* title;
  double scale;
  int decimals;
};
const Column kColumns[] = {
    {"interventions_override", "Overrides", 1, 2}, {"interventions_demanded", "Demanded", 1, 2},
    {"manual_time_s", "Manual time (s)", 1, 1},    {"manual_time_fraction", "Manual share", 1, 2},
    {"success", "Success", 1, 2},                  {"toi_s", "TOI (min)", 1.0 / 60, 2},
    {"perforations", "Perforation", 1, 2},
};

// the paper's 20 novices over C1-C3 (its "Supervision" results); it reports
// only the two intervention counts
struct PaperRow {
  const char* label;
  metrics::TableCell overrides, demanded;
};
const PaperRow kPaper[] = {
    {"paper: rule-based (20 novices)", {5.0, 1.8, 1}, {2.5, 1.5, 1}},
    {"paper: DVC_C0 (20 novices)", {0.1, 0.5, 1}, {0.05, 0.2, 1}},
};

std::vector<std::string> Cells(const metrics::Summary& s) {
  std::vector<std::string> out;
  for (const Column& c : kColumns) {
    const metrics::MetricStat* m = metrics::FindMetric(s, c.key);
    metrics::TableCell cell;
    if (m && m->n > 0) cell = {m->mean * c.scale, m->std * c.scale, m->n};
    out.push_back(metrics::FormatCell(cell, c.decimals));
  }
  return out;
}

// rows: label and cells; written as aligned text, Markdown and CSV
void WriteSupervisionTable(const std::vector<std::pair<std::string, std::vector<std::string>>>& rows,
                           const std::string& dir) {
  std::vector<std::string> header = {"run"};
  for (const Column& c : kColumns) header.push_back(c.title);
  std::vector<size_t> width(header.size(), 0);
  auto widen = [&](const std::vector<std::string>& r) {
    for (size_t k = 0; k < r.size(); ++k) width[k] = std::max(width[k], r[k].size());
  };
  std::vector<std::vector<std::string>> all = {header};
  for (const auto& [label, cells] : rows) {
    all.push_back({label});
    all.back().insert(all.back().end(), cells.begin(), cells.end());
  }
  for (const auto& r : all) widen(r);
  std::string text, md, csv;
  for (size_t i = 0; i < all.size(); ++i) {
    for (size_t k = 0; k < all[i].size(); ++k) {
      text += all[i][k] + std::string(width[k] - all[i][k].size() + 2, ' ');
      md += "| " + all[i][k] + " ";
      csv += (k ? "," : "") + all[i][k];
    }
    text += "\n", md += "|\n", csv += "\n";
    if (i == 0) {
      for (size_t k = 0; k < all[i].size(); ++k) md += "|---";
      md += "|\n";
    }
  }
  const std::string note =
      "per episode, mean +- std; an intervention is a switch from the controller to the user: by override "
      "(unsafe motion) or on demand (the controller lost the lumen); manual time is the workload proxy";
  std::printf("%s(%s)\n", text.c_str(), note.c_str());
  metrics::WriteFileAtomic((fs::path(dir) / "supervision.md").string(),
                           "Supervision with a simulated user: " + note + ".\n\n" + md);
  metrics::WriteFileAtomic((fs::path(dir) / "supervision.csv").string(), csv);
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
    std::vector<std::pair<std::string, std::vector<std::string>>> rows;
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
      rows.push_back({fs::path(colon).stem().string(), Cells(r.summary)});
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
    rows.push_back({"all (" + std::to_string(all.episodes) + " episodes)", Cells(all)});
    for (const PaperRow& p : kPaper) {
      std::vector<std::string> cells(std::size(kColumns), "-");
      cells[0] = metrics::FormatCell(p.overrides, 2);
      cells[1] = metrics::FormatCell(p.demanded, 2);
      rows.push_back({p.label, cells});
    }
    std::printf("supervision of %s (simulated user), %s\n", a->controller.c_str(), run.colon.c_str());
    WriteSupervisionTable(rows, a->out);
    if (StopRequested()) throw Error("interrupted: the finished episodes and their summary are kept in " + a->out);
  });
}

}  // namespace colonsim::app
