// colonsim eval --colon C0,C1 --controller rule-based --episodes N --seed S
//               --out DIR [--video] [--table] [--config FILE] [--threads T]
// colonsim table SUMMARY.json... --out DIR
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <sstream>

#include "colonsim/app/commands.h"
#include "colonsim/app/evaluation.h"
#include "colonsim/common/error.h"
#include "colonsim/metrics/report.h"
#include "colonsim/metrics/table.h"

namespace colonsim::app {
namespace fs = std::filesystem;
namespace {

void WriteTables(const std::vector<metrics::TableEntry>& entries, const std::string& dir) {
  const auto table = metrics::BuildComparisonTable(entries);
  std::error_code ec;
  fs::create_directories(dir, ec);
  std::printf("%s", metrics::FormatTableText(table).c_str());
  metrics::WriteTableMarkdown((fs::path(dir) / "table.md").string(), table);
  metrics::WriteTableCsv((fs::path(dir) / "table.csv").string(), table);
  std::printf("table: %s/table.md, %s/table.csv\n", dir.c_str(), dir.c_str());
}

}  // namespace

void AddEvalCommand(CLI::App& app) {
  struct Args {
    std::string colons = "C0", controller = "rule-based", out, config, centerline;
    int episodes = 10, threads = 1, video_size = 1024;
    uint64_t seed = 0;
    bool video = false, table = false, check_inside = false;
  };
  auto a = std::make_shared<Args>();
  auto* e = app.add_subcommand("eval", "Evaluate a controller on colon models (headless)");
  e->add_option("--colon", a->colons, "C0..C3 or a mesh path; several with commas")->capture_default_str();
  e->add_option("--centerline", a->centerline, "centreline CSV for a mesh path");
  e->add_option("--controller", a->controller, "rule-based | random | oracle | oracle-steering | policy:PATH")->capture_default_str();
  e->add_option("--episodes", a->episodes, "episodes per colon")->capture_default_str();
  e->add_option("--seed", a->seed, "run seed: same seed, same episodes")->capture_default_str();
  e->add_option("--out", a->out, "output folder")->required();
  e->add_option("--config", a->config, "YAML config (default configs/env.yaml)");
  e->add_option("--threads", a->threads, "episodes run in parallel")->capture_default_str();
  e->add_flag("--video", a->video, "write the first episode's view as a video");
  e->add_option("--video-size", a->video_size, "video frame size in px")->capture_default_str();
  e->add_flag("--table", a->table, "print and write the paper's comparison table");
  e->add_flag("--check-inside", a->check_inside,
              "test every step against the whole deformed wall (brute force, slow): metric outside_steps");
  e->callback([a] {
    const Config root = LoadRootConfig(a->config);
    const auto colons = SplitComma(a->colons);
    if (colons.empty()) throw Error("--colon: give at least one colon (C0..C3 or a mesh path)");
    InstallStopHandler("the finished episodes are kept in " + a->out);
    std::vector<metrics::TableEntry> entries;
    for (const auto& colon : colons) {
      EvalRequest req;
      req.colon = colon;
      req.centerline = a->centerline;
      req.controller = a->controller;
      req.episodes = a->episodes;
      req.seed = a->seed;
      // several colons: one sub-folder each
      req.out_dir = colons.size() == 1 ? a->out : (fs::path(a->out) / fs::path(colon).stem()).string();
      req.video = a->video;
      req.video_size = a->video_size;
      req.threads = a->threads;
      req.check_inside = a->check_inside;
      const EvalResult r = Evaluate(req, root, &StopRequested());
      const auto* success = metrics::FindMetric(r.summary, "success");
      std::printf("%s: %d episodes, success %.2f -> %s/summary.json%s\n", colon.c_str(), r.summary.episodes,
                  success ? success->mean : 0.0, req.out_dir.c_str(), r.interrupted ? " (interrupted)" : "");
      entries.push_back(metrics::ToTableEntry(metrics::ReadSummaryJson((fs::path(req.out_dir) / "summary.json").string())));
      if (r.interrupted) break;
    }
    if (a->table) WriteTables(entries, a->out);
    if (StopRequested()) throw Error("interrupted: the finished episodes and their summary are kept in " + a->out);
  });

  // colonsim check SUMMARY.json --limits LIMITS.yaml: the CI regression
  struct CheckArgs {
    std::string summary, limits;
  };
  auto c = std::make_shared<CheckArgs>();
  auto* cc = app.add_subcommand("check", "Fail when an eval's metrics regress past the limits of a YAML file");
  cc->add_option("summary", c->summary, "summary.json of an eval")->required();
  cc->add_option("--limits", c->limits, "YAML: <metric>_min / <metric>_max keys")->required();
  cc->callback([c] {
    const auto file = metrics::ReadSummaryJson(c->summary);
    const Config limits = Config::LoadFile(c->limits);
    int failed = 0;
    for (const auto& key : metrics::MetricKeys()) {
      const auto* stat = metrics::FindMetric(file.summary, key);
      for (const char* side : {"_min", "_max"}) {
        if (!limits.Has(key + side)) continue;
        const double bound = limits.GetDouble(key + side, 0, -1e12, 1e12);
        const double v = stat ? stat->mean : NAN;
        const bool ok = std::string(side) == "_min" ? v >= bound : v <= bound;
        std::printf("%s %s: %.4g (%s %.4g)\n", ok ? "ok  " : "FAIL", key.c_str(), v,
                    std::string(side) == "_min" ? ">=" : "<=", bound);
        failed += !ok;
      }
    }
    limits.CheckAllUsed();
    if (failed) throw Error(std::to_string(failed) + " metric(s) of " + c->summary + " regressed past " + c->limits);
  });

  struct TableArgs {
    std::vector<std::string> summaries;
    std::string out = ".";
  };
  auto t = std::make_shared<TableArgs>();
  auto* tc = app.add_subcommand("table", "The comparison table of several eval runs (their summary.json)");
  tc->add_option("summaries", t->summaries, "summary.json files")->required();
  tc->add_option("--out", t->out, "folder for table.md and table.csv")->capture_default_str();
  tc->callback([t] {
    std::vector<metrics::TableEntry> entries;
    for (const auto& s : t->summaries) entries.push_back(metrics::ToTableEntry(metrics::ReadSummaryJson(s)));
    WriteTables(entries, t->out);
  });
}

}  // namespace colonsim::app
