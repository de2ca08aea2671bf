#include "colonsim/geometry/insufflate.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <queue>
#include <string>
#include <utility>
#include <vector>

#include "colonsim/common/error.h"
#include "insufflate_gaps.h"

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
//
// Insufflate() runs these as its stages, top to bottom; the surface and the
// spatial searches over it (the nearest facing wall, crossing triangles) are
// in insufflate_gaps.cc.

namespace colonsim::geometry {
namespace {

using internal::BuildSurface;
using internal::ClosestOnTriangle;
using internal::kInf;
using internal::Normals;
using internal::Surface;
using internal::Vec3;
using internal::WallGaps;

constexpr double kGapCapMm = 50.0;   // loop gaps are measured up to this distance
constexpr double kMovedMm = 1e-4;    // a repair pass re-checks where vertices moved more than this
constexpr double kGapSlackMm = 1e-3;  // a gap counts as kept within this
constexpr double kCut = 0.5;         // a repair keeps at most this share of a vertex's growth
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

// Each vertex in the normal plane of the smoothed axis through it.
struct AxisFrame {
  Centerline axis;               // the centreline smoothed over axis_smoothing_mm
  std::vector<Vec3> across;      // the rest vertex's offset across the axis
  std::vector<double> radius;    // mm, its length
  std::vector<double> axis_arc;  // mm, centreline arc of the axis point
};

// bins every ColonModel::kProfileStepMm of the centreline's arc
struct ArcBins {
  static constexpr double kStep = ColonModel::kProfileStepMm;
  explicit ArcBins(const Centerline& cl)
      : count(std::max(1, static_cast<int>(std::ceil(cl.length_mm() / kStep)) + 1)) {}
  int Of(double arc) const { return std::clamp(static_cast<int>(std::lround(arc / kStep)), 0, count - 1); }
  int count;
};

// what holds each vertex's growth back
struct Limits {
  explicit Limits(int nv) : limit(nv, kInf), source(nv, kFree), repaired(nv, 0) {}
  // lowers v's limit to `value` if that is less, naming `why`
  void Lower(int v, double value, Limit why) {
    if (value < limit[v]) {
      limit[v] = value;
      source[v] = why;
    }
  }
  std::vector<double> limit;   // mm, the largest growth the vertex may have
  std::vector<Limit> source;   // the limit that set it
  std::vector<char> repaired;  // a repair pass cut the vertex's growth
};

// The wall as a pass inflates it.
struct Inflation {
  std::vector<double> envelope;  // mm, the limits spread by the slope envelope
  std::vector<Limit> env_source;  // the limit each envelope value came from
  std::vector<double> growth;    // mm, radial growth of each vertex
  std::vector<Vec3> pos;         // positions
};

//---------------------- the axis and the outward normals ----------------------

// each vertex in the normal plane of the smoothed axis through it
AxisFrame ProjectOnAxis(const Surface& s, const Centerline& cl, const InsufflationConfig& cfg) {
  const int nv = static_cast<int>(s.rest.size());
  AxisFrame frame{SmoothAxis(cl, cfg.axis_smoothing_mm), std::vector<Vec3>(nv), std::vector<double>(nv),
                  std::vector<double>(nv)};
  const Centerline& axis = frame.axis;
  const int axis_segments = static_cast<int>(axis.points_mm().size()) - 1;
  for (int v = 0; v < nv; ++v) {
    const int hint = std::clamp(static_cast<int>(s.arc[v]), 0, axis_segments - 1);
    const CenterlineProjection pr = axis.ProjectNear(s.rest[v], hint, kAxisWindow);
    const Vec3& a = axis.points_mm()[pr.segment];
    const double len = (axis.points_mm()[pr.segment + 1] - a).norm();
    frame.axis_arc[v] = pr.segment + (len > 0 ? (pr.point_mm - a).norm() / len : 0.0);
    const Vec3 d = s.rest[v] - pr.point_mm;
    frame.across[v] = d - d.dot(pr.tangent) * pr.tangent;
    frame.radius[v] = frame.across[v].norm();
  }
  return frame;
}

// outward normals: if the triangles wind the other way, turns them (sets
// s->normal_sign); returns the rest face normals
std::vector<Vec3> OrientOutward(const AxisFrame& frame, Surface* s) {
  std::vector<Vec3> vn, fn;
  Normals(*s, s->rest, &vn, &fn);
  double outward = 0;
  for (size_t v = 0; v < s->rest.size(); ++v) outward += vn[v].dot(frame.across[v]);
  if (outward < 0) s->normal_sign = -1;
  Normals(*s, s->rest, &vn, &fn);
  return fn;
}

//------------------------ the growth each vertex wants ------------------------

// the inflation factor per bin: target / (median wall radius within
// +-smoothing_mm), clamped to [1, max_factor], then averaged over the same
// window
std::vector<double> FactorAlongArc(const ColonModel& model, const ArcBins& bins, const InsufflationConfig& cfg) {
  std::vector<std::vector<float>> bin_radii(bins.count);
  for (size_t v = 0; v < model.vertex_arc_mm.size(); ++v)
    bin_radii[bins.Of(model.vertex_arc_mm[v])].push_back(model.vertex_radius_mm[v]);
  const int half = static_cast<int>(std::lround(cfg.smoothing_mm / ArcBins::kStep));
  std::vector<double> k_raw(bins.count, 1.0);
  std::vector<float> window;
  double last = 1.0;
  for (int b = 0; b < bins.count; ++b) {
    window.clear();
    for (int c = std::max(0, b - half); c <= std::min(bins.count - 1, b + half); ++c)
      window.insert(window.end(), bin_radii[c].begin(), bin_radii[c].end());
    if (window.empty()) {
      k_raw[b] = last;  // a gap in the mesh: carry on
      continue;
    }
    const double median = Percentile(window, 0.5);
    last = k_raw[b] = median > 0 ? std::clamp(cfg.target_radius_mm / median, 1.0, cfg.max_factor) : cfg.max_factor;
  }
  std::vector<double> k_arc(bins.count);  // moving average of the same half-width
  for (int b = 0; b < bins.count; ++b) {
    double sum = 0;
    int n = 0;
    for (int c = std::max(0, b - half); c <= std::min(bins.count - 1, b + half); ++c, ++n) sum += k_raw[c];
    k_arc[b] = sum / n;
  }
  return k_arc;
}

// the growth each vertex wants (mm): (k_target - 1) r, with k_target the
// factor along the arc interpolated at the vertex's arc
std::vector<double> WantedGrowth(const ColonModel& model, const AxisFrame& frame, const ArcBins& bins,
                                 const InsufflationConfig& cfg) {
  const std::vector<double> k_arc = FactorAlongArc(model, bins, cfg);
  auto k_target_at = [&](double arc) {
    const double x = std::clamp(arc / ArcBins::kStep, 0.0, static_cast<double>(bins.count - 1));
    const int i = std::min(static_cast<int>(x), bins.count - 1), j = std::min(i + 1, bins.count - 1);
    return k_arc[i] + (x - i) * (k_arc[j] - k_arc[i]);
  };
  const int nv = static_cast<int>(frame.radius.size());
  std::vector<double> want(nv);
  for (int v = 0; v < nv; ++v) want[v] = (k_target_at(model.vertex_arc_mm[v]) - 1.0) * frame.radius[v];
  return want;
}

//------------------------------ the limits ------------------------------

// curvature vectors of the axis per bin (Menger: the circle through the axis
// points +-w apart), towards the centre of curvature; zero where the chords
// would be clamped at an end
std::vector<Vec3> AxisCurvature(const Centerline& cl, const Centerline& axis, const ArcBins& bins, double w) {
  const auto& ap = axis.points_mm();
  const int axis_segments = static_cast<int>(ap.size()) - 1;
  auto axis_at = [&](double arc) {
    const double x = std::clamp(arc, 0.0, static_cast<double>(axis_segments));
    const int i = std::min(static_cast<int>(x), axis_segments - 1);
    return Vec3(ap[i] + (x - i) * (ap[i + 1] - ap[i]));
  };
  std::vector<Vec3> curvature(bins.count, Vec3::Zero());
  for (int b = 0; b < bins.count; ++b) {
    const double arc = b * ArcBins::kStep;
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
  return curvature;
}

// tight bends: on the inside of a bend the wall stays within bend_reach of
// the radius of curvature (the largest within +-bend_window_mm) from the axis
void LimitBends(const Centerline& cl, const AxisFrame& frame, const ArcBins& bins, const InsufflationConfig& cfg,
                Limits* limits) {
  const double w = cfg.bend_window_mm;
  const std::vector<Vec3> curvature = AxisCurvature(cl, frame.axis, bins, w);
  const int reach = static_cast<int>(std::ceil(w / ArcBins::kStep));
  for (size_t v = 0; v < frame.radius.size(); ++v) {
    if (frame.radius[v] <= 0) continue;
    const Vec3 u = frame.across[v] / frame.radius[v];
    double inward = 0;  // largest u . kappa (1/mm) within +-w
    const int b0 = bins.Of(frame.axis_arc[v]);
    for (int b = std::max(0, b0 - reach); b <= std::min(bins.count - 1, b0 + reach); ++b)
      inward = std::max(inward, u.dot(curvature[b]));
    if (inward <= 0) continue;
    limits->Lower(static_cast<int>(v), std::max(0.0, cfg.bend_reach / inward - frame.radius[v]), kBend);
  }
}

// seams: a triangle whose corners lie far apart along the axis joins two
// parts' walls, with no one axis to inflate it about; its corners stay
void LimitSeams(const Mesh& mesh, const AxisFrame& frame, const InsufflationConfig& cfg, Limits* limits) {
  const std::vector<double>& axis_arc = frame.axis_arc;
  for (size_t t = 0; t < mesh.triangles.size(); ++t) {
    const auto& f = mesh.triangles[t];
    const double lo = std::min({axis_arc[f[0]], axis_arc[f[1]], axis_arc[f[2]]});
    const double hi = std::max({axis_arc[f[0]], axis_arc[f[1]], axis_arc[f[2]]});
    if (hi - lo <= cfg.neighbour_arc_mm) continue;
    for (int c = 0; c < 3; ++c) {
      limits->limit[f[c]] = 0;
      limits->source[f[c]] = kSeam;
    }
  }
}

// neighbouring loops: the nearest facing wall of another part within the
// distance at which it would start to hold v back; returns the nearest
// approach of two parts' walls at rest
double LimitClearance(const Surface& s, const std::vector<double>& want, const InsufflationConfig& cfg,
                      Limits* limits) {
  const int nv = static_cast<int>(s.rest.size());
  const double cell_mm = std::clamp(kCellEdges * s.mean_edge_mm, kCellMinMm, 16.0);
  double max_query = 0;
  std::vector<double> query(nv);
  for (int v = 0; v < nv; ++v) {
    query[v] = want[v] > 0 ? cfg.min_gap_mm + 2 * std::min(want[v], limits->limit[v]) : 0;
    max_query = std::max(max_query, query[v]);
  }
  const WallGaps walls(s, s.rest, cell_mm, std::max(max_query, kGapCapMm), cfg);
  const std::vector<double> nearest = walls.NearestWithin(query);
  for (int v = 0; v < nv; ++v)
    if (nearest[v] < query[v]) limits->Lower(v, std::max(0.0, (nearest[v] - cfg.min_gap_mm) / 2), kClearance);
  return walls.MinGap(std::max(cfg.min_gap_mm, 1.0), kGapCapMm);
}

//------------------- growth, smoothing, checks, repairs -------------------

// one pass's growth: the limits spread by the slope envelope cap the factor,
// which is smoothed over the surface (Jacobi, re-clamped each time)
void Grow(const Surface& s, const AxisFrame& frame, const std::vector<double>& want, const Limits& limits,
          const InsufflationConfig& cfg, Inflation* in) {
  const int nv = static_cast<int>(s.rest.size());
  const int jacobi = std::clamp(
      static_cast<int>(std::ceil(2 * std::pow(cfg.surface_smoothing_mm / s.mean_edge_mm, 2))), 0, 400);
  in->envelope = limits.limit;
  in->env_source = limits.source;
  SlopeEnvelope(s, cfg.max_dent_slope, &in->envelope, &in->env_source);
  std::vector<double> k(nv), k_next(nv), k_cap(nv);
  for (int v = 0; v < nv; ++v) {
    const double g = std::min(want[v], in->envelope[v]);
    k_cap[v] = frame.radius[v] > 0 ? 1 + g / frame.radius[v] : 1.0;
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
  in->growth.resize(nv);
  in->pos.resize(nv);
  for (int v = 0; v < nv; ++v) {
    in->growth[v] = (k[v] - 1) * frame.radius[v];
    in->pos[v] = k[v] == 1.0 ? s.rest[v] : Vec3(s.rest[v] + (k[v] - 1) * frame.across[v]);
  }
}

// triangles turned over: cuts their corners' growth; returns their count
int CutFlipped(const WallGaps& walls, const Surface& s, const std::vector<Vec3>& fn_rest, std::vector<double>* cut) {
  const std::vector<Vec3>& fn = walls.face_normals();
  const auto& tris = *s.triangles;
  int flipped = 0;
  for (size_t t = 0; t < tris.size(); ++t)
    if (fn[t].dot(fn_rest[t]) < 0) {
      ++flipped;
      for (int c = 0; c < 3; ++c) (*cut)[tris[t][c]] = std::min((*cut)[tris[t][c]], kCut);
    }
  return flipped;
}

// another part's wall must keep min_gap from each checked vertex, or what it
// had at rest if that was less: cuts the growth of the vertex and the
// triangle's corners; returns the count of vertices too close
int CutTooClose(const WallGaps& walls, const Surface& s, const std::vector<char>& check, double min_gap,
                std::vector<double>* cut) {
  const auto& tris = *s.triangles;
  int too_close = 0;
  for (int v = 0; v < static_cast<int>(s.rest.size()); ++v) {
    if (!check[v]) continue;
    bool counted = false;
    walls.ForEachFacing(v, min_gap, [&](int t, double gap) {
      const auto& f = tris[t];
      const double rest_gap =
          (ClosestOnTriangle(s.rest[v], s.rest[f[0]], s.rest[f[1]], s.rest[f[2]]) - s.rest[v]).norm();
      const double keep = std::min(min_gap, rest_gap) - kGapSlackMm;
      if (gap >= keep) return;
      if (!counted) ++too_close;
      counted = true;
      // the share of the growth that would have kept it, were the gap
      // linear in it; at least halved
      const double c = std::min(kCut, rest_gap > keep ? 0.9 * (rest_gap - keep) / (rest_gap - gap) : 0.0);
      (*cut)[v] = std::min((*cut)[v], c);
      for (int i = 0; i < 3; ++i) (*cut)[f[i]] = std::min((*cut)[f[i]], c);
    });
  }
  return too_close;
}

// walls that passed through each other (and did not cross at rest), between
// vertices, where the distance checks do not look: cuts the growth of both
// triangles' corners; returns the count of crossing pairs
int CutCrossings(const WallGaps& walls, const Surface& s, const std::vector<char>& check, std::vector<double>* cut) {
  const auto& tris = *s.triangles;
  const std::vector<std::pair<int, int>> crossings = walls.NewCrossings(check);
  for (const auto& [t, u] : crossings)
    for (int i = 0; i < 3; ++i) {
      (*cut)[tris[t][i]] = std::min((*cut)[tris[t][i]], kCut);
      (*cut)[tris[u][i]] = std::min((*cut)[tris[u][i]], kCut);
    }
  return static_cast<int>(crossings.size());
}

// the wall grown, checked and, where a check fails, its growth cut and
// grown again, up to max_repair_passes times; fills the report's check counts
// and min_loop_gap_after_mm
Inflation GrowAndRepair(const Surface& s, const AxisFrame& frame, const std::vector<Vec3>& fn_rest,
                        const std::vector<double>& want, const InsufflationConfig& cfg, Limits* limits,
                        InsufflationReport* report) {
  const int nv = static_cast<int>(s.rest.size());
  const double check_cell_mm = std::clamp(kCheckEdges * s.mean_edge_mm, kCheckMinMm, 16.0);
  Inflation in;
  in.pos.assign(nv, Vec3::Zero());
  std::vector<Vec3> last_pos;
  std::vector<double> cut(nv);
  std::vector<char> check(nv, 1);
  for (int pass = 0;; ++pass) {
    last_pos = in.pos;
    Grow(s, frame, want, *limits, cfg, &in);
    const WallGaps walls(s, in.pos, check_cell_mm, cfg.min_gap_mm, cfg);
    // after the first pass only near what moved (growth only falls from pass
    // to pass, so elsewhere nothing changed)
    if (pass > 0) walls.NearMoved(last_pos, kMovedMm, cfg.min_gap_mm, &check);
    std::fill(cut.begin(), cut.end(), 1.0);
    report->flipped_triangles = CutFlipped(walls, s, fn_rest, &cut);
    report->loop_gap_violations = CutTooClose(walls, s, check, cfg.min_gap_mm, &cut);
    report->new_crossings = CutCrossings(walls, s, check, &cut);
    const bool clean = report->flipped_triangles == 0 && report->loop_gap_violations == 0 && report->new_crossings == 0;
    if (clean || pass >= cfg.max_repair_passes) {
      report->min_loop_gap_after_mm = walls.MinGap(std::max(cfg.min_gap_mm, 1.0), kGapCapMm);
      return in;
    }
    for (int v = 0; v < nv; ++v)
      if (cut[v] < 1) {
        limits->limit[v] = cut[v] * in.growth[v];
        limits->source[v] = kRepair;
        limits->repaired[v] = 1;
      }
  }
}

//------------------------------ write back ------------------------------

// the moved vertices into the mesh, and what held them back into the report
void WriteBack(const Surface& s, const Inflation& in, const std::vector<double>& want, const Limits& limits,
               Mesh* mesh, InsufflationReport* report) {
  for (size_t v = 0; v < s.rest.size(); ++v) {
    if (in.pos[v] != s.rest[v]) mesh->vertices_mm[v] = in.pos[v].cast<float>();
    report->max_growth_mm = std::max(report->max_growth_mm, (in.pos[v] - s.rest[v]).norm());
    if (in.envelope[v] < want[v]) {
      if (in.env_source[v] == kClearance) ++report->clearance_limited_vertices;
      if (in.env_source[v] == kBend) ++report->bend_limited_vertices;
      if (in.env_source[v] == kSeam) ++report->seam_limited_vertices;
    }
    report->repaired_vertices += limits.repaired[v];
  }
}

}  // namespace

RadiusStats MeasureRadii(const ColonModel& model) {
  return {Percentile(model.vertex_radius_mm, 0.1), Percentile(model.vertex_radius_mm, 0.5),
          Percentile(model.vertex_radius_mm, 0.9)};
}

InsufflationReport Insufflate(ColonModel& model, const InsufflationConfig& cfg) {
  const auto t0 = std::chrono::steady_clock::now();
  CheckConfig(cfg);
  const int nv = static_cast<int>(model.mesh.vertices_mm.size());
  if (static_cast<int>(model.vertex_arc_mm.size()) != nv || static_cast<int>(model.vertex_radius_mm.size()) != nv)
    throw Error("insufflation of colon " + model.name + ": the model is not finalized (call FinalizeColon first)");
  InsufflationReport report;
  report.before = report.after = MeasureRadii(model);
  auto finish = [&] {
    report.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return report;
  };
  if (!cfg.enabled || nv == 0 || model.mesh.triangles.empty() || report.before.median_mm >= cfg.inflated_median_mm)
    return finish();

  Surface s = BuildSurface(model);
  const AxisFrame frame = ProjectOnAxis(s, model.centerline, cfg);
  const std::vector<Vec3> fn_rest = OrientOutward(frame, &s);
  const ArcBins bins(model.centerline);
  const std::vector<double> want = WantedGrowth(model, frame, bins, cfg);
  Limits limits(nv);
  LimitBends(model.centerline, frame, bins, cfg, &limits);
  LimitSeams(model.mesh, frame, cfg, &limits);
  report.min_loop_gap_before_mm = LimitClearance(s, want, cfg, &limits);
  const Inflation inflation = GrowAndRepair(s, frame, fn_rest, want, cfg, &limits, &report);
  WriteBack(s, inflation, want, limits, &model.mesh, &report);
  report.applied = true;
  FinalizeColon(model);
  report.after = MeasureRadii(model);
  return finish();
}

}  // namespace colonsim::geometry
