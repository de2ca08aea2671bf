#include "wall_model.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <string>

#include "colonsim/common/error.h"

namespace colonsim::physics {
namespace {

bool IsAnchoredSegment(const std::string& name) {
  return name == "rectum" || name == "descending" || name == "splenic_flexure" ||
         name == "hepatic_flexure" || name == "ascending";
}

// a flexure landmark marks the bend; this far past it the colon runs on as
// its next part whether or not the landmarks name it: the mobile transverse
// colon after the splenic flexure, the anchored ascending colon after the
// hepatic (mm; the generated colons' flexures span 60 mm, and CT landmark
// files such as ../shared/data's name no transverse colon)
constexpr double kFlexureMm = 60;

// 1 inside anchored landmark segments, 0 elsewhere
double AnchorIndicator(const geometry::ColonModel& model, double arc_mm) {
  const auto& marks = model.landmarks;
  double value = 0;
  for (size_t i = 0; i < marks.size(); ++i) {
    if (marks[i].arc_mm > arc_mm) continue;
    value = IsAnchoredSegment(marks[i].name) ? 1.0 : 0.0;
    if (marks[i].name == "splenic_flexure" && arc_mm - marks[i].arc_mm > kFlexureMm) value = 0.0;
  }
  return value;
}

std::vector<int> SortedByArc(const std::vector<double>& arc) {
  std::vector<int> order(arc.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return arc[a] < arc[b]; });
  return order;
}

}  // namespace

double AnchorWeight(const geometry::ColonModel& model, double arc_mm, double blend_mm) {
  if (model.landmarks.empty()) return 0.0;
  if (blend_mm <= 0) return AnchorIndicator(model, arc_mm);
  // mean of the indicator over [s - b/2, s + b/2]: a linear ramp at each boundary
  constexpr int kSamples = 16;
  double sum = 0;
  for (int k = 0; k < kSamples; ++k) {
    const double s = arc_mm + blend_mm * ((k + 0.5) / kSamples - 0.5);
    sum += AnchorIndicator(model, s);
  }
  return sum / kSamples;
}

std::pair<int, int> WallModel::ArcRange(double lo_mm, double hi_mm) const {
  const auto first = std::lower_bound(sorted_arc_mm.begin(), sorted_arc_mm.end(), lo_mm);
  const auto last = std::lower_bound(first, sorted_arc_mm.end(), hi_mm);
  return {static_cast<int>(first - sorted_arc_mm.begin()),
          static_cast<int>(last - sorted_arc_mm.begin())};
}

WallModel BuildWallModel(const geometry::ColonModel& model, const WallSpec& spec) {
  const auto& mesh = model.mesh;
  const int n = static_cast<int>(mesh.vertices_mm.size());
  if (n == 0 || mesh.triangles.empty())
    throw colonsim::Error("physics: colon model '" + model.name + "' has no surface");
  if (static_cast<int>(model.vertex_arc_mm.size()) != n || model.radius_profile_mm.empty())
    throw colonsim::Error("physics: colon model '" + model.name +
                          "' lacks per-vertex arc data (call geometry::FinalizeColon)");
  WallModel w;
  w.rest_mm.resize(n);
  w.arc_mm.resize(n);
  for (int i = 0; i < n; ++i) {
    w.rest_mm[i] = mesh.vertices_mm[i].cast<double>();
    w.arc_mm[i] = model.vertex_arc_mm[i];
  }
  // a segmented CT colon is collapsed (not insufflated): in places the wall
  // lies closer to the centreline than the capsule's radius, so the capsule
  // would start wedged and be squeezed out. Rest positions are opened
  // radially to open_radius_mm; a wide (generated) colon is left unchanged.
  if (spec.open_radius_mm > 0) {
    int hint = 0;
    for (int k : SortedByArc(w.arc_mm)) {
      const geometry::CenterlineProjection pc =
          model.centerline.ProjectNear(w.rest_mm[k], hint, 60);
      hint = pc.segment;
      const Eigen::Vector3d off = w.rest_mm[k] - pc.point_mm;
      const double d = off.norm();
      if (d < spec.open_radius_mm && d > 1e-6) w.rest_mm[k] = pc.point_mm + off * (spec.open_radius_mm / d);
    }
  }

  // lumped mass: a third of each adjacent triangle's area
  std::vector<double> area(n, 0.0);
  std::vector<std::pair<int, int>> edges;
  edges.reserve(mesh.triangles.size() * 3);
  for (const auto& t : mesh.triangles) {
    for (int k = 0; k < 3; ++k) {
      if (t[k] < 0 || t[k] >= n)
        throw colonsim::Error("physics: colon model '" + model.name +
                              "' has a triangle with a bad vertex index");
    }
    const double a =
        0.5 * (w.rest_mm[t[1]] - w.rest_mm[t[0]]).cross(w.rest_mm[t[2]] - w.rest_mm[t[0]]).norm();
    for (int k = 0; k < 3; ++k) {
      area[t[k]] += a / 3.0;
      const int i = t[k], j = t[(k + 1) % 3];
      if (i != j) edges.emplace_back(std::min(i, j), std::max(i, j));
    }
  }
  std::sort(edges.begin(), edges.end());
  edges.erase(std::unique(edges.begin(), edges.end()), edges.end());
  w.edges = std::move(edges);
  w.node_edges.assign(n, {});
  for (int e = 0; e < static_cast<int>(w.edges.size()); ++e) {
    w.node_edges[w.edges[e].first].push_back(e);
    w.node_edges[w.edges[e].second].push_back(e);
  }

  // rest spring per node from a support pressure per displacement, so the wall
  // answers a push the same on meshes of any density: k_i = p * A_i; the mass
  // per area follows from the natural frequency of the mobile wall, and
  // anchored nodes (stiffer, same mass) ring faster
  const double support = spec.support_pa_per_mm * 1e-6 * kNewton;  // mN / mm^2 per mm
  const double w0 = spec.natural_frequency_rad_s;
  const double density_kg_mm2 = support / (w0 * w0);
  w.mass_kg.resize(n);
  w.omega2.resize(n);
  for (int i = 0; i < n; ++i) {
    w.mass_kg[i] = area[i] > 1e-9 ? area[i] * density_kg_mm2 : 0.0;
    const double anchor = 1.0 + (spec.anchor_factor - 1.0) *
                                    AnchorWeight(model, w.arc_mm[i], spec.anchor_blend_mm);
    w.omega2[i] = support * anchor / density_kg_mm2;
  }

  // the spatial grid: counting sort of the nodes by cell
  Eigen::Vector3d lo = w.rest_mm[0], hi = lo;
  for (const auto& p : w.rest_mm) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
  w.grid_origin = lo;
  for (int k = 0; k < 3; ++k)
    w.grid_size[k] = std::max(1, static_cast<int>(std::floor((hi[k] - lo[k]) / w.grid_cell_mm)) + 1);
  auto cell = [&w](const Eigen::Vector3d& p) {
    Eigen::Vector3i c;
    for (int k = 0; k < 3; ++k)
      c[k] = std::clamp(static_cast<int>(std::floor((p[k] - w.grid_origin[k]) / w.grid_cell_mm)), 0,
                        w.grid_size[k] - 1);
    return (c[0] * w.grid_size[1] + c[1]) * w.grid_size[2] + c[2];
  };
  w.grid_start.assign(static_cast<size_t>(w.grid_size.prod()) + 1, 0);
  for (const auto& p : w.rest_mm) ++w.grid_start[cell(p) + 1];
  for (size_t c = 1; c < w.grid_start.size(); ++c) w.grid_start[c] += w.grid_start[c - 1];
  w.grid_nodes.resize(n);
  std::vector<int> fill(w.grid_start.begin(), w.grid_start.end() - 1);
  for (int i = 0; i < n; ++i) w.grid_nodes[fill[cell(w.rest_mm[i])]++] = i;

  w.by_arc = SortedByArc(w.arc_mm);
  w.sorted_arc_mm.resize(n);
  for (int k = 0; k < n; ++k) w.sorted_arc_mm[k] = w.arc_mm[w.by_arc[k]];
  return w;
}

}  // namespace colonsim::physics
