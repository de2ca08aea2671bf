// The surface insufflation (insufflate.cc) inflates, and the spatial searches
// over it: a uniform grid of cells over its triangles, and over that the gap
// from a vertex to the nearest wall of another part of the colon facing it and
// the triangles crossing one another.
#ifndef COLONSIM_GEOMETRY_INSUFFLATE_GAPS_H_
#define COLONSIM_GEOMETRY_INSUFFLATE_GAPS_H_

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <functional>
#include <limits>
#include <utility>
#include <vector>

#include "colonsim/geometry/insufflate.h"

namespace colonsim::geometry::internal {

using Vec3 = Eigen::Vector3d;
inline constexpr double kInf = std::numeric_limits<double>::infinity();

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

// the model's mesh at rest, with its arcs, rings and mean edge; normal_sign
// stays 1 (the caller turns it if the triangles wind inwards)
Surface BuildSurface(const ColonModel& model);

// unit area-weighted vertex normals and unit face normals, outward
void Normals(const Surface& s, const std::vector<Vec3>& pos, std::vector<Vec3>* vn, std::vector<Vec3>* fn);

// closest point of triangle abc to p (Ericson, Real-Time Collision Detection 5.1.5)
Vec3 ClosestOnTriangle(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c);

// A uniform grid of cells over a box holding items by their bounding boxes
// (one array, offsets per cell); visits of the cells near a point, nearest
// first. Build and Visit are defined in insufflate_gaps.cc, where they are
// used.
class Grid {
 public:
  Grid(const Eigen::AlignedBox3d& box, double cell_mm, double max_query_mm);

  // orders the cell offsets within `radius_mm` by the least distance from a
  // point in the centre cell to a point in the offset cell
  void Reach(double radius_mm) const;

  // items by their boxes: an item up to half a cell wide goes into the cell
  // of its box's centre (the cell's slack is how far such items reach out
  // of it), a larger one into every cell its box overlaps
  template <class BoxOf>
  void Build(int items, BoxOf&& box_of);

  int cells() const { return static_cast<int>(start_.size()) - 1; }
  int entries() const { return static_cast<int>(items_.size()); }
  int CellIndex(const Vec3& p) const {
    const Eigen::Vector3i c = CellOf(p);
    return Index(c[0], c[1], c[2]);
  }
  // sets (*flags)[cell] for the cells the box overlaps
  void Mark(const Eigen::AlignedBox3d& box, std::vector<char>* flags) const;
  int item(int entry) const { return items_[entry]; }
  double cell_mm() const { return cell_; }
  const int* begin(int cell) const { return items_.data() + start_[cell]; }
  const int* end(int cell) const { return items_.data() + start_[cell + 1]; }

  // visits the cells whose items may lie within *bound of p, nearest first,
  // for which keep(cell, centre, half-width of the box its items lie in)
  // holds, calling items(first entry, end entry, bound) for each (item(entry)
  // is the item); it may lower *bound
  template <class Keep, class Items>
  void Visit(const Vec3& p, double* bound, Keep&& keep, Items&& items) const;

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

// The walls of the surface at positions `pos`, for the distance from a vertex
// to the nearest point of another part's wall facing it: a triangle more than
// neighbour_arc_mm away along the centreline (by the median of its corners'
// arcs), with the vertex outside it and it outside the vertex's wall (each
// one's outward normal within acos(facing_min_cos) of the direction to the
// other). Holds references to `s` and `pos`.
class WallGaps {
 public:
  WallGaps(const Surface& s, const std::vector<Vec3>& pos, double cell_mm, double max_query_mm,
           const InsufflationConfig& cfg);

  // distance from vertex v to the nearest other part's wall facing it
  // (capped at `radius`) and its triangle (-1: none)
  std::pair<double, int> Nearest(int v, double radius) const;

  // calls found(t, distance) for every triangle of another part facing
  // vertex v within `radius`
  void ForEachFacing(int v, double radius, const std::function<void(int t, double distance)>& found) const;

  // the nearest approach over all vertices, capped at `cap`: searched within
  // `first` of every vertex, then within twice that, and so on, and within
  // the nearest found so far
  double MinGap(double first, double cap) const;

  // for each vertex v with radius[v] > 0, the distance to the nearest other
  // part's wall facing it if that is less than radius[v], else at least
  // radius[v] (kInf where nothing was searched). A fine mesh is asked first
  // at one vertex per small voxel and wall direction, within the reach of all
  // of them; where that finds nothing, none of them has anything within its
  // own reach.
  std::vector<double> NearestWithin(const std::vector<double>& radius) const;

  // sets (*near)[v] for every vertex v: whether it lies within `margin` of a
  // triangle a corner of which moved more than `moved_mm` from `last` (by
  // grid cells, so some farther ones too)
  void NearMoved(const std::vector<Vec3>& last, double moved_mm, double margin, std::vector<char>* near) const;

  // for each triangle t with a corner flagged in `check` and a corner away
  // from its rest position, the triangles u that cross it and did not cross
  // it at rest: the pairs (min(t, u), max(t, u)), sorted, each once
  std::vector<std::pair<int, int>> NewCrossings(const std::vector<char>& check) const;

  const std::vector<Vec3>& face_normals() const { return fn_; }

 private:
  // calls crossing(u) for the triangles u that cross triangle t and share no
  // corner with it (some more than once)
  template <class Crossing>
  void ForEachCrossing(int t, Crossing&& crossing) const;

  // calls found(t, distance, bound) for the triangles of another part (more
  // than neighbour_arc_mm away along the centreline) facing v within *bound,
  // nearest cells first; found may lower *bound
  template <class Found>
  void Scan(int v, double* bound, Found&& found) const;

  const Surface& s_;
  const std::vector<Vec3>& pos_;
  double na_, cos_;
  Grid grid_;
  std::vector<Vec3> vn_, fn_;
  std::vector<double> lo_, hi_;  // per cell, the range of its triangles' arcs
  struct Entry {
    Eigen::Vector3f centroid, normal;
    float arc, offset;  // offset: normal . (a corner)
    float extent;       // largest distance of a corner from the centroid (rounded up)
    int tri;
  };
  std::vector<Entry> entries_;
};

}  // namespace colonsim::geometry::internal

#endif  // COLONSIM_GEOMETRY_INSUFFLATE_GAPS_H_
