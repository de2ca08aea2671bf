#include "colonsim/geometry/colon.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include "colonsim/geometry/surface_index.h"

namespace colonsim::geometry {

//------------------------------------ centreline ------------------------------------

Centerline::Centerline(std::vector<Eigen::Vector3d> points_mm) : points_(std::move(points_mm)) {
  arc_.resize(points_.size(), 0.0);
  for (size_t i = 1; i < points_.size(); ++i)
    arc_[i] = arc_[i - 1] + (points_[i] - points_[i - 1]).norm();
}

int Centerline::SegmentAt(double arc_mm) const {
  // first point whose arc exceeds s, minus one: the segment holding s
  auto it = std::upper_bound(arc_.begin(), arc_.end(), arc_mm);
  int i = static_cast<int>(it - arc_.begin()) - 1;
  return std::clamp(i, 0, static_cast<int>(points_.size()) - 2);
}

Eigen::Vector3d Centerline::PointAt(double arc_mm) const {
  if (points_.size() < 2) return points_.empty() ? Eigen::Vector3d::Zero() : points_[0];
  const int i = SegmentAt(arc_mm);
  const double len = arc_[i + 1] - arc_[i];
  const double t = len > 0 ? std::clamp((arc_mm - arc_[i]) / len, 0.0, 1.0) : 0.0;
  return points_[i] + t * (points_[i + 1] - points_[i]);
}

Eigen::Vector3d Centerline::TangentAt(double arc_mm) const {
  if (points_.size() < 2) return Eigen::Vector3d::UnitZ();
  // central difference over +-2 mm smooths the kinks of a polyline
  const double h = 2.0;
  const double a = std::clamp(arc_mm - h, 0.0, length_mm());
  const double b = std::clamp(arc_mm + h, 0.0, length_mm());
  Eigen::Vector3d d = PointAt(b) - PointAt(a);
  if (d.norm() < 1e-9) d = points_[SegmentAt(arc_mm) + 1] - points_[SegmentAt(arc_mm)];
  return d.normalized();
}

namespace {

// nearest point on segment i; returns squared distance
double ProjectOnSegment(const std::vector<Eigen::Vector3d>& pts, int i, const Eigen::Vector3d& p,
                        double* t_out) {
  const Eigen::Vector3d a = pts[i];
  const Eigen::Vector3d ab = pts[i + 1] - a;
  const double len2 = ab.squaredNorm();
  double t = len2 > 0 ? std::clamp((p - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
  *t_out = t;
  return (a + t * ab - p).squaredNorm();
}

}  // namespace

CenterlineProjection Centerline::ProjectNear(const Eigen::Vector3d& p_mm, int hint_segment,
                                             int window) const {
  CenterlineProjection out;
  const int n = static_cast<int>(points_.size());
  if (n < 2) return out;
  const int lo = std::max(0, hint_segment - window);
  const int hi = std::min(n - 2, hint_segment + window);
  double best = INFINITY, best_t = 0;
  int best_i = lo;
  for (int i = lo; i <= hi; ++i) {
    double t;
    const double d2 = ProjectOnSegment(points_, i, p_mm, &t);
    if (d2 < best) {
      best = d2;
      best_i = i;
      best_t = t;
    }
  }
  out.segment = best_i;
  const Eigen::Vector3d ab = points_[best_i + 1] - points_[best_i];
  out.point_mm = points_[best_i] + best_t * ab;
  out.arc_mm = arc_[best_i] + best_t * ab.norm();
  out.distance_mm = std::sqrt(best);
  out.tangent = TangentAt(out.arc_mm);
  return out;
}

CenterlineProjection Centerline::Project(const Eigen::Vector3d& p_mm) const {
  return ProjectNear(p_mm, 0, static_cast<int>(points_.size()));
}

//------------------------------------ colon model -----------------------------------

double ColonModel::RestRadiusAt(double arc_mm) const {
  if (radius_profile_mm.empty()) return 0.0;
  const double x = std::clamp(arc_mm / kProfileStepMm, 0.0,
                              static_cast<double>(radius_profile_mm.size() - 1));
  const size_t i = std::min(static_cast<size_t>(x), radius_profile_mm.size() - 1);
  const size_t j = std::min(i + 1, radius_profile_mm.size() - 1);
  const double f = x - static_cast<double>(i);
  return (1 - f) * radius_profile_mm[i] + f * radius_profile_mm[j];
}

namespace {

// a wall vertex belongs to the tube it bounds: where loops of the colon touch
// (a collapsed CT colon), its nearest centreline point can lie on the other
// loop. Such a vertex, far along the centreline from the median of its mesh
// neighbours, is projected again near their place; repeated, so a cluster of
// them is mended from its rim inwards.
void ProjectOntoOwnLoop(const Mesh& mesh, const Centerline& c, std::vector<CenterlineProjection>* proj) {
  constexpr double kJumpMm = 40.0;  // farther than any neighbour of the same tube lies
  constexpr int kWindow = 30;       // segments searched around the neighbours' place
  constexpr int kRounds = 8;
  const size_t nv = mesh.vertices_mm.size();
  std::vector<std::vector<int>> ring(nv);
  for (const auto& t : mesh.triangles)
    for (int k = 0; k < 3; ++k) {
      ring[t[k]].push_back(t[(k + 1) % 3]);
      ring[t[k]].push_back(t[(k + 2) % 3]);
    }
  std::vector<double> arcs;
  for (int round = 0; round < kRounds; ++round) {
    int moved = 0;
    for (size_t v = 0; v < nv; ++v) {
      if (ring[v].empty()) continue;
      arcs.clear();
      for (int u : ring[v]) arcs.push_back((*proj)[u].arc_mm);
      std::nth_element(arcs.begin(), arcs.begin() + arcs.size() / 2, arcs.end());
      const double median = arcs[arcs.size() / 2];
      if (std::abs((*proj)[v].arc_mm - median) <= kJumpMm) continue;
      const int hint = c.ProjectNear(c.PointAt(median), 0, static_cast<int>(c.points_mm().size())).segment;
      const CenterlineProjection near = c.ProjectNear(mesh.vertices_mm[v].cast<double>(), hint, kWindow);
      if (std::abs(near.arc_mm - (*proj)[v].arc_mm) < 1e-9) continue;
      (*proj)[v] = near;
      ++moved;
    }
    if (moved == 0) break;
  }
}

}  // namespace

void FinalizeColon(ColonModel& model) {
  const auto& c = model.centerline;
  const size_t nv = model.mesh.vertices_mm.size();
  model.vertex_arc_mm.assign(nv, 0.f);
  model.vertex_radius_mm.assign(nv, 0.f);
  // exhaustive projection: ~10k vertices x ~1.4k segments, tens of ms, once
  std::vector<CenterlineProjection> proj(nv);
  for (size_t v = 0; v < nv; ++v) proj[v] = c.Project(model.mesh.vertices_mm[v].cast<double>());
  ProjectOntoOwnLoop(model.mesh, c, &proj);
  for (size_t v = 0; v < nv; ++v) {
    model.vertex_arc_mm[v] = static_cast<float>(proj[v].arc_mm);
    model.vertex_radius_mm[v] = static_cast<float>(proj[v].distance_mm);
  }

  // rest radius profile: the 20th percentile of vertex radii within +-4 mm of
  // each station, i.e. where folds narrow the lumen the profile narrows too
  const int bins = std::max(1, static_cast<int>(std::ceil(c.length_mm() / ColonModel::kProfileStepMm)) + 1);
  std::vector<std::vector<float>> near(bins);
  const double half_window = 4.0;
  for (size_t v = 0; v < nv; ++v) {
    const double s = model.vertex_arc_mm[v];
    const int lo = std::max(0, static_cast<int>(std::ceil((s - half_window) / ColonModel::kProfileStepMm)));
    const int hi = std::min(bins - 1, static_cast<int>(std::floor((s + half_window) / ColonModel::kProfileStepMm)));
    for (int b = lo; b <= hi; ++b) near[b].push_back(model.vertex_radius_mm[v]);
  }
  model.radius_profile_mm.assign(bins, 0.f);
  float last = 0.f;
  for (int b = 0; b < bins; ++b) {
    auto& r = near[b];
    if (r.empty()) {
      model.radius_profile_mm[b] = last;  // a gap in the mesh: carry the last value
      continue;
    }
    const size_t k = r.size() / 5;
    std::nth_element(r.begin(), r.begin() + k, r.end());
    last = model.radius_profile_mm[b] = r[k];
  }
  // fill leading gaps from the first value found
  for (int b = bins - 1; b > 0; --b)
    if (model.radius_profile_mm[b - 1] == 0.f) model.radius_profile_mm[b - 1] = model.radius_profile_mm[b];
  model.surface_index = std::make_shared<const SurfaceIndex>(model.mesh);
}

}  // namespace colonsim::geometry
