// Mesh intake, the combinatorial half: welding, degenerate, duplicate and
// non-manifold triangles. The surface half (orientation, stitching, hole
// filling, components, simplification) is CGAL's, in cgal_repair.cc.
#include "colonsim/geometry/intake.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <unordered_map>
#include <vector>

#include "cgal_repair.h"
#include "colonsim/common/error.h"

namespace colonsim::geometry {
namespace {

struct CellHash {
  size_t operator()(const std::array<int64_t, 3>& c) const {
    return static_cast<size_t>(c[0] * 73856093LL ^ c[1] * 19349663LL ^ c[2] * 83492791LL);
  }
};

// merges vertices closer than `tol` (grid of cell `tol`, neighbouring cells
// searched, so a pair straddling a cell border merges too); returns the new
// index of every old vertex and compacts mesh.vertices_mm
std::vector<int> Weld(Mesh& mesh, double tol) {
  std::unordered_map<std::array<int64_t, 3>, std::vector<int>, CellHash> grid;
  grid.reserve(mesh.vertices_mm.size());
  std::vector<Eigen::Vector3f> kept;
  kept.reserve(mesh.vertices_mm.size());
  std::vector<int> remap(mesh.vertices_mm.size());
  const double tol2 = tol * tol;
  for (size_t v = 0; v < mesh.vertices_mm.size(); ++v) {
    const Eigen::Vector3f& p = mesh.vertices_mm[v];
    const std::array<int64_t, 3> c = {static_cast<int64_t>(std::floor(p.x() / tol)),
                                      static_cast<int64_t>(std::floor(p.y() / tol)),
                                      static_cast<int64_t>(std::floor(p.z() / tol))};
    int found = -1;
    for (int dx = -1; dx <= 1 && found < 0; ++dx)
      for (int dy = -1; dy <= 1 && found < 0; ++dy)
        for (int dz = -1; dz <= 1 && found < 0; ++dz) {
          const auto it = grid.find({c[0] + dx, c[1] + dy, c[2] + dz});
          if (it == grid.end()) continue;
          for (int k : it->second)
            if ((kept[k] - p).cast<double>().squaredNorm() <= tol2) {
              found = k;
              break;
            }
        }
    if (found < 0) {
      found = static_cast<int>(kept.size());
      kept.push_back(p);
      grid[c].push_back(found);
    }
    remap[v] = found;
  }
  mesh.vertices_mm = std::move(kept);
  return remap;
}

bool Degenerate(const Mesh& mesh, const Eigen::Vector3i& t) {
  if (t[0] == t[1] || t[1] == t[2] || t[0] == t[2]) return true;
  const Eigen::Vector3d a = mesh.vertices_mm[t[0]].cast<double>();
  const Eigen::Vector3d b = mesh.vertices_mm[t[1]].cast<double>();
  const Eigen::Vector3d c = mesh.vertices_mm[t[2]].cast<double>();
  return (b - a).cross(c - a).squaredNorm() < 1e-18;
}

// the triangle's vertices in ascending order: the key of "the same triangle"
std::array<int, 3> Sorted(const Eigen::Vector3i& t) {
  std::array<int, 3> s = {t[0], t[1], t[2]};
  std::sort(s.begin(), s.end());
  return s;
}

uint64_t EdgeKey(int a, int b) {
  if (a > b) std::swap(a, b);
  return (static_cast<uint64_t>(a) << 32) | static_cast<uint32_t>(b);
}

// drops every triangle on an edge that more than two triangles share: which
// of them is the wall is not decidable locally; the holes left are filled
int DropNonManifold(Mesh& mesh) {
  std::unordered_map<uint64_t, int> uses;
  uses.reserve(mesh.triangles.size() * 3);
  for (const auto& t : mesh.triangles)
    for (int k = 0; k < 3; ++k) ++uses[EdgeKey(t[k], t[(k + 1) % 3])];
  const size_t before = mesh.triangles.size();
  std::erase_if(mesh.triangles, [&](const Eigen::Vector3i& t) {
    for (int k = 0; k < 3; ++k)
      if (uses[EdgeKey(t[k], t[(k + 1) % 3])] > 2) return true;
    return false;
  });
  return static_cast<int>(before - mesh.triangles.size());
}

}  // namespace

IntakeReport RepairMesh(Mesh& mesh, double centerline_mm, const IntakeConfig& config, const std::string& path) {
  IntakeReport r;
  r.input_vertices = static_cast<int>(mesh.vertices_mm.size());
  r.input_triangles = static_cast<int>(mesh.triangles.size());

  const std::vector<int> remap = Weld(mesh, config.weld_tolerance_mm);
  r.welded_vertices = r.input_vertices - static_cast<int>(mesh.vertices_mm.size());
  for (auto& t : mesh.triangles) t = Eigen::Vector3i(remap[t[0]], remap[t[1]], remap[t[2]]);

  size_t n = mesh.triangles.size();
  std::erase_if(mesh.triangles, [&](const Eigen::Vector3i& t) { return Degenerate(mesh, t); });
  r.degenerate_dropped = static_cast<int>(n - mesh.triangles.size());

  struct KeyHash {
    size_t operator()(const std::array<int, 3>& s) const {
      return static_cast<size_t>(s[0]) * 1000003u ^ static_cast<size_t>(s[1]) * 10007u ^ static_cast<size_t>(s[2]);
    }
  };
  std::unordered_map<std::array<int, 3>, int, KeyHash> seen;
  seen.reserve(mesh.triangles.size());
  n = mesh.triangles.size();
  std::erase_if(mesh.triangles, [&](const Eigen::Vector3i& t) { return !seen.emplace(Sorted(t), 0).second; });
  r.duplicate_dropped = static_cast<int>(n - mesh.triangles.size());
  r.non_manifold_dropped = DropNonManifold(mesh);
  if (mesh.triangles.size() < 4)
    throw Error("colon mesh " + path + ": fewer than 4 usable triangles after welding and dropping degenerate ones " +
                "(a colon wall must be a surface mesh)");

  // clamped: a long centreline times a large density must not wrap an int
  const int target = static_cast<int>(
      std::min<double>(std::lround(config.max_triangles_per_mm * centerline_mm), std::numeric_limits<int>::max()));
  internal::RepairSurface(mesh, config.max_hole_diameter_mm, target, path, &r);
  r.vertices = static_cast<int>(mesh.vertices_mm.size());
  r.triangles = static_cast<int>(mesh.triangles.size());
  return r;
}

}  // namespace colonsim::geometry
