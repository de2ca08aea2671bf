// colonsim colons generate --out DIR [--seed S --complexity C --name N]
// colonsim colons info FILE [--centerline CSV]
// colonsim colons insufflate FILE --out DIR
// colonsim colons stats [DIR_OR_FILES...] [--generate N --seed S] [--plot PNG] [--json JSON]
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <iostream>
#include <sstream>

#include "colonsim/app/commands.h"
#include "colonsim/app/evaluation.h"
#include "colonsim/app/plots.h"
#include "colonsim/geometry/generator.h"
#include "colonsim/common/error.h"
#include "colonsim/common/fs.h"
#include "colonsim/geometry/io.h"
#include "colonsim/geometry/shape_stats.h"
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

// ------------------------------- colons stats --------------------------------

// one measure of ShapeStats, as the stats table prints it
struct Metric {
  std::string key, unit;
  std::function<double(const geometry::ShapeStats&)> get;
};

std::vector<Metric> Metrics() {
  using S = geometry::ShapeStats;
  std::vector<Metric> m = {
      {"length_mm", "mm", [](const S& s) { return s.length_mm; }},
      {"acute_bends", "", [](const S& s) { return double(s.acute_bends); }},
      {"bends_per_m", "1/m", [](const S& s) { return s.bends_per_m; }},
      {"tortuosity", "", [](const S& s) { return s.tortuosity; }},
  };
  for (size_t k = 0; k < 4; ++k) {
    const char* names[] = {"rectosigmoid", "descending", "transverse", "ascending"};
    m.push_back({std::string("tortuosity_") + names[k], "",
                 [k](const S& s) { return k < s.segments.size() ? s.segments[k].tortuosity : 1.0; }});
  }
  const auto& edges = geometry::kCurvatureBandEdgesMm;
  for (size_t b = 0; b + 1 < edges.size(); ++b) {
    char key[64];
    std::snprintf(key, sizeof key, "curvature_%g_%gmm", edges[b], edges[b + 1]);
    m.push_back({key, "rad/m", [b](const S& s) { return b < s.curvature_rms_per_m.size() ? s.curvature_rms_per_m[b] : 0.0; }});
  }
  m.push_back({"curvature_total", "rad/m", [](const S& s) { return s.curvature_rms_total_per_m; }});
  m.push_back({"max_turn_150mm_deg", "deg", [](const S& s) { return s.max_turn_deg; }});
  m.push_back({"radius_p10_mm", "mm", [](const S& s) { return s.radius_p10_mm; }});
  m.push_back({"radius_median_mm", "mm", [](const S& s) { return s.radius_median_mm; }});
  m.push_back({"radius_p90_mm", "mm", [](const S& s) { return s.radius_p90_mm; }});
  m.push_back({"radius_min_mm", "mm", [](const S& s) { return s.radius_min_mm; }});
  return m;
}

// published population figures (mean, sd) of a metric, to print and plot
struct Published {
  std::string metric, source;
  double mean, sd;
};
const std::vector<Published>& PublishedFigures() {
  static const std::vector<Published> p = {
      {"length_mm", "Khashab 2009 (505 CTC, insufflated)", 1895, 263},
      {"length_mm", "Utano 2021 (295 CTC, computed centreline)", 1503, 185},
      {"acute_bends", "Khashab 2009 acute-angle flexures", 10.9, 2.4},
      // Khashab's flexures over Khashab's mean length
      {"bends_per_m", "Khashab 2009 (10.9 +- 2.4 per 1.895 m)", 10.9 / 1.895, 2.4 / 1.895},
  };
  return p;
}

// the colons named on the command line: files, folders (every mesh with a
// centreline CSV beside it), C0..C3 and gen:realistic:SEED
std::vector<std::string> ExpandInputs(const std::vector<std::string>& inputs) {
  namespace fs = std::filesystem;
  std::vector<std::string> out;
  for (const auto& in : inputs) {
    if (!fs::is_directory(in)) {
      out.push_back(in);
      continue;
    }
    std::vector<std::string> found;
    for (const auto& e : fs::directory_iterator(in)) {
      const std::string ext = e.path().extension().string();
      if (ext != ".ply" && ext != ".stl" && ext != ".obj") continue;
      const fs::path cl = e.path().parent_path() / (e.path().stem().string() + "_centerline.csv");
      if (fs::exists(cl)) found.push_back(e.path().string());
    }
    if (found.empty()) throw Error("colons stats: folder " + in + " holds no mesh with a <stem>_centerline.csv beside it");
    std::sort(found.begin(), found.end());
    out.insert(out.end(), found.begin(), found.end());
  }
  return out;
}

void PrintColonRows(const std::vector<geometry::ShapeStats>& colons) {
  std::printf("%-22s %8s %6s %7s %6s %s %7s %7s\n", "colon", "length", "bends", "per_m", "tort",
              "tort_segments(rs,de,tr,as)", "r_med", "r_min");
  for (const auto& s : colons) {
    std::printf("%-22s %8.0f %6d %7.2f %6.2f ", s.name.c_str(), s.length_mm, s.acute_bends, s.bends_per_m,
                s.tortuosity);
    for (const auto& seg : s.segments) std::printf("%5.2f ", seg.tortuosity);
    std::printf("%s %7.1f %7.1f\n", s.segments_from_landmarks ? "   " : "(q)", s.radius_median_mm, s.radius_min_mm);
  }
}

// the distribution of every metric over `reference`, and where each colon of
// `compared` and each published mean falls in it
void PrintDistribution(const std::vector<geometry::ShapeStats>& reference,
                       const std::vector<geometry::ShapeStats>& compared) {
  std::printf("\ndistribution over %zu colons: p10 p50 p90 (mean sd)", reference.size());
  if (!compared.empty()) std::printf("; a colon's percentile, \"out\" when outside p10-p90");
  for (const auto& c : compared) std::printf(" | %s value (percentile)", c.name.c_str());
  std::printf("\n");
  for (const Metric& m : Metrics()) {
    std::vector<double> v;
    for (const auto& s : reference) v.push_back(m.get(s));
    const geometry::Distribution d = geometry::Summarise(v);
    std::printf("%-28s %8.3g %8.3g %8.3g (%.3g %.3g)", m.key.c_str(), d.p10, d.p50, d.p90, d.mean, d.sd);
    for (const auto& c : compared) {
      const double x = m.get(c);
      std::printf(" | %8.3g (%3.0f%%%s)", x, geometry::PercentileRank(v, x), x >= d.p10 && x <= d.p90 ? "" : " out");
    }
    std::printf("\n");
  }
  std::printf("\npublished figures (mean +- sd) and where the mean falls:\n");
  for (const Published& p : PublishedFigures()) {
    std::vector<double> v;
    for (const Metric& m : Metrics())
      if (m.key == p.metric)
        for (const auto& s : reference) v.push_back(m.get(s));
    std::printf("%-14s %-44s %7.4g +- %-6.3g mean at %3.0f%%, mean-sd at %3.0f%%, mean+sd at %3.0f%%\n",
                p.metric.c_str(), p.source.c_str(), p.mean, p.sd, geometry::PercentileRank(v, p.mean),
                geometry::PercentileRank(v, p.mean - p.sd), geometry::PercentileRank(v, p.mean + p.sd));
  }
}

std::string StatsJson(const std::vector<geometry::ShapeStats>& colons, const std::string& indent) {
  std::ostringstream o;
  o << "[";
  for (size_t i = 0; i < colons.size(); ++i) {
    o << (i ? "," : "") << "\n" << indent << "  {\"name\": \"" << colons[i].name << "\"";
    for (const Metric& m : Metrics()) o << ", \"" << m.key << "\": " << m.get(colons[i]);
    o << ", \"segments_from_landmarks\": " << (colons[i].segments_from_landmarks ? "true" : "false") << "}";
  }
  o << "\n" << indent << "]";
  return o.str();
}

void WriteStatsJson(const std::string& path, const std::vector<geometry::ShapeStats>& reference,
                    const std::vector<geometry::ShapeStats>& compared) {
  std::ostringstream o;
  o << "{\n  \"distribution\": {";
  bool first = true;
  for (const Metric& m : Metrics()) {
    std::vector<double> v;
    for (const auto& s : reference) v.push_back(m.get(s));
    const auto d = geometry::Summarise(v);
    o << (first ? "" : ",") << "\n    \"" << m.key << "\": {\"n\": " << d.n << ", \"p10\": " << d.p10
      << ", \"p50\": " << d.p50 << ", \"p90\": " << d.p90 << ", \"mean\": " << d.mean << ", \"sd\": " << d.sd << "}";
    first = false;
  }
  o << "\n  },\n  \"reference\": " << StatsJson(reference, "  ") << ",\n  \"compared\": " << StatsJson(compared, "  ")
    << "\n}\n";
  WriteFileAtomic(path, o.str());
}

// one panel per headline metric: the reference distribution, the compared
// colons and the published figures
void PlotStats(const std::string& png, const std::vector<geometry::ShapeStats>& reference,
               const std::vector<geometry::ShapeStats>& compared, const std::string& title) {
  const char* shown[] = {"length_mm", "acute_bends", "bends_per_m", "tortuosity", "tortuosity_rectosigmoid",
                         "tortuosity_transverse", "radius_median_mm", "radius_min_mm", "curvature_20_50mm",
                         "curvature_50_100mm", "curvature_100_250mm", "curvature_250_500mm", "max_turn_150mm_deg"};
  std::vector<DistributionPanel> panels;
  for (const char* key : shown)
    for (const Metric& m : Metrics()) {
      if (m.key != key) continue;
      DistributionPanel p;
      p.title = m.key + (m.unit.empty() ? "" : " (" + m.unit + ")");
      for (const auto& s : reference) p.values.push_back(m.get(s));
      for (const auto& s : compared) p.markers.push_back({s.name, m.get(s)});
      for (const Published& f : PublishedFigures())
        if (f.metric == m.key) p.references.push_back({f.source.substr(0, f.source.find(' ', 8)), f.mean, f.sd});
      panels.push_back(p);
    }
  PlotDistributions(png, panels, title);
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
    uint64_t seed = 0;
    if (geometry::ParseGeneratedSpec(info->path, &seed)) {
      std::printf("generated: realistic family, seed %llu\n", static_cast<unsigned long long>(seed));
    } else {
      PrintIntake(report.intake);
      PrintInsufflation(report.insufflation);
    }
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

  struct StatsArgs {
    std::vector<std::string> inputs;
    int generate = 0;
    int64_t seed = 0;
    std::string plot, json, config;
    bool per_colon = false;
  };
  auto st = std::make_shared<StatsArgs>();
  auto* t = colons->add_subcommand(
      "stats", "Shape statistics of a set of colons (length, acute bends, tortuosity, curvature spectrum, "
               "radius): the distribution of the generated family, where given colons and published figures fall");
  t->add_option("inputs", st->inputs, "colons to compare: mesh files, folders of meshes, C0..C3, gen:realistic:SEED");
  t->add_option("--generate", st->generate, "the reference distribution: N colons of the realistic family")
      ->check(CLI::Range(0, 100000));
  t->add_option("--seed", st->seed, "first seed of the generated colons (seeds S..S+N-1)")->capture_default_str()
      ->check(CLI::Range(int64_t{0}, int64_t{1} << 62));
  t->add_option("--plot", st->plot, "draw the distributions with the compared colons and published figures (PNG)");
  t->add_option("--json", st->json, "write every colon's statistics and the distribution (JSON)");
  t->add_option("--config", st->config, "YAML config whose colon: section sets intake and insufflation");
  t->add_flag("--per-colon", st->per_colon, "also print a row for every generated colon");
  t->callback([st] {
    if (st->inputs.empty() && st->generate == 0)
      throw Error("colons stats: give colons to measure, --generate N, or both");
    const geometry::LoadOptions options = ColonOptions(st->config);
    std::vector<geometry::ShapeStats> compared, reference;
    for (const auto& in : ExpandInputs(st->inputs))
      compared.push_back(geometry::ComputeShapeStats(geometry::LoadNamedColon(in, "", options)));
    for (int k = 0; k < st->generate; ++k) {
      geometry::RealisticParams p;
      p.seed = static_cast<uint64_t>(st->seed) + k;
      p.insufflation = options.insufflation;  // as the compared colons
      reference.push_back(geometry::ComputeShapeStats(
          geometry::GenerateRealisticColon(p, "gen_realistic_" + std::to_string(p.seed))));
    }
    // without a generated set, the given colons are the distribution
    const bool own = reference.empty();
    if (own) reference = compared;
    if (st->per_colon || own) PrintColonRows(reference);
    if (!own) PrintColonRows(compared);
    PrintDistribution(reference, own ? std::vector<geometry::ShapeStats>{} : compared);
    if (!st->json.empty()) {
      WriteStatsJson(st->json, reference, own ? std::vector<geometry::ShapeStats>{} : compared);
      std::printf("json: %s\n", st->json.c_str());
    }
    if (!st->plot.empty()) {
      char title[160];
      std::snprintf(title, sizeof title, "%zu %s colons: histogram, 10-90%% band; lines: compared colons; bars: published mean +- sd",
                    reference.size(), own ? "given" : "generated (realistic)");
      PlotStats(st->plot, reference, own ? std::vector<geometry::ShapeStats>{} : compared, title);
      std::printf("plot: %s\n", st->plot.c_str());
    }
  });
}

}  // namespace colonsim::app
