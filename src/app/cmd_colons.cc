// colonsim colons generate --out DIR [--seed S --complexity C --name N]
// colonsim colons info FILE [--centerline CSV]
// colonsim colons insufflate FILE --out DIR
#include <cstdio>
#include <iostream>

#include "colonsim/app/commands.h"
#include "colonsim/app/evaluation.h"
#include "colonsim/app/plots.h"
#include "colonsim/geometry/generator.h"
#include "colonsim/geometry/io.h"
#include "colonsim/geometry/stats.h"

namespace colonsim::app {
namespace {

// the colon: section of --config (default configs/env.yaml)
geometry::LoadOptions ColonOptions(const std::string& config_path) {
  return geometry::FromConfig(LoadRootConfig(config_path).Section("colon"));
}

void PrintIntake(const geometry::IntakeReport& r) {
  std::printf("input_vertices: %d\n", r.input_vertices);
  std::printf("input_triangles: %d\n", r.input_triangles);
  std::printf("welded_vertices: %d\n", r.welded_vertices);
  std::printf("dropped_degenerate: %d\n", r.degenerate_dropped);
  std::printf("dropped_duplicate: %d\n", r.duplicate_dropped);
  std::printf("dropped_non_manifold: %d\n", r.non_manifold_dropped);
  std::printf("reoriented: %d\n", r.reoriented);
  std::printf("stitched_edges: %d\n", r.stitched_edges);
  std::printf("holes_filled: %d\n", r.holes_filled);
  std::printf("largest_hole_mm: %.1f\n", r.largest_hole_mm);
  std::printf("components_dropped: %d (%d triangles)\n", r.components_dropped, r.component_triangles_dropped);
  std::printf("simplified_from: %d\n", r.simplified_from);
  std::printf("closed_after_repair: %s\n", r.closed ? "true" : "false");
}

void PrintInsufflation(const geometry::InsufflationReport& r) {
  std::printf("insufflated: %s\n", r.applied ? "true" : "false (already inflated)");
  std::printf("radius_before_p10_median_p90_mm: %.1f %.1f %.1f\n", r.before.p10_mm, r.before.median_mm,
              r.before.p90_mm);
  if (!r.applied) return;
  std::printf("radius_after_p10_median_p90_mm: %.1f %.1f %.1f\n", r.after.p10_mm, r.after.median_mm,
              r.after.p90_mm);
  std::printf("max_growth_mm: %.1f\n", r.max_growth_mm);
  std::printf("held_back_vertices: %d by loops, %d by bends\n", r.clearance_limited_vertices,
              r.bend_limited_vertices);
  std::printf("min_loop_gap_mm: %.1f before, %.1f after\n", r.min_loop_gap_before_mm, r.min_loop_gap_after_mm);
}

}  // namespace

void AddColonsCommand(CLI::App& app) {
  auto* colons = app.add_subcommand("colons", "Generate colon models or print their measures");
  colons->require_subcommand(1);

  struct GenerateArgs {
    std::string out = "assets/colons";
    int64_t seed = -1;
    double complexity = -1;
    std::string name;
  };
  auto gen = std::make_shared<GenerateArgs>();
  auto* g = colons->add_subcommand(
      "generate", "Write C0-C3 (default), or one colon of a given --seed and --complexity");
  g->add_option("--out", gen->out, "output folder")->capture_default_str();
  g->add_option("--seed", gen->seed, "shape seed of a new colon (with --complexity)");
  g->add_option("--complexity", gen->complexity, "0 = C0-like .. 1 = C3-like (up to 1.5)")
      ->check(CLI::Range(0.0, 1.5));
  g->add_option("--name", gen->name, "name of the new colon (default colon_s<seed>_c<complexity>)");
  g->callback([gen] {
    auto write = [&](const geometry::ColonModel& m) {
      geometry::SaveColon(m, gen->out);
      const auto s = geometry::ComputeStats(m);
      std::printf("%s: centerline_mm: %.0f acute_bends: %d triangles: %d -> %s/%s.ply\n", m.name.c_str(),
                  s.centerline_mm, s.acute_bends, s.triangles, gen->out.c_str(), m.name.c_str());
    };
    if (gen->seed < 0 && gen->complexity < 0) {
      for (int k = 0; k < 4; ++k)
        write(geometry::GenerateColon(geometry::NamedColonParams(k), "C" + std::to_string(k)));
      return;
    }
    geometry::GeneratorParams p;
    p.seed = static_cast<uint64_t>(std::max<int64_t>(0, gen->seed));
    p.complexity = gen->complexity < 0 ? 0.5 : gen->complexity;
    char name[64];
    std::snprintf(name, sizeof name, "colon_s%llu_c%.2f", static_cast<unsigned long long>(p.seed), p.complexity);
    write(geometry::GenerateColon(p, gen->name.empty() ? name : gen->name));
  });

  struct InfoArgs {
    std::string path, centerline, plot, config;
  };
  auto info = std::make_shared<InfoArgs>();
  auto* i = colons->add_subcommand("info", "Print a colon's measures as key: value lines");
  i->add_option("path", info->path, "mesh file (PLY, OBJ, STL, ...) or C0..C3")->required();
  i->add_option("--centerline", info->centerline, "centreline CSV (default <stem>_centerline.csv)");
  i->add_option("--plot", info->plot, "also draw the centreline, lumen and landmarks to this PNG");
  i->add_option("--config", info->config, "YAML config whose colon: section sets intake and insufflation");
  i->callback([info] {
    geometry::LoadReport report;
    const auto m = geometry::LoadNamedColon(info->path, info->centerline, ColonOptions(info->config), &report);
    const auto s = geometry::ComputeStats(m);
    std::printf("name: %s\n", m.name.c_str());
    PrintIntake(report.intake);
    PrintInsufflation(report.insufflation);
    std::printf("centerline_mm: %.1f\n", s.centerline_mm);
    std::printf("acute_bends: %d\n", s.acute_bends);
    std::printf("radius_median_mm: %.1f\n", s.radius_median_mm);
    std::printf("radius_p10_mm: %.1f\n", s.radius_p10_mm);
    std::printf("radius_p90_mm: %.1f\n", s.radius_p90_mm);
    std::printf("vertices: %d\n", s.vertices);
    std::printf("triangles: %d\n", s.triangles);
    std::printf("closed: %s\n", s.closed ? "true" : "false");
    std::printf("landmarks: %zu\n", m.landmarks.size());
    if (!info->plot.empty()) {
      char title[128];
      std::snprintf(title, sizeof title, "%s: %.0f mm, %d acute bends", m.name.c_str(), s.centerline_mm, s.acute_bends);
      PlotTrajectories(info->plot, m, {}, {}, title);
      std::printf("plot: %s\n", info->plot.c_str());
    }
  });

  struct InsufflateArgs {
    std::string path, centerline, out, config;
  };
  auto ins = std::make_shared<InsufflateArgs>();
  auto* n = colons->add_subcommand(
      "insufflate", "Write a colon as colonsim takes it in (repaired and insufflated): mesh, centreline, landmarks");
  n->add_option("path", ins->path, "mesh file (PLY, OBJ, STL, ...) or C0..C3")->required();
  n->add_option("--centerline", ins->centerline, "centreline CSV (default <stem>_centerline.csv)");
  n->add_option("--out", ins->out, "output folder (gets <name>.ply, <name>_centerline.csv, <name>_landmarks.csv)")
      ->required();
  n->add_option("--config", ins->config, "YAML config whose colon: section sets intake and insufflation");
  n->callback([ins] {
    geometry::LoadReport report;
    const auto m = geometry::LoadNamedColon(ins->path, ins->centerline, ColonOptions(ins->config), &report);
    geometry::SaveColon(m, ins->out);
    PrintIntake(report.intake);
    PrintInsufflation(report.insufflation);
    std::printf("written: %s/%s.ply\n", ins->out.c_str(), m.name.c_str());
  });
}

}  // namespace colonsim::app
