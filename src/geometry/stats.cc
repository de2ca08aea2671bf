#include "colonsim/geometry/stats.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <utility>

namespace colonsim::geometry {

int CountAcuteBends(const Centerline& c, double window_mm, double threshold_deg) {
  const double len = c.length_mm();
  const double half = window_mm / 2;
  if (len < window_mm) return 0;
  const double cos_threshold = std::cos(threshold_deg * M_PI / 180.0);
  // tangents (chords over +-5 mm, which tames a CT centreline's voxel noise)
  // at either end of a window centred on each 1 mm station; acute stations
  // closer than one window belong to the same bend
  auto tangent = [&c](double s) { return (c.PointAt(s + 5) - c.PointAt(s - 5)).normalized(); };
  int bends = 0;
  double last_acute = -1e9;
  for (double s = half; s <= len - half; s += 1.0) {
    if (tangent(s - half).dot(tangent(s + half)) >= cos_threshold) continue;
    if (s - last_acute > window_mm) ++bends;
    last_acute = s;
  }
  return bends;
}

bool IsClosed(const Mesh& mesh) {
  // every undirected edge must be used by exactly two triangles
  std::map<std::pair<int, int>, int> uses;
  for (const auto& t : mesh.triangles)
    for (int k = 0; k < 3; ++k) {
      int a = t[k], b = t[(k + 1) % 3];
      if (a > b) std::swap(a, b);
      ++uses[{a, b}];
    }
  if (uses.empty()) return false;
  for (const auto& [edge, n] : uses)
    if (n != 2) return false;
  return true;
}

namespace {

// crossings of the ray o + t d (t > 0) with the triangles (Moller-Trumbore)
int Crossings(const Mesh& mesh, const std::vector<Eigen::Vector3f>& vs, const Eigen::Vector3d& o,
              const Eigen::Vector3d& d) {
  int count = 0;
  for (const auto& t : mesh.triangles) {
    const Eigen::Vector3d a = vs[t[0]].cast<double>();
    const Eigen::Vector3d e1 = vs[t[1]].cast<double>() - a, e2 = vs[t[2]].cast<double>() - a;
    const Eigen::Vector3d h = d.cross(e2);
    const double det = e1.dot(h);
    if (std::abs(det) < 1e-12) continue;
    const Eigen::Vector3d s = o - a;
    const double u = s.dot(h) / det;
    if (u < 0 || u > 1) continue;
    const Eigen::Vector3d q = s.cross(e1);
    const double v = d.dot(q) / det;
    if (v < 0 || u + v > 1) continue;
    if (e2.dot(q) / det > 0) ++count;
  }
  return count;
}

}  // namespace

bool InsideSurface(const Mesh& mesh, const std::vector<Eigen::Vector3f>& vertices, const Eigen::Vector3d& p) {
  const Eigen::Vector3d dirs[3] = {Eigen::Vector3d(1, 0.31, 0.17).normalized(),
                                   Eigen::Vector3d(-0.23, 1, 0.41).normalized(),
                                   Eigen::Vector3d(0.37, -0.29, 1).normalized()};
  int votes = 0;
  for (const auto& d : dirs) votes += Crossings(mesh, vertices, p, d) % 2;
  return votes >= 2;
}

double WindingNumber(const Mesh& mesh, const std::vector<Eigen::Vector3f>& vertices, const Eigen::Vector3d& p) {
  // each triangle's solid angle, Van Oosterom and Strackee's formula:
  // tan(omega / 2) = a . (b x c) / (|a||b||c| + (a.b)|c| + (a.c)|b| + (b.c)|a|)
  double total = 0;
  for (const auto& t : mesh.triangles) {
    const Eigen::Vector3d a = vertices[t[0]].cast<double>() - p;
    const Eigen::Vector3d b = vertices[t[1]].cast<double>() - p;
    const Eigen::Vector3d c = vertices[t[2]].cast<double>() - p;
    const double la = a.norm(), lb = b.norm(), lc = c.norm();
    const double num = a.dot(b.cross(c));
    const double den = la * lb * lc + a.dot(b) * lc + a.dot(c) * lb + b.dot(c) * la;
    total += 2.0 * std::atan2(num, den);
  }
  return total / (4.0 * M_PI);
}

ColonStats ComputeStats(const ColonModel& model) {
  ColonStats s;
  s.centerline_mm = model.centerline.length_mm();
  s.acute_bends = CountAcuteBends(model.centerline);
  s.vertices = static_cast<int>(model.mesh.vertices_mm.size());
  s.triangles = static_cast<int>(model.mesh.triangles.size());
  s.closed = IsClosed(model.mesh);
  std::vector<float> r = model.vertex_radius_mm;
  if (!r.empty()) {
    auto pct = [&r](double q) {
      const size_t k = std::min(r.size() - 1, static_cast<size_t>(q * (r.size() - 1)));
      std::nth_element(r.begin(), r.begin() + k, r.end());
      return static_cast<double>(r[k]);
    };
    s.radius_p10_mm = pct(0.1);
    s.radius_median_mm = pct(0.5);
    s.radius_p90_mm = pct(0.9);
  }
  return s;
}

}  // namespace colonsim::geometry
