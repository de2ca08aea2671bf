#include "colonsim/geometry/insufflate.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <limits>
#include <queue>
#include <string>
#include <utility>
#include <vector>

#include "colonsim/common/error.h"
#include "colonsim/geometry/surface_index.h"

// How it works. Each vertex is moved within the normal plane of the axis (the
// centreline smoothed over axis_smoothing_mm) through it: its offset across
// the axis is scaled by k >= 1, its offset along the axis is kept (so the end
// caps stay). The growth it wants is (k_target - 1) r, with k_target = target
// / (median wall radius within +-smoothing_mm along the centreline), averaged
// over the same window, so that a fold (a ring of smaller r) keeps its
// relative depth. Limits hold it back:
// - neighbouring loops: with d the distance from v to the nearest wall of
//   another part (more than neighbour_arc_mm away along the centreline) that
//   faces it (each outside the other's wall), v grows at most (d - min_gap) / 2;
//   two walls inflating towards each other then keep min_gap between them.
// - tight bends: on the inside of a bend of the axis the wall stays within
//   bend_reach of the radius of curvature, so normal planes do not cross in it.
// - seams: a triangle whose corners lie more than neighbour_arc_mm apart along
//   the axis joins two parts' walls (they touch there) and does not move.
// - slope: a held-back vertex holds the wall around it back by at most
//   max_dent_slope mm of growth per mm along the surface (a multi-source
//   Dijkstra), so held-back places become smooth dents rather than spikes.
// The factor is then smoothed over the surface (Jacobi, re-clamped each time).
// The clearance bound is an estimate vertex by vertex, so the result is checked:
// another part's wall facing a vertex must stay min_gap away from it (or, if it
// was closer at rest, come no closer), no two triangles may cross that did not
// cross at rest, and no triangle may turn over. Where one fails, the growth of
// the vertices involved is cut and it is all redone, up to max_repair_passes
// times; after the first pass only near what moved.

namespace colonsim::geometry {
namespace {

using Vec3 = Eigen::Vector3d;
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kGapCapMm = 50.0;   // loop gaps are measured up to this distance
constexpr double kMovedMm = 1e-4;    // a repair pass re-checks where vertices moved more than this
constexpr double kGapSlackMm = 1e-3;  // a gap counts as kept within this
constexpr double kCut = 0.5;         // a repair keeps at most this share of a vertex's growth
constexpr double kClearanceVoxelMm = 3.0;  // the clearance is asked once per voxel this size ...
constexpr double kClearanceNormalCos = 0.9;  // ... and per wall direction (normals within 25 degrees)
constexpr int kAxisWindow = 30;  // segments (mm of arc) searched around a vertex's arc on the smoothed axis
// grid cells: for the clearance search, in mean edges and at least (mm) ...
constexpr double kCellEdges = 5, kCellMinMm = 6;
// ... and for the checks within min_gap
constexpr double kCheckEdges = 3, kCheckMinMm = 4;

double Percentile(std::vector<float> r, double q) {
  if (r.empty()) return 0.0;
  const size_t k = std::min(r.size() - 1, static_cast<size_t>(q * (r.size() - 1)));
  std::nth_element(r.begin(), r.begin() + k, r.end());
  return r[k];
}

// A uniform grid of cells over a box holding items by their bounding boxes
// (one array, offsets per cell); visits of the cells near a point, nearest
// first.
class Grid {
 public:
  Grid(const Eigen::AlignedBox3d& box, double cell_mm, double max_query_mm) {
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

  // orders the cell offsets within `radius_mm` by the least distance from a
  // point in the centre cell to a point in the offset cell
  void Reach(double radius_mm) const {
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

  // items by their boxes: an item up to half a cell wide goes into the cell
  // of its box's centre (the cell's slack is how far such items reach out
  // of it), a larger one into every cell its box overlaps
  template <class BoxOf>
  void Build(int items, BoxOf&& box_of) {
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

  int cells() const { return static_cast<int>(start_.size()) - 1; }
  int entries() const { return static_cast<int>(items_.size()); }
  int CellIndex(const Vec3& p) const {
    const Eigen::Vector3i c = CellOf(p);
    return Index(c[0], c[1], c[2]);
  }
  // sets (*flags)[cell] for the cells the box overlaps
  void Mark(const Eigen::AlignedBox3d& box, std::vector<char>* flags) const {
    const Eigen::Vector3i a = CellOf(box.min()), z = CellOf(box.max());
    for (int k = a[2]; k <= z[2]; ++k)
      for (int j = a[1]; j <= z[1]; ++j)
        for (int i = a[0]; i <= z[0]; ++i) (*flags)[Index(i, j, k)] = 1;
  }
  int item(int entry) const { return items_[entry]; }
  double cell_mm() const { return cell_; }
  const int* begin(int cell) const { return items_.data() + start_[cell]; }
  const int* end(int cell) const { return items_.data() + start_[cell + 1]; }

  // visits the cells whose items may lie within *bound of p, nearest first,
  // for which keep(cell, centre, half-width of the box its items lie in)
  // holds, calling items(first entry, end entry, bound) for each (item(entry)
  // is the item); it may lower *bound
  template <class Keep, class Items>
  void Visit(const Vec3& p, double* bound, Keep&& keep, Items&& items) const {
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

 private:
  Eigen::Vector3i CellOf(const Vec3& p) const {
    Eigen::Vector3i c;
    for (int a = 0; a < 3; ++a)
      c[a] = std::clamp(static_cast<int>(std::floor((p[a] - lo_[a]) / cell_)), 0, dims_[a] - 1);
    return c;
  }
  int Index(int i, int j, int k) const { return (k * dims_[1] + j) * dims_[0] + i; }

  Vec3 lo_;
  double cell_ = 1;
  int dims_[3] = {1, 1, 1};
  std::vector<int> start_, items_;
  std::vector<uint64_t> occupied_;  // a bit per cell: has items
  mutable std::vector<double> slab_[3];
  std::vector<double> slack_;
  double max_slack_ = 0;
  mutable int reach_ = -1;  // offsets_ covers this many cells around the centre one
  mutable std::vector<std::pair<double, Eigen::Vector3i>> offsets_;
};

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

// The surface and what stays fixed while it inflates.
struct Surface {
  const std::vector<Eigen::Vector3i>* triangles = nullptr;
  std::vector<Vec3> rest;             // rest positions
  std::vector<double> arc;            // vertex arc (mm), from FinalizeColon
  std::vector<double> tri_arc;        // triangle arc: median of its vertices'
  std::vector<int> ring_start, ring;  // one-ring neighbours (CSR)
  double mean_edge_mm = 1;
  double normal_sign = 1;             // -1 if the triangles wind inwards
};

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

// The walls of the surface at positions `pos`, for the distance from a vertex
// to the nearest point of another part's wall facing it: a triangle more than
// neighbour_arc_mm away along the centreline (by the median of its corners'
// arcs), with the vertex outside it and it outside the vertex's wall (each
// one's outward normal within acos(facing_min_cos) of the direction to the
// other).
class WallGaps {
 public:
  WallGaps(const Surface& s, const std::vector<Vec3>& pos, double cell_mm, double max_query_mm,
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

  // distance from vertex v to the nearest other part's wall facing it
  // (capped at `radius`) and its triangle (-1: none)
  std::pair<double, int> Nearest(int v, double radius) const {
    double bound = radius;
    int foot = -1;
    Scan(v, &bound, [&](int t, double dist, double* b) {
      *b = dist;
      foot = t;
    });
    return {bound, foot};
  }

  // calls found(t, distance) for every triangle of another part facing
  // vertex v within `radius`
  template <class Found>
  void ForEachFacing(int v, double radius, Found&& found) const {
    Scan(v, &radius, [&](int t, double dist, double*) { found(t, dist); });
  }

  // the nearest approach over all vertices, capped at `cap`: searched within
  // `first` of every vertex, then within twice that, and so on, and within
  // the nearest found so far
  double MinGap(double first, double cap) const {
    for (double radius = std::min(first, cap);; radius = std::min(2 * radius, cap)) {
      double best = radius;
      for (int v = 0; v < static_cast<int>(pos_.size()); ++v) best = std::min(best, Nearest(v, best).first);
      if (best < radius || radius >= cap) return best;
    }
  }

  // calls crossing(u) for the triangles u that cross triangle t and share no
  // corner with it (some more than once)
  template <class Crossing>
  void ForEachCrossing(int t, Crossing&& crossing) const {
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

  const std::vector<Vec3>& face_normals() const { return fn_; }
  const Grid& grid() const { return grid_; }

 private:
  // calls found(t, distance, bound) for the triangles of another part (more
  // than neighbour_arc_mm away along the centreline) facing v within *bound,
  // nearest cells first; found may lower *bound
  template <class Found>
  void Scan(int v, double* bound, Found&& found) const {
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

  const Surface& s_;
  const std::vector<Vec3>& pos_;
  double na_, cos_;
  Grid grid_;
  std::vector<Vec3> vn_, fn_;
  std::vector<double> lo_, hi_;
  struct Entry {
    Eigen::Vector3f centroid, normal;
    float arc, offset;  // offset: normal . (a corner)
    float extent;       // largest distance of a corner from the centroid (rounded up)
    int tri;
  };
  std::vector<Entry> entries_;
};

// the centreline smoothed by a Gaussian of `sigma_mm` over its arc, sampled
// every 1 mm of the centreline's arc (point i belongs to arc i); near the ends
// the window shrinks symmetrically, so the ends stay where they are
Centerline SmoothAxis(const Centerline& cl, double sigma_mm) {
  const double length = cl.length_mm();
  const int n = std::max(2, static_cast<int>(std::ceil(length)) + 1);
  std::vector<Vec3> raw(n), smooth(n);
  for (int i = 0; i < n; ++i) raw[i] = cl.PointAt(std::min<double>(i, length));
  const int reach = static_cast<int>(std::ceil(3 * sigma_mm));
  for (int i = 0; i < n; ++i) {
    const int h = std::min({reach, i, n - 1 - i});
    Vec3 sum = Vec3::Zero();
    double weight = 0;
    for (int j = -h; j <= h; ++j) {
      const double w = sigma_mm > 0 ? std::exp(-0.5 * j * j / (sigma_mm * sigma_mm)) : (j == 0);
      sum += w * raw[i + j];
      weight += w;
    }
    smooth[i] = sum / weight;
  }
  return Centerline(std::move(smooth));
}

enum Limit : unsigned char { kFree = 0, kClearance = 1, kBend = 2, kSeam = 3, kRepair = 4 };

// the largest growth each vertex may have so that no held-back vertex w is
// exceeded by more than slope * (path length from w): a multi-source Dijkstra
// over the edges; `source` names the limit each value came from
void SlopeEnvelope(const Surface& s, double slope, std::vector<double>* limit, std::vector<Limit>* source) {
  using Item = std::pair<double, int>;
  std::priority_queue<Item, std::vector<Item>, std::greater<Item>> queue;
  for (size_t v = 0; v < limit->size(); ++v)
    if (std::isfinite((*limit)[v])) queue.push({(*limit)[v], static_cast<int>(v)});
  while (!queue.empty()) {
    const auto [value, v] = queue.top();
    queue.pop();
    if (value > (*limit)[v]) continue;
    for (int e = s.ring_start[v]; e < s.ring_start[v + 1]; ++e) {
      const int w = s.ring[e];
      const double candidate = value + slope * (s.rest[w] - s.rest[v]).norm();
      if (candidate < (*limit)[w]) {
        (*limit)[w] = candidate;
        (*source)[w] = (*source)[v];
        queue.push({candidate, w});
      }
    }
  }
}

void CheckConfig(const InsufflationConfig& c) {
  auto require = [](bool ok, const std::string& what) {
    if (!ok) throw Error("insufflation config: " + what);
  };
  require(c.inflated_median_mm > 0, "inflated_median_mm must be > 0");
  require(c.target_radius_mm > 0, "target_radius_mm must be > 0");
  require(c.min_gap_mm >= 0, "min_gap_mm must be >= 0");
  require(c.neighbour_arc_mm > 0, "neighbour_arc_mm must be > 0");
  require(c.facing_min_cos > 0 && c.facing_min_cos <= 1, "facing_min_cos must be in (0, 1]");
  require(c.smoothing_mm >= 0, "smoothing_mm must be >= 0");
  require(c.max_dent_slope > 0, "max_dent_slope must be > 0");
  require(c.surface_smoothing_mm >= 0, "surface_smoothing_mm must be >= 0");
  require(c.max_factor >= 1, "max_factor must be >= 1");
  require(c.bend_window_mm > 0, "bend_window_mm must be > 0");
  require(c.bend_reach > 0 && c.bend_reach <= 1, "bend_reach must be in (0, 1]");
  require(c.max_repair_passes >= 0, "max_repair_passes must be >= 0");
}

}  // namespace

RadiusStats MeasureRadii(const ColonModel& model) {
  return {Percentile(model.vertex_radius_mm, 0.1), Percentile(model.vertex_radius_mm, 0.5),
          Percentile(model.vertex_radius_mm, 0.9)};
}

InsufflationReport Insufflate(ColonModel& model, const InsufflationConfig& cfg) {
  const auto t0 = std::chrono::steady_clock::now();
  CheckConfig(cfg);
  auto& mesh = model.mesh;
  const int nv = static_cast<int>(mesh.vertices_mm.size());
  if (static_cast<int>(model.vertex_arc_mm.size()) != nv || static_cast<int>(model.vertex_radius_mm.size()) != nv)
    throw Error("insufflation of colon " + model.name + ": the model is not finalized (call FinalizeColon first)");
  InsufflationReport report;
  report.before = report.after = MeasureRadii(model);
  auto finish = [&] {
    report.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return report;
  };
  if (!cfg.enabled || nv == 0 || mesh.triangles.empty() || report.before.median_mm >= cfg.inflated_median_mm)
    return finish();
  const Centerline& cl = model.centerline;

  //------------------------------ the surface ------------------------------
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
  {
    std::vector<std::vector<int>> ring(nv);
    double edge_sum = 0;
    long edges = 0;
    for (const auto& f : mesh.triangles)
      for (int k = 0; k < 3; ++k) {
        ring[f[k]].push_back(f[(k + 1) % 3]);
        ring[f[(k + 1) % 3]].push_back(f[k]);
        edge_sum += (s.rest[f[k]] - s.rest[f[(k + 1) % 3]]).norm();
        ++edges;
      }
    s.mean_edge_mm = std::max(1e-3, edge_sum / std::max(1L, edges));
    s.ring_start.assign(nv + 1, 0);
    for (int v = 0; v < nv; ++v) {
      std::sort(ring[v].begin(), ring[v].end());
      ring[v].erase(std::unique(ring[v].begin(), ring[v].end()), ring[v].end());
      s.ring_start[v + 1] = s.ring_start[v] + static_cast<int>(ring[v].size());
    }
    s.ring.reserve(s.ring_start[nv]);
    for (int v = 0; v < nv; ++v) s.ring.insert(s.ring.end(), ring[v].begin(), ring[v].end());
  }

  // each vertex in the normal plane of the smoothed axis through it
  const Centerline axis = SmoothAxis(cl, cfg.axis_smoothing_mm);
  const int axis_segments = static_cast<int>(axis.points_mm().size()) - 1;
  std::vector<Vec3> across(nv);
  std::vector<double> radius(nv), axis_arc(nv);  // axis_arc: centreline arc of the axis point
  for (int v = 0; v < nv; ++v) {
    const int hint = std::clamp(static_cast<int>(s.arc[v]), 0, axis_segments - 1);
    const CenterlineProjection pr = axis.ProjectNear(s.rest[v], hint, kAxisWindow);
    const Vec3& a = axis.points_mm()[pr.segment];
    const double len = (axis.points_mm()[pr.segment + 1] - a).norm();
    axis_arc[v] = pr.segment + (len > 0 ? (pr.point_mm - a).norm() / len : 0.0);
    const Vec3 d = s.rest[v] - pr.point_mm;
    across[v] = d - d.dot(pr.tangent) * pr.tangent;
    radius[v] = across[v].norm();
  }
  // outward normals: if the triangles wind the other way, turn them
  {
    std::vector<Vec3> vn, fn;
    Normals(s, s.rest, &vn, &fn);
    double outward = 0;
    for (int v = 0; v < nv; ++v) outward += vn[v].dot(across[v]);
    if (outward < 0) s.normal_sign = -1;
  }
  std::vector<Vec3> vn_rest, fn_rest;
  Normals(s, s.rest, &vn_rest, &fn_rest);

  //----------------------- the factor along the centreline -----------------------
  const double step = ColonModel::kProfileStepMm;
  const int bins = std::max(1, static_cast<int>(std::ceil(cl.length_mm() / step)) + 1);
  std::vector<std::vector<float>> bin_radii(bins);
  auto bin_of = [&](double arc) { return std::clamp(static_cast<int>(std::lround(arc / step)), 0, bins - 1); };
  for (int v = 0; v < nv; ++v) bin_radii[bin_of(s.arc[v])].push_back(model.vertex_radius_mm[v]);
  const int half = static_cast<int>(std::lround(cfg.smoothing_mm / step));
  std::vector<double> k_raw(bins, 1.0);
  {
    std::vector<float> window;
    double last = 1.0;
    for (int b = 0; b < bins; ++b) {
      window.clear();
      for (int c = std::max(0, b - half); c <= std::min(bins - 1, b + half); ++c)
        window.insert(window.end(), bin_radii[c].begin(), bin_radii[c].end());
      if (window.empty()) {
        k_raw[b] = last;  // a gap in the mesh: carry on
        continue;
      }
      const double median = Percentile(window, 0.5);
      last = k_raw[b] = median > 0 ? std::clamp(cfg.target_radius_mm / median, 1.0, cfg.max_factor) : cfg.max_factor;
    }
  }
  std::vector<double> k_arc(bins);  // moving average of the same half-width
  for (int b = 0; b < bins; ++b) {
    double sum = 0;
    int n = 0;
    for (int c = std::max(0, b - half); c <= std::min(bins - 1, b + half); ++c, ++n) sum += k_raw[c];
    k_arc[b] = sum / n;
  }
  auto k_target_at = [&](double arc) {
    const double x = std::clamp(arc / step, 0.0, static_cast<double>(bins - 1));
    const int i = std::min(static_cast<int>(x), bins - 1), j = std::min(i + 1, bins - 1);
    return k_arc[i] + (x - i) * (k_arc[j] - k_arc[i]);
  };
  std::vector<double> want(nv);  // growth wanted (mm)
  for (int v = 0; v < nv; ++v) want[v] = (k_target_at(s.arc[v]) - 1.0) * radius[v];

  //------------------------------ the limits ------------------------------
  std::vector<double> limit(nv, kInf);
  std::vector<Limit> source(nv, kFree);
  // tight bends: curvature vectors of the axis (Menger: the circle through
  // the axis points +-w apart), towards the centre of curvature
  {
    const double w = cfg.bend_window_mm;
    const auto& ap = axis.points_mm();
    auto axis_at = [&](double arc) {
      const double x = std::clamp(arc, 0.0, static_cast<double>(axis_segments));
      const int i = std::min(static_cast<int>(x), axis_segments - 1);
      return Vec3(ap[i] + (x - i) * (ap[i + 1] - ap[i]));
    };
    std::vector<Vec3> curvature(bins, Vec3::Zero());
    for (int b = 0; b < bins; ++b) {
      const double arc = b * step;
      if (arc - w < 0 || arc + w > cl.length_mm()) continue;  // clamped chords are no bend
      const Vec3 a = axis_at(arc - w), m = axis_at(arc), c = axis_at(arc + w);
      const double ab = (m - a).norm(), bc = (c - m).norm(), ca = (c - a).norm();
      if (ab * bc * ca <= 0) continue;
      const double kappa = 2 * (m - a).cross(c - a).norm() / (ab * bc * ca);
      const Vec3 e = (c - a) / ca;
      Vec3 inward = 0.5 * (a + c) - m;  // from the axis towards the centre of curvature
      inward -= inward.dot(e) * e;
      if (inward.norm() > 0) curvature[b] = kappa * inward.normalized();
    }
    const int reach = static_cast<int>(std::ceil(w / step));
    for (int v = 0; v < nv; ++v) {
      if (radius[v] <= 0) continue;
      const Vec3 u = across[v] / radius[v];
      double inward = 0;  // largest u . kappa (1/mm) within +-w
      const int b0 = bin_of(axis_arc[v]);
      for (int b = std::max(0, b0 - reach); b <= std::min(bins - 1, b0 + reach); ++b)
        inward = std::max(inward, u.dot(curvature[b]));
      if (inward <= 0) continue;
      const double bend_limit = std::max(0.0, cfg.bend_reach / inward - radius[v]);
      if (bend_limit < limit[v]) {
        limit[v] = bend_limit;
        source[v] = kBend;
      }
    }
  }
  // seams: a triangle whose corners lie far apart along the axis joins two
  // parts' walls, with no one axis to inflate it about; its corners stay
  for (size_t t = 0; t < mesh.triangles.size(); ++t) {
    const auto& f = mesh.triangles[t];
    const double lo = std::min({axis_arc[f[0]], axis_arc[f[1]], axis_arc[f[2]]});
    const double hi = std::max({axis_arc[f[0]], axis_arc[f[1]], axis_arc[f[2]]});
    if (hi - lo <= cfg.neighbour_arc_mm) continue;
    for (int c = 0; c < 3; ++c) {
      limit[f[c]] = 0;
      source[f[c]] = kSeam;
    }
  }
  // neighbouring loops: the nearest facing wall of another part within the
  // distance at which it would start to hold v back
  const double cell_mm = std::clamp(kCellEdges * s.mean_edge_mm, kCellMinMm, 16.0);
  const double check_cell_mm = std::clamp(kCheckEdges * s.mean_edge_mm, kCheckMinMm, 16.0);
  {
    double max_query = 0;
    std::vector<double> query(nv);
    for (int v = 0; v < nv; ++v) {
      query[v] = want[v] > 0 ? cfg.min_gap_mm + 2 * std::min(want[v], limit[v]) : 0;
      max_query = std::max(max_query, query[v]);
    }
    const WallGaps walls(s, s.rest, cell_mm, std::max(max_query, kGapCapMm), cfg);
    // a fine mesh is asked first at one vertex per small voxel and wall
    // direction, within the reach of all of them; where that finds nothing,
    // none of them has anything within its own reach
    std::vector<std::pair<int64_t, int>> by_voxel;
    for (int v = 0; v < nv; ++v) {
      if (query[v] <= 0) continue;
      const Eigen::Vector3i q = (s.rest[v] / kClearanceVoxelMm).array().floor().cast<int>();
      const int64_t key = ((int64_t{q[0]} & 0x1fffff) << 42) | ((int64_t{q[1]} & 0x1fffff) << 21) | (q[2] & 0x1fffff);
      by_voxel.push_back({key, v});
    }
    std::sort(by_voxel.begin(), by_voxel.end());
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
          if (vn_rest[v].dot(vn_rest[reps[r]]) >= kClearanceNormalCos) members[i - a] = static_cast<int>(r);
        if (members[i - a] < 0) {
          members[i - a] = static_cast<int>(reps.size());
          reps.push_back(v);
          rep_radius.push_back(0);
        }
        const int r = members[i - a];
        rep_radius[r] = std::max(rep_radius[r], query[v] + (s.rest[v] - s.rest[reps[r]]).norm());
      }
      found.assign(reps.size(), 0);
      for (size_t r = 0; r < reps.size(); ++r) {
        const double radius = rep_radius[r];
        rep_radius[r] = walls.Nearest(reps[r], radius).first;
        found[r] = rep_radius[r] < radius;
      }
      for (size_t i = a; i < b; ++i) {
        const int v = by_voxel[i].second, r = members[i - a];
        // nothing near the representative: nothing within query[v] of v
        // either; else v's own search ends soon, near what it found
        if (!found[r]) continue;
        const double d = v == reps[r] ? rep_radius[r] : walls.Nearest(v, query[v]).first;
        if (d >= query[v]) continue;
        const double clearance_limit = std::max(0.0, (d - cfg.min_gap_mm) / 2);
        if (clearance_limit < limit[v]) {
          limit[v] = clearance_limit;
          source[v] = kClearance;
        }
      }
      a = b;
    }
    report.min_loop_gap_before_mm = walls.MinGap(std::max(cfg.min_gap_mm, 1.0), kGapCapMm);
  }

  //------------------- growth, smoothing, checks, repairs -------------------
  const int jacobi = std::clamp(
      static_cast<int>(std::ceil(2 * std::pow(cfg.surface_smoothing_mm / s.mean_edge_mm, 2))), 0, 400);
  std::vector<Vec3> pos(nv, Vec3::Zero()), last_pos;
  std::vector<double> growth(nv), k(nv), k_next(nv), k_cap(nv), envelope, cut(nv);
  std::vector<Limit> env_source;
  std::vector<char> repaired(nv, 0), check(nv, 1);
  for (int pass = 0;; ++pass) {
    envelope = limit;
    env_source = source;
    SlopeEnvelope(s, cfg.max_dent_slope, &envelope, &env_source);
    for (int v = 0; v < nv; ++v) {
      const double g = std::min(want[v], envelope[v]);
      k_cap[v] = radius[v] > 0 ? 1 + g / radius[v] : 1.0;
      k[v] = k_cap[v];
    }
    for (int it = 0; it < jacobi; ++it) {
      for (int v = 0; v < nv; ++v) {
        double sum = k[v];
        for (int e = s.ring_start[v]; e < s.ring_start[v + 1]; ++e) sum += k[s.ring[e]];
        k_next[v] = std::min(k_cap[v], sum / (1 + s.ring_start[v + 1] - s.ring_start[v]));
      }
      k.swap(k_next);
    }
    last_pos = pos;
    for (int v = 0; v < nv; ++v) {
      growth[v] = (k[v] - 1) * radius[v];
      pos[v] = k[v] == 1.0 ? s.rest[v] : Vec3(s.rest[v] + (k[v] - 1) * across[v]);
    }

    // checks: triangles turned over, other parts' walls too close, walls
    // crossed; after the first pass only near what moved (growth only falls
    // from pass to pass, so elsewhere nothing changed)
    const WallGaps walls(s, pos, check_cell_mm, cfg.min_gap_mm, cfg);
    if (pass > 0) {
      // a vertex within min_gap of a triangle that moved
      std::vector<char> dirty(walls.grid().cells(), 0);
      for (const auto& f : mesh.triangles) {
        auto moved = [&](int w) { return (pos[w] - last_pos[w]).squaredNorm() > kMovedMm * kMovedMm; };
        if (!moved(f[0]) && !moved(f[1]) && !moved(f[2])) continue;
        Eigen::AlignedBox3d box;
        for (int c = 0; c < 3; ++c) box.extend(pos[f[c]]);
        walls.grid().Mark(Eigen::AlignedBox3d(box.min().array() - cfg.min_gap_mm, box.max().array() + cfg.min_gap_mm),
                          &dirty);
      }
      for (int v = 0; v < nv; ++v) check[v] = dirty[walls.grid().CellIndex(pos[v])];
    }
    std::fill(cut.begin(), cut.end(), 1.0);
    const std::vector<Vec3>& fn = walls.face_normals();
    int flipped = 0;
    for (size_t t = 0; t < mesh.triangles.size(); ++t)
      if (fn[t].dot(fn_rest[t]) < 0) {
        ++flipped;
        for (int c = 0; c < 3; ++c) cut[mesh.triangles[t][c]] = std::min(cut[mesh.triangles[t][c]], kCut);
      }
    int too_close = 0;
    for (int v = 0; v < nv; ++v) {
      if (!check[v]) continue;
      bool counted = false;
      // another part's wall must keep min_gap, or what it had at rest if that
      // was less
      walls.ForEachFacing(v, cfg.min_gap_mm, [&](int t, double gap) {
        const auto& f = mesh.triangles[t];
        const double rest_gap =
            (ClosestOnTriangle(s.rest[v], s.rest[f[0]], s.rest[f[1]], s.rest[f[2]]) - s.rest[v]).norm();
        const double keep = std::min(cfg.min_gap_mm, rest_gap) - kGapSlackMm;
        if (gap >= keep) return;
        if (!counted) ++too_close;
        counted = true;
        // the share of the growth that would have kept it, were the gap
        // linear in it; at least halved
        const double c = std::min(kCut, rest_gap > keep ? 0.9 * (rest_gap - keep) / (rest_gap - gap) : 0.0);
        cut[v] = std::min(cut[v], c);
        for (int i = 0; i < 3; ++i) cut[f[i]] = std::min(cut[f[i]], c);
      });
    }
    // walls that passed through each other (and did not cross at rest),
    // between vertices, where the distance checks above do not look
    std::vector<std::pair<int, int>> crossings;
    for (int t = 0; t < static_cast<int>(mesh.triangles.size()); ++t) {
      const auto& f = mesh.triangles[t];
      if (!check[f[0]] && !check[f[1]] && !check[f[2]]) continue;
      if (pos[f[0]] == s.rest[f[0]] && pos[f[1]] == s.rest[f[1]] && pos[f[2]] == s.rest[f[2]]) continue;
      walls.ForEachCrossing(t, [&](int u) {
        const auto& g = mesh.triangles[u];
        if (TrianglesCross(s.rest, f, g)) return;
        crossings.push_back({std::min(t, u), std::max(t, u)});
        for (int i = 0; i < 3; ++i) {
          cut[f[i]] = std::min(cut[f[i]], kCut);
          cut[g[i]] = std::min(cut[g[i]], kCut);
        }
      });
    }
    report.flipped_triangles = flipped;
    report.loop_gap_violations = too_close;
    std::sort(crossings.begin(), crossings.end());
    report.new_crossings = static_cast<int>(std::unique(crossings.begin(), crossings.end()) - crossings.begin());
    if ((flipped == 0 && too_close == 0 && crossings.empty()) || pass >= cfg.max_repair_passes) {
      report.min_loop_gap_after_mm = walls.MinGap(std::max(cfg.min_gap_mm, 1.0), kGapCapMm);
      break;
    }
    for (int v = 0; v < nv; ++v)
      if (cut[v] < 1) {
        limit[v] = cut[v] * growth[v];
        source[v] = kRepair;
        repaired[v] = 1;
      }
  }

  //------------------------------ write back ------------------------------
  for (int v = 0; v < nv; ++v) {
    if (pos[v] != s.rest[v]) mesh.vertices_mm[v] = pos[v].cast<float>();
    report.max_growth_mm = std::max(report.max_growth_mm, (pos[v] - s.rest[v]).norm());
    if (envelope[v] < want[v]) {
      if (env_source[v] == kClearance) ++report.clearance_limited_vertices;
      if (env_source[v] == kBend) ++report.bend_limited_vertices;
      if (env_source[v] == kSeam) ++report.seam_limited_vertices;
    }
    report.repaired_vertices += repaired[v];
  }
  report.applied = true;
  FinalizeColon(model);
  report.after = MeasureRadii(model);
  return finish();
}

}  // namespace colonsim::geometry
