#include "colonsim/geometry/surface_index.h"

#include <algorithm>
#include <cmath>

namespace colonsim::geometry {

bool RayHitsTriangle(const Eigen::Vector3d& o, const Eigen::Vector3d& d, const Eigen::Vector3d& a,
                     const Eigen::Vector3d& b, const Eigen::Vector3d& c, bool ray) {
  const Eigen::Vector3d e1 = b - a, e2 = c - a;
  const Eigen::Vector3d h = d.cross(e2);
  const double det = e1.dot(h);
  if (std::abs(det) < 1e-12) return false;
  const double inv = 1.0 / det;
  const Eigen::Vector3d s = o - a;
  const double u = s.dot(h) * inv;
  if (u < 0 || u > 1) return false;
  const Eigen::Vector3d q = s.cross(e1);
  const double v = d.dot(q) * inv;
  if (v < 0 || u + v > 1) return false;
  const double t = e2.dot(q) * inv;
  return t > 0 && (ray || t <= 1);
}

SurfaceIndex::SurfaceIndex(const Mesh& mesh, double cell_mm) : triangles_(mesh.triangles), cell_mm_(cell_mm) {
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(INFINITY), hi = -lo;
  for (const auto& v : mesh.vertices_mm) {
    lo = lo.cwiseMin(v.cast<double>());
    hi = hi.cwiseMax(v.cast<double>());
  }
  if (mesh.vertices_mm.empty()) lo = hi = Eigen::Vector3d::Zero();
  for (int axis = 0; axis < 3; ++axis) {
    Grid& g = grids_[axis];
    g.u = (axis + 1) % 3;
    g.v = (axis + 2) % 3;
    g.origin = Eigen::Vector2d(lo[g.u], lo[g.v]);
    g.nu = std::max(1, static_cast<int>(std::ceil((hi[g.u] - lo[g.u]) / cell_mm)) + 1);
    g.nv = std::max(1, static_cast<int>(std::ceil((hi[g.v] - lo[g.v]) / cell_mm)) + 1);
    // counting sort of (cell, triangle) pairs: two passes over the triangles
    auto cells = [&](const Eigen::Vector3i& t, auto&& visit) {
      double u0 = INFINITY, u1 = -INFINITY, v0 = INFINITY, v1 = -INFINITY;
      for (int k = 0; k < 3; ++k) {
        const Eigen::Vector3f& p = mesh.vertices_mm[t[k]];
        u0 = std::min<double>(u0, p[g.u]), u1 = std::max<double>(u1, p[g.u]);
        v0 = std::min<double>(v0, p[g.v]), v1 = std::max<double>(v1, p[g.v]);
      }
      const int a0 = std::clamp(static_cast<int>((u0 - g.origin[0]) / cell_mm), 0, g.nu - 1);
      const int a1 = std::clamp(static_cast<int>((u1 - g.origin[0]) / cell_mm), 0, g.nu - 1);
      const int b0 = std::clamp(static_cast<int>((v0 - g.origin[1]) / cell_mm), 0, g.nv - 1);
      const int b1 = std::clamp(static_cast<int>((v1 - g.origin[1]) / cell_mm), 0, g.nv - 1);
      for (int a = a0; a <= a1; ++a)
        for (int b = b0; b <= b1; ++b) visit(a * g.nv + b);
    };
    g.start.assign(static_cast<size_t>(g.nu) * g.nv + 1, 0);
    for (const auto& t : triangles_) cells(t, [&](int c) { ++g.start[c + 1]; });
    for (size_t c = 1; c < g.start.size(); ++c) g.start[c] += g.start[c - 1];
    g.items.resize(g.start.back());
    std::vector<uint32_t> fill(g.start.begin(), g.start.end() - 1);
    for (int i = 0; i < static_cast<int>(triangles_.size()); ++i)
      cells(triangles_[i], [&](int c) { g.items[fill[c]++] = i; });
  }
}

Eigen::Vector3d SurfaceIndex::RayOrigin(int axis, const Eigen::Vector3d& p) {
  Eigen::Vector3d o = p;
  o[(axis + 1) % 3] += 3.1e-4;
  o[(axis + 2) % 3] += 7.3e-4;
  return o;
}

int SurfaceIndex::Crossings(int axis, const Eigen::Vector3d& p_in, const std::vector<Eigen::Vector3f>& vertices,
                            const std::function<bool(int)>& skip) const {
  const Grid& g = grids_[axis];
  const Eigen::Vector3d p = RayOrigin(axis, p_in);
  const int a = static_cast<int>(std::floor((p[g.u] - g.origin[0]) / cell_mm_));
  const int b = static_cast<int>(std::floor((p[g.v] - g.origin[1]) / cell_mm_));
  if (a < 0 || b < 0 || a >= g.nu || b >= g.nv) return 0;
  const int c = a * g.nv + b;
  Eigen::Vector3d d = Eigen::Vector3d::Zero();
  d[axis] = 1;
  int count = 0;
  for (uint32_t k = g.start[c]; k < g.start[c + 1]; ++k) {
    const int i = g.items[k];
    if (skip && skip(i)) continue;
    const Eigen::Vector3i& t = triangles_[i];
    if (RayHitsTriangle(p, d, vertices[t[0]].cast<double>(), vertices[t[1]].cast<double>(),
                        vertices[t[2]].cast<double>(), true))
      ++count;
  }
  return count;
}

bool SurfaceIndex::Inside(const Eigen::Vector3d& p, const std::vector<Eigen::Vector3f>& vertices) const {
  int votes = 0;
  for (int axis = 0; axis < 3; ++axis) votes += Crossings(axis, p, vertices, {}) % 2;
  return votes >= 2;
}

}  // namespace colonsim::geometry
