#include "insufflate_gaps.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <utility>
#include <vector>

#include "colonsim/geometry/surface_index.h"

namespace colonsim::geometry::internal {
namespace {

constexpr double kClearanceVoxelMm = 3.0;  // NearestWithin asks once per voxel this size ...
constexpr double kClearanceNormalCos = 0.9;  // ... and per wall direction (normals within 25 degrees)

// whether segment pq passes through triangle abc
bool SegmentCrosses(const Vec3& p, const Vec3& q, const Vec3& a, const Vec3& b, const Vec3& c) {
  return RayHitsTriangle(p, q - p, a, b, c, false);
}

// whether triangles f and g (sharing no corner) at positions `pos` cross: an
// edge of one passes through the other
bool TrianglesCross(const std::vector<Vec3>& pos, const Eigen::Vector3i& f, const Eigen::Vector3i& g) {
  for (int e = 0; e < 3; ++e) {
    if (SegmentCrosses(pos[f[e]], pos[f[(e + 1) % 3]], pos[g[0]], pos[g[1]], pos[g[2]])) return true;
    if (SegmentCrosses(pos[g[e]], pos[g[(e + 1) % 3]], pos[f[0]], pos[f[1]], pos[f[2]])) return true;
  }
  return false;
}

Eigen::AlignedBox3d BoxOf(const std::vector<Vec3>& pos) {
  Eigen::AlignedBox3d box;
  for (const auto& p : pos) box.extend(p);
  return box;
}

// per cell, the range of the arcs of its items
void CellArcRanges(const Grid& g, const std::vector<double>& item_arc, std::vector<double>* lo,
                   std::vector<double>* hi) {
  lo->assign(g.cells(), kInf);
  hi->assign(g.cells(), -kInf);
  for (int c = 0; c < g.cells(); ++c)
    for (const int* t = g.begin(c); t != g.end(c); ++t) {
      (*lo)[c] = std::min((*lo)[c], item_arc[*t]);
      (*hi)[c] = std::max((*hi)[c], item_arc[*t]);
    }
}

// the vertices with radius > 0, each with the key of the voxel
// (kClearanceVoxelMm) it lies in, sorted by it
std::vector<std::pair<int64_t, int>> VoxelOrder(const std::vector<Vec3>& pos, const std::vector<double>& radius) {
  std::vector<std::pair<int64_t, int>> by_voxel;
  for (int v = 0; v < static_cast<int>(pos.size()); ++v) {
    if (radius[v] <= 0) continue;
    const Eigen::Vector3i q = (pos[v] / kClearanceVoxelMm).array().floor().cast<int>();
    const int64_t key = ((int64_t{q[0]} & 0x1fffff) << 42) | ((int64_t{q[1]} & 0x1fffff) << 21) | (q[2] & 0x1fffff);
    by_voxel.push_back({key, v});
  }
  std::sort(by_voxel.begin(), by_voxel.end());
  return by_voxel;
}

// one-ring neighbours (CSR) and the mean edge length of s's triangles
void BuildRings(Surface* s) {
  const int nv = static_cast<int>(s->rest.size());
  std::vector<std::vector<int>> ring(nv);
  double edge_sum = 0;
  long edges = 0;
  for (const auto& f : *s->triangles)
    for (int k = 0; k < 3; ++k) {
      ring[f[k]].push_back(f[(k + 1) % 3]);
      ring[f[(k + 1) % 3]].push_back(f[k]);
      edge_sum += (s->rest[f[k]] - s->rest[f[(k + 1) % 3]]).norm();
      ++edges;
    }
  s->mean_edge_mm = std::max(1e-3, edge_sum / std::max(1L, edges));
  s->ring_start.assign(nv + 1, 0);
  for (int v = 0; v < nv; ++v) {
    std::sort(ring[v].begin(), ring[v].end());
    ring[v].erase(std::unique(ring[v].begin(), ring[v].end()), ring[v].end());
    s->ring_start[v + 1] = s->ring_start[v] + static_cast<int>(ring[v].size());
  }
  s->ring.reserve(s->ring_start[nv]);
  for (int v = 0; v < nv; ++v) s->ring.insert(s->ring.end(), ring[v].begin(), ring[v].end());
}

}  // namespace

Surface BuildSurface(const ColonModel& model) {
  const Mesh& mesh = model.mesh;
  const int nv = static_cast<int>(mesh.vertices_mm.size());
  Surface s;
  s.triangles = &mesh.triangles;
  s.rest.resize(nv);
  s.arc.resize(nv);
  for (int v = 0; v < nv; ++v) {
    s.rest[v] = mesh.vertices_mm[v].cast<double>();
    s.arc[v] = model.vertex_arc_mm[v];
  }
  s.tri_arc.resize(mesh.triangles.size());
  for (size_t t = 0; t < mesh.triangles.size(); ++t) {
    double a[3];
    for (int k = 0; k < 3; ++k) a[k] = s.arc[mesh.triangles[t][k]];
    std::sort(a, a + 3);
    s.tri_arc[t] = a[1];
  }
  BuildRings(&s);
  return s;
}

// unit area-weighted vertex normals and unit face normals, outward
void Normals(const Surface& s, const std::vector<Vec3>& pos, std::vector<Vec3>* vn, std::vector<Vec3>* fn) {
  const auto& tris = *s.triangles;
  vn->assign(pos.size(), Vec3::Zero());
  fn->resize(tris.size());
  for (size_t t = 0; t < tris.size(); ++t) {
    const auto& f = tris[t];
    const Vec3 n = s.normal_sign * (pos[f[1]] - pos[f[0]]).cross(pos[f[2]] - pos[f[0]]);
    for (int k = 0; k < 3; ++k) (*vn)[f[k]] += n;
    const double len = n.norm();
    (*fn)[t] = len > 0 ? Vec3(n / len) : Vec3::Zero();
  }
  for (auto& n : *vn) {
    const double len = n.norm();
    if (len > 0) n /= len;
  }
}

// closest point of triangle abc to p (Ericson, Real-Time Collision Detection 5.1.5)
Vec3 ClosestOnTriangle(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c) {
  const Vec3 ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) return a;
  const Vec3 bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) return b;
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return a + d1 / (d1 - d3) * ab;
  const Vec3 cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) return c;
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return a + d2 / (d2 - d6) * ac;
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && d4 - d3 >= 0 && d5 - d6 >= 0) return b + (d4 - d3) / ((d4 - d3) + (d5 - d6)) * (c - b);
  const double denom = 1.0 / (va + vb + vc);
  return a + ab * (vb * denom) + ac * (vc * denom);
}

Grid::Grid(const Eigen::AlignedBox3d& box, double cell_mm, double max_query_mm) {
  lo_ = box.min();
  cell_ = cell_mm;
  // keep the cell count bounded whatever the box
  for (;;) {
    for (int a = 0; a < 3; ++a)
      dims_[a] = std::max(1, static_cast<int>(std::ceil(box.sizes()[a] / cell_)) + 1);
    if (static_cast<double>(dims_[0]) * dims_[1] * dims_[2] <= 4e6) break;
    cell_ *= 1.5;
  }
  Reach(max_query_mm);
}

void Grid::Reach(double radius_mm) const {
  const int reach = static_cast<int>(std::ceil(radius_mm / cell_)) + 1;
  if (reach <= reach_) return;
  reach_ = reach;
  offsets_.clear();
  for (int i = -reach; i <= reach; ++i)
    for (int j = -reach; j <= reach; ++j)
      for (int k = -reach; k <= reach; ++k) {
        auto gap = [](int d) { return std::max(0, std::abs(d) - 1); };
        const double lb = cell_ * std::sqrt(static_cast<double>(gap(i) * gap(i) + gap(j) * gap(j) + gap(k) * gap(k)));
        offsets_.push_back({lb, Eigen::Vector3i(i, j, k)});
      }
  std::sort(offsets_.begin(), offsets_.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
}

template <class BoxOf>
void Grid::Build(int items, BoxOf&& box_of) {
  const size_t cells = static_cast<size_t>(dims_[0]) * dims_[1] * dims_[2];
  start_.assign(cells + 1, 0);
  slack_.assign(cells, 0.0);
  max_slack_ = 0;
  std::vector<std::pair<int, int>> pairs;  // (cell, item)
  pairs.reserve(items);
  for (int t = 0; t < items; ++t) {
    const Eigen::AlignedBox3d b = box_of(t);
    if (b.sizes().maxCoeff() <= 0.5 * cell_) {
      const int c = CellIndex(b.center());
      slack_[c] = std::max(slack_[c], 0.5 * b.sizes().norm());
      max_slack_ = std::max(max_slack_, slack_[c]);
      pairs.push_back({c, t});
      continue;
    }
    const Eigen::Vector3i a = CellOf(b.min()), z = CellOf(b.max());
    for (int i = a[0]; i <= z[0]; ++i)
      for (int j = a[1]; j <= z[1]; ++j)
        for (int k = a[2]; k <= z[2]; ++k) pairs.push_back({Index(i, j, k), t});
  }
  occupied_.assign(cells / 64 + 1, 0);
  for (const auto& [c, t] : pairs) {
    ++start_[c + 1];
    occupied_[c >> 6] |= uint64_t{1} << (c & 63);
  }
  for (size_t c = 1; c < start_.size(); ++c) start_[c] += start_[c - 1];
  items_.resize(pairs.size());
  std::vector<int> fill(start_.begin(), start_.end() - 1);
  for (const auto& [c, t] : pairs) items_[fill[c]++] = t;
}

void Grid::Mark(const Eigen::AlignedBox3d& box, std::vector<char>* flags) const {
  const Eigen::Vector3i a = CellOf(box.min()), z = CellOf(box.max());
  for (int k = a[2]; k <= z[2]; ++k)
    for (int j = a[1]; j <= z[1]; ++j)
      for (int i = a[0]; i <= z[0]; ++i) (*flags)[Index(i, j, k)] = 1;
}

template <class Keep, class Items>
void Grid::Visit(const Vec3& p, double* bound, Keep&& keep, Items&& items) const {
  const double span = *bound + max_slack_;
  const bool small = span <= 1.5 * cell_;
  if (!small) Reach(span);
  // squared distance from p to the slabs of the cells along each axis,
  // for the cell coordinates within the reach of p's cell
  const Eigen::Vector3i c = CellOf(p);
  const int reach = small ? 2 : reach_;
  double* slab[3];
  for (int a = 0; a < 3; ++a) {
    slab_[a].resize(2 * reach + 1);
    slab[a] = slab_[a].data() + reach;
    for (int d = -reach; d <= reach; ++d) {
      const double lo = lo_[a] + (c[a] + d) * cell_, hi = lo + cell_;
      const double e = p[a] < lo ? lo - p[a] : (p[a] > hi ? p[a] - hi : 0.0);
      slab[a][d] = e * e;
    }
  }
  // one cell and its item range, if its items may lie within *bound
  auto visit_cell = [&](int di, int dj, int dk) {
    const int i = c[0] + di, j = c[1] + dj, k = c[2] + dk;
    if (static_cast<unsigned>(i) >= static_cast<unsigned>(dims_[0]) ||
        static_cast<unsigned>(j) >= static_cast<unsigned>(dims_[1]) ||
        static_cast<unsigned>(k) >= static_cast<unsigned>(dims_[2]))
      return;
    const int cell = Index(i, j, k);
    if (!(occupied_[cell >> 6] >> (cell & 63) & 1)) return;
    const double within = *bound + slack_[cell];
    if (slab[0][di] + slab[1][dj] + slab[2][dk] >= within * within) return;
    const Vec3 centre = lo_ + cell_ * (Eigen::Vector3d(i, j, k).array() + 0.5).matrix();
    if (!keep(cell, centre, 0.5 * cell_ + slack_[cell])) return;
    items(start_[cell], start_[cell + 1], bound);
  };
  if (small) {
    // a small ball: the cube of cells around it, in memory order
    const Eigen::Vector3i a = CellOf(p.array() - span) - c, z = CellOf(p.array() + span) - c;
    for (int dk = a[2]; dk <= z[2]; ++dk)
      for (int dj = a[1]; dj <= z[1]; ++dj)
        for (int di = a[0]; di <= z[0]; ++di) visit_cell(di, dj, dk);
    return;
  }
  for (const auto& [lb, d] : offsets_) {
    if (lb - max_slack_ >= *bound) break;
    visit_cell(d[0], d[1], d[2]);
  }
}

template <class Found>
void WallGaps::Scan(int v, double* bound, Found&& found) const {
  const auto& tris = *s_.triangles;
  const double sv = s_.arc[v];
  const Vec3& p = pos_[v];
  const Eigen::Vector3f pf = p.cast<float>();
  const Vec3& nv = vn_[v];
  grid_.Visit(
      p, bound,
      [&](int c, const Vec3& centre, double half) {
        // some item of another part, and some point of the items' box in
        // front of v's wall
        if (lo_[c] >= sv - na_ && hi_[c] <= sv + na_) return false;
        return nv.dot(centre - p) + half * nv.cwiseAbs().sum() > 0;
      },
      [&](int first, int end, double* b) {
        for (int e = first; e < end; ++e) {
          const Entry& en = entries_[e];
          if (std::abs(en.arc - sv) <= na_) continue;
          // v outside t: its signed distance from t's plane is the facing
          // component of the direction from t to v wherever the foot is
          const double side = en.normal.dot(pf) - en.offset;
          if (side < 0 || side >= *b) continue;
          // the distance is at least |centroid - p| - extent, and facing
          // needs side >= cos * distance
          const float centre2 = (en.centroid - pf).squaredNorm();
          const double far = std::min(*b, side / cos_) + en.extent;
          if (centre2 >= far * far) continue;
          const auto& f = tris[en.tri];
          if (f[0] == v || f[1] == v || f[2] == v) continue;
          if (std::max({nv.dot(pos_[f[0]] - p), nv.dot(pos_[f[1]] - p), nv.dot(pos_[f[2]] - p)}) < 0) continue;
          const Vec3 d = ClosestOnTriangle(p, pos_[f[0]], pos_[f[1]], pos_[f[2]]) - p;
          const double dist = d.norm();
          if (dist >= *b) continue;
          if (dist > 1e-9 && (nv.dot(d) < cos_ * dist || -fn_[en.tri].dot(d) < cos_ * dist)) continue;
          found(en.tri, dist, b);
        }
      });
}

WallGaps::WallGaps(const Surface& s, const std::vector<Vec3>& pos, double cell_mm, double max_query_mm,
                   const InsufflationConfig& cfg)
    : s_(s), pos_(pos), na_(cfg.neighbour_arc_mm), cos_(cfg.facing_min_cos),
      grid_(BoxOf(pos), cell_mm, max_query_mm) {
  Normals(s, pos, &vn_, &fn_);
  const auto& tris = *s.triangles;
  grid_.Build(static_cast<int>(tris.size()), [&](int t) {
    Eigen::AlignedBox3d b;
    for (int k = 0; k < 3; ++k) b.extend(pos[tris[t][k]]);
    return b;
  });
  CellArcRanges(grid_, s.tri_arc, &lo_, &hi_);
  // what the first tests need, in the grid's order: one read per entry
  entries_.resize(grid_.entries());
  for (int e = 0; e < grid_.entries(); ++e) {
    const int t = grid_.item(e);
    const auto& f = tris[t];
    const Vec3 c = (pos[f[0]] + pos[f[1]] + pos[f[2]]) / 3;
    double extent = 0;
    for (int k = 0; k < 3; ++k) extent = std::max(extent, (pos[f[k]] - c).norm());
    entries_[e] = {c.cast<float>(), fn_[t].cast<float>(), static_cast<float>(s.tri_arc[t]),
                   static_cast<float>(fn_[t].dot(pos[f[0]])), static_cast<float>(extent) + 1e-3f, t};
  }
}

std::pair<double, int> WallGaps::Nearest(int v, double radius) const {
  double bound = radius;
  int foot = -1;
  Scan(v, &bound, [&](int t, double dist, double* b) {
    *b = dist;
    foot = t;
  });
  return {bound, foot};
}

void WallGaps::ForEachFacing(int v, double radius, const std::function<void(int t, double distance)>& found) const {
  Scan(v, &radius, [&](int t, double dist, double*) { found(t, dist); });
}

double WallGaps::MinGap(double first, double cap) const {
  for (double radius = std::min(first, cap);; radius = std::min(2 * radius, cap)) {
    double best = radius;
    for (int v = 0; v < static_cast<int>(pos_.size()); ++v) best = std::min(best, Nearest(v, best).first);
    if (best < radius || radius >= cap) return best;
  }
}

template <class Crossing>
void WallGaps::ForEachCrossing(int t, Crossing&& crossing) const {
  const auto& tris = *s_.triangles;
  const Eigen::Vector3i& f = tris[t];
  const Vec3 c = (pos_[f[0]] + pos_[f[1]] + pos_[f[2]]) / 3;
  double extent = 0;
  for (int k = 0; k < 3; ++k) extent = std::max(extent, (pos_[f[k]] - c).norm());
  const Eigen::Vector3f cf = c.cast<float>();
  const double offset = fn_[t].dot(pos_[f[0]]);
  grid_.Visit(
      c, &extent, [](int, const Vec3&, double) { return true; },
      [&](int first, int end, double*) {
        for (int e = first; e < end; ++e) {
          const Entry& en = entries_[e];
          const float reach = static_cast<float>(extent) + en.extent;
          if (en.tri == t || (en.centroid - cf).squaredNorm() > reach * reach) continue;
          const Eigen::Vector3i& g = tris[en.tri];
          bool shared = false;
          for (int i = 0; i < 3; ++i) shared |= g[i] == f[0] || g[i] == f[1] || g[i] == f[2];
          if (shared) continue;
          // all corners of one on one side of the other's plane: apart
          double lo = kInf, hi = -kInf;
          for (int i = 0; i < 3; ++i) {
            const double side = fn_[t].dot(pos_[g[i]]) - offset;
            lo = std::min(lo, side);
            hi = std::max(hi, side);
          }
          if (lo > 0 || hi < 0) continue;
          lo = kInf, hi = -kInf;
          for (int i = 0; i < 3; ++i) {
            const double side = fn_[en.tri].dot(pos_[f[i]] - pos_[g[0]]);
            lo = std::min(lo, side);
            hi = std::max(hi, side);
          }
          if (lo > 0 || hi < 0) continue;
          if (TrianglesCross(pos_, f, g)) crossing(en.tri);
        }
      });
}

std::vector<double> WallGaps::NearestWithin(const std::vector<double>& radius) const {
  std::vector<double> nearest(pos_.size(), kInf);
  const std::vector<std::pair<int64_t, int>> by_voxel = VoxelOrder(pos_, radius);
  std::vector<int> reps, members;  // of one voxel
  std::vector<double> rep_radius;
  std::vector<char> found;
  for (size_t a = 0; a < by_voxel.size();) {
    size_t b = a;
    while (b < by_voxel.size() && by_voxel[b].first == by_voxel[a].first) ++b;
    reps.clear();
    rep_radius.clear();
    members.assign(b - a, -1);  // index into reps
    for (size_t i = a; i < b; ++i) {
      const int v = by_voxel[i].second;
      for (size_t r = 0; r < reps.size() && members[i - a] < 0; ++r)
        if (vn_[v].dot(vn_[reps[r]]) >= kClearanceNormalCos) members[i - a] = static_cast<int>(r);
      if (members[i - a] < 0) {
        members[i - a] = static_cast<int>(reps.size());
        reps.push_back(v);
        rep_radius.push_back(0);
      }
      const int r = members[i - a];
      rep_radius[r] = std::max(rep_radius[r], radius[v] + (pos_[v] - pos_[reps[r]]).norm());
    }
    found.assign(reps.size(), 0);
    for (size_t r = 0; r < reps.size(); ++r) {
      const double within = rep_radius[r];
      rep_radius[r] = Nearest(reps[r], within).first;
      found[r] = rep_radius[r] < within;
    }
    for (size_t i = a; i < b; ++i) {
      const int v = by_voxel[i].second, r = members[i - a];
      // nothing near the representative: nothing within radius[v] of v
      // either; else v's own search ends soon, near what it found
      if (!found[r]) continue;
      nearest[v] = v == reps[r] ? rep_radius[r] : Nearest(v, radius[v]).first;
    }
    a = b;
  }
  return nearest;
}

void WallGaps::NearMoved(const std::vector<Vec3>& last, double moved_mm, double margin,
                         std::vector<char>* near) const {
  std::vector<char> dirty(grid_.cells(), 0);
  for (const auto& f : *s_.triangles) {
    auto moved = [&](int w) { return (pos_[w] - last[w]).squaredNorm() > moved_mm * moved_mm; };
    if (!moved(f[0]) && !moved(f[1]) && !moved(f[2])) continue;
    Eigen::AlignedBox3d box;
    for (int c = 0; c < 3; ++c) box.extend(pos_[f[c]]);
    grid_.Mark(Eigen::AlignedBox3d(box.min().array() - margin, box.max().array() + margin), &dirty);
  }
  for (size_t v = 0; v < pos_.size(); ++v) (*near)[v] = dirty[grid_.CellIndex(pos_[v])];
}

std::vector<std::pair<int, int>> WallGaps::NewCrossings(const std::vector<char>& check) const {
  const auto& tris = *s_.triangles;
  const std::vector<Vec3>& rest = s_.rest;
  std::vector<std::pair<int, int>> crossings;
  for (int t = 0; t < static_cast<int>(tris.size()); ++t) {
    const auto& f = tris[t];
    if (!check[f[0]] && !check[f[1]] && !check[f[2]]) continue;
    if (pos_[f[0]] == rest[f[0]] && pos_[f[1]] == rest[f[1]] && pos_[f[2]] == rest[f[2]]) continue;
    ForEachCrossing(t, [&](int u) {
      if (!TrianglesCross(rest, f, tris[u])) crossings.push_back({std::min(t, u), std::max(t, u)});
    });
  }
  std::sort(crossings.begin(), crossings.end());
  crossings.erase(std::unique(crossings.begin(), crossings.end()), crossings.end());
  return crossings;
}

}  // namespace colonsim::geometry::internal
