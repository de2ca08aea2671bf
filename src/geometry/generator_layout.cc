// The realistic family's route: see generator_layout.h. Axes as in
// generator.cc: x the patient's left, y cranial, z anterior; millimetres.
#include "generator_layout.h"

#include <algorithm>
#include <cmath>

namespace colonsim::geometry::internal {
namespace {

using Eigen::Vector3d;

// fillet radius of a sharp flexure: tight enough to turn > 90 deg within 40
// mm (40 / 22 rad = 104 deg), wide enough for a lumen of bend_radius_mm inside
// it (ours)
constexpr double kAcuteFilletLoMm = 16.0, kAcuteFilletHiMm = 22.0;
constexpr double kGentleFilletMm = 70.0;
// zigzag corners at least this far apart along their chord (alternate legs
// that run closer side by side are pushed apart by SeparatePasses)
constexpr double kMinSpacingMm = 15.0;
// zigzag legs at least this long: CountAcuteBends merges sharp turns closer
// than its 40 mm window, so shorter legs would not add bends
constexpr double kMinLegMm = 55.0;
// a zigzag corner swings at most this far to either side of its leg: a
// redundant segment folds more, not wider, the longer it is (the abdomen is
// about 25 cm deep and 30 cm across the sigmoid's and transverse's bays; ours)
constexpr double kMaxSwingMm = 55.0;
// fillet of the gentle corners that wind the descending and ascending colons:
// they turn under 90 deg within 40 mm, so they add tortuosity but no acute bend
constexpr double kWindFilletMm = 45.0;

// length of the filleted polyline through `k`
double PathLength(const std::vector<Corner>& k) {
  std::vector<double> arcs;
  const auto path = internal::FilletPath(k, &arcs);
  double len = 0;
  for (size_t i = 1; i < path.size(); ++i) len += (path[i] - path[i - 1]).norm();
  return len;
}

// the corners of a meander from `a` to `b` whose filleted length is about
// `arc_mm`: each corner sits at its place along the chord plus `offsets`
// scaled by one amplitude, found by bisection (longer with amplitude)
std::vector<Corner> Meander(const Vector3d& a, const Vector3d& b, double arc_mm, const std::vector<double>& along,
                            const std::vector<Vector3d>& offsets, const std::vector<double>& fillets) {
  auto corners = [&](double amp) {
    std::vector<Corner> k = {{a, 0}};
    for (size_t i = 0; i < along.size(); ++i) k.push_back({a + along[i] * (b - a) + amp * offsets[i], fillets[i]});
    k.push_back({b, 0});
    return k;
  };
  double lo = 0, hi = 2.0 * arc_mm;
  for (int it = 0; it < 40; ++it) {
    const double mid = 0.5 * (lo + hi);
    (PathLength(corners(mid)) < arc_mm ? lo : hi) = mid;
  }
  auto k = corners(lo);
  return std::vector<Corner>(k.begin() + 1, k.end() - 1);
}

// a meander's corner count, places along its chord and unit-scale offsets:
// a zigzag whose offsets alternate side across the chord, so every corner
// turns sharply once the meander is long against its chord. N shape: the
// zigzag stays in one plane (`lateral`); loop (alpha, gamma): the plane
// turns 25-50 deg about the chord at each corner, so the path winds round
// in depth. `sag` biases every offset the same way (the transverse droop).
struct MeanderShape {
  std::vector<double> along;
  std::vector<Vector3d> offsets;
  std::vector<double> fillets;
};

MeanderShape Shape(int corners, bool loop, const Vector3d& chord, const Vector3d& lateral, const Vector3d& sag,
                   Rng& rng) {
  MeanderShape m;
  const Vector3d t = chord.normalized();
  const Vector3d e1 = (lateral - lateral.dot(t) * t).normalized(), e2 = t.cross(e1);
  const double dpsi = (loop ? Uniform(rng, 25, 50) : Uniform(rng, -10, 10)) * M_PI / 180;
  for (int i = 0; i < corners; ++i) {
    const double u = (i + Uniform(rng, 0.35, 0.65)) / corners;
    m.along.push_back(u);
    const double psi = i * dpsi, side = i % 2 ? -1.0 : 1.0;
    const Vector3d off = side * Uniform(rng, 0.8, 1.0) * (std::cos(psi) * e1 + std::sin(psi) * e2);
    m.offsets.push_back(off + std::sin(M_PI * u) * sag);
    m.fillets.push_back(Uniform(rng, kAcuteFilletLoMm, kAcuteFilletHiMm));
  }
  return m;
}

void Jitter(std::vector<Corner>* k, double mm, Rng& rng) {
  std::normal_distribution<double> n(0, mm);
  for (size_t i = 1; i < k->size(); ++i) (*k)[i].p += Vector3d(n(rng), n(rng), n(rng));
}

// the large-scale route of a redundant segment from `a` to `b`, about
// `route_mm` long: waypoints at places along the chord, offset across it.
// Loop (alpha sigmoid, gamma transverse): the offset circles once about the
// chord, so the route winds round and passes itself in depth; otherwise (N
// sigmoid, plain sag) it swings to alternate sides; `sag` biases every offset
std::vector<Corner> Route(const Vector3d& a, const Vector3d& b, double route_mm, bool loop, const Vector3d& lateral,
                          const Vector3d& sag, Rng& rng) {
  const int m = std::clamp(static_cast<int>(std::lround(route_mm / 400.0)), 1, 4);
  const Vector3d t = (b - a).normalized();
  const Vector3d e1 = (lateral - lateral.dot(t) * t).normalized(), e2 = t.cross(e1);
  std::vector<double> along;
  std::vector<Vector3d> offsets;
  std::vector<double> fillets;
  const double turns = Uniform(rng, 0.8, 1.1), phase = Uniform(rng, -0.3, 0.3);
  for (int j = 0; j < m; ++j) {
    const double u = (j + Uniform(rng, 0.3, 0.7)) / m;
    along.push_back(u);
    const double th = 2 * M_PI * turns * u + phase;
    const Vector3d off = loop ? Vector3d((1 - std::cos(th)) * e1 + std::sin(th) * e2)
                              : Vector3d((j % 2 ? -1.0 : 1.0) * Uniform(rng, 0.6, 1.0) * e1 + Uniform(rng, -0.4, 0.4) * e2);
    offsets.push_back(off + std::sin(M_PI * u) * sag);
    fillets.push_back(kGentleFilletMm);
  }
  return Meander(a, b, route_mm, along, offsets, fillets);
}

// a region of the abdomen (mm, the layout's axes)
struct Box {
  Vector3d lo, hi;
};

// appends the corners of a redundant segment (sigmoid, transverse) from the
// last corner to `b`, about `arc_mm` long with about `acute` sharp corners:
// a Route, and along each of its legs a zigzag `wiggle` times its chord long
// (1.8-2.8: each zigzag corner then turns 110-140 deg), its corners spaced
// >= kMinSpacingMm along the leg so alternate zigzag legs keep apart, its
// legs >= kMinLegMm
void AppendRedundant(const Vector3d& b, double arc_mm, int acute, bool loop, const Vector3d& lateral,
                     const Vector3d& sag, const Box& box, Rng& rng, std::vector<Corner>* k) {
  const Vector3d a = k->back().p;
  const double wiggle = Uniform(rng, 1.8, 2.8);
  const double route_mm = std::max(1.05 * (b - a).norm(), arc_mm / wiggle);
  std::vector<Vector3d> stops = {a};
  std::vector<double> stop_fillets = {0};
  // the waypoints stay in the segment's part of the abdomen; the zigzags
  // along the legs take up whatever length the clamping took off the route
  for (const Corner& c : Route(a, b, route_mm, loop, lateral, sag, rng)) {
    stops.push_back(c.p.cwiseMax(box.lo).cwiseMin(box.hi));
    stop_fillets.push_back(c.fillet_mm);
  }
  stops.push_back(b);
  double chords = 0;
  for (size_t j = 0; j + 1 < stops.size(); ++j) chords += (stops[j + 1] - stops[j]).norm();
  const double leg_wiggle = std::max(1.05, arc_mm / std::max(1.0, chords));
  // the sharp corners shared out by chord, then what a full leg cannot hold
  // handed to legs with room
  const int legs = static_cast<int>(stops.size()) - 1;
  std::vector<int> fit(legs), count(legs);
  int left = std::max(0, acute), room = 0;
  for (int j = 0; j < legs; ++j) {
    const double c = (stops[j + 1] - stops[j]).norm();
    fit[j] = std::max(1, std::min(static_cast<int>(c / kMinSpacingMm), static_cast<int>(leg_wiggle * c / kMinLegMm)) - 1);
    count[j] = std::clamp(static_cast<int>(std::lround(acute * c / chords)), 0, fit[j]);
    left -= count[j];
    room += fit[j] - count[j];
  }
  for (int j = 0; left > 0 && room > 0; j = (j + 1) % legs)
    if (count[j] < fit[j]) ++count[j], --left, --room;
  // a leg whose zigzag would swing wider than kMaxSwingMm folds more often:
  // n corners swinging A to either side take up about n 2A of extra arc; the
  // added folds are gentle (kWindFilletMm), so the acute count stays the design's
  const std::vector<int> sharp = count;
  for (int j = 0; j < legs; ++j) {
    const double c = (stops[j + 1] - stops[j]).norm(), arc = leg_wiggle * c;
    const int swing = static_cast<int>(std::ceil(std::sqrt(std::max(0.0, arc * arc - c * c)) / (2 * kMaxSwingMm)));
    count[j] = std::max(count[j], std::min(fit[j], std::max(1, swing)));
  }
  for (int j = 0; j < legs; ++j) {
    const Vector3d chord = stops[j + 1] - stops[j];
    if (j > 0) k->push_back({stops[j], stop_fillets[j]});
    const int n = count[j];
    const Vector3d across = lateral.cross(chord).norm() > 1e-3 * chord.norm() ? lateral : chord.unitOrthogonal();
    MeanderShape shape = Shape(n, false, chord, across, Vector3d::Zero(), rng);
    // the sharp corners spread evenly among the leg's n corners
    for (int i = 0; i < n; ++i)
      if ((i + 1) * sharp[j] / n == i * sharp[j] / n) shape.fillets[i] = kWindFilletMm;
    for (const Corner& c : Meander(stops[j], stops[j + 1], leg_wiggle * chord.norm(), shape.along, shape.offsets,
                                   shape.fillets))
      k->push_back(c);
  }
}

// appends the corners of a fixed segment (descending, ascending) from the
// last corner to `b`, `wind` times its chord long: two gentle corners
// swinging to alternate sides across `lateral`, or one straight midpoint
void AppendWinding(const Vector3d& b, double wind, const Vector3d& lateral, Rng& rng, std::vector<Corner>* k) {
  const Vector3d a = k->back().p;
  const Vector3d jitter(Uniform(rng, -8, 8), 0, Uniform(rng, -8, 8));
  if (wind < 1.02) {
    k->push_back({0.5 * (a + b) + jitter, 100});
    return;
  }
  MeanderShape shape = Shape(2, false, b - a, lateral, Vector3d::Zero(), rng);
  for (double& f : shape.fillets) f = kWindFilletMm;
  for (const Corner& c : Meander(a, b, wind * (b - a).norm(), shape.along, shape.offsets, shape.fillets))
    k->push_back(c);
}

// appends the corners of the rectum, from the anus to the rectosigmoid
// junction d.rectum_mm up the sacrum: three lateral flexures (the valves of
// Houston) swinging 5-14 mm (for a 150 mm rectum; in proportion to its
// length) to alternate sides, a third of the rectum apart, along the sacral
// curve. They seldom turn past 90 deg within 40 mm (11 of 40 colons): the
// first sharp turn is the sigmoid's curl (AppendCurl), which follows the
// gentle junction, as the real colons' first 60 mm turn 10-70 deg within 40
// mm (centrelines smoothed over 8 mm; ours, measured)
void AppendRectum(const Design& d, Rng& rng, std::vector<Corner>* k) {
  const double sc = d.body_scale;
  const Vector3d a = k->back().p, b = sc * Vector3d(10, d.rectum_mm, -15);
  const Vector3d sacral = sc * Vector3d(0, 0, -35);
  const double first_side = Uniform(rng, 0, 1) < 0.5 ? -1.0 : 1.0;
  for (int i = 0; i < 3; ++i) {
    const double u = (i + Uniform(rng, 0.35, 0.65)) / 3;
    const double swing_mm = (i % 2 ? -first_side : first_side) * Uniform(rng, 5, 14) * d.rectum_mm / 150;
    const Vector3d across(sc * swing_mm, 0, Uniform(rng, -8, 8));
    k->push_back({a + u * (b - a) + std::sin(M_PI * u) * sacral + across, Uniform(rng, 16, 24)});
  }
  k->push_back({b, kWindFilletMm});
}

// the corners per degree of a curl's turn: each turns about 60 deg, so its
// fillets trace the curl's radius of curvature
constexpr double kCurlCornerDeg = 60.0;
// the straight run out of a curl before the sigmoid's route turns it (mm)
constexpr double kCurlExitMm = 40.0;

// the corners of a curl from `from` heading along `t`, its first turn towards
// `towards` (a unit vector across t): see AppendCurl
std::vector<Corner> CurlCorners(const Design& d, const Vector3d& from, Vector3d t, Vector3d towards) {
  std::vector<Corner> corners;
  const int n = static_cast<int>(std::lround(d.curl_turn_deg / kCurlCornerDeg));
  if (n < 1) return corners;
  const double turn = d.curl_turn_deg * M_PI / 180 / n, twist = d.curl_twist_deg * M_PI / 180;
  const double tangent_mm = d.curl_radius_mm * std::tan(turn / 2);
  // the first fillet takes at most half its incoming leg, as every fillet does
  Vector3d p = from + 2 * tangent_mm * t;
  for (int i = 0; i < n; ++i) {
    corners.push_back({p, d.curl_radius_mm});
    const Vector3d next = std::cos(turn) * t + std::sin(turn) * towards;
    towards = (std::cos(turn) * towards - std::sin(turn) * t).normalized();
    t = next.normalized();
    towards = std::cos(twist) * towards + std::sin(twist) * t.cross(towards);
    p += (i + 1 < n ? 2 * tangent_mm : tangent_mm + kCurlExitMm) * t;
  }
  corners.push_back({p, kWindFilletMm});
  return corners;
}

// appends the curl of the proximal sigmoid from the last corner on: corners
// whose fillets meet, so the path runs on one radius of curvature through
// d.curl_turn_deg, the plane of its turn twisting d.curl_twist_deg about the
// path at each corner (a corkscrew, so the curl clears itself). On a radius
// of 20-28 mm each 40 mm of the curl turn 80-115 deg, so however far it turns
// the curl is about one acute bend, as the real colons' proximal sigmoids
// turn 90-130 deg within 40 mm over 60-140 mm of their first 250 mm
// (centrelines smoothed over 8 mm; ours, measured). Of 24 sides for its first
// turn, the curl takes the one that leaves it heading most nearly towards
// `next`, so the sigmoid's route goes on from it without another sharp turn.
void AppendCurl(const Design& d, const Vector3d& next, std::vector<Corner>* k) {
  if (k->size() < 2) return;
  const Vector3d from = k->back().p, t = (from - (*k)[k->size() - 2].p).normalized();
  const Vector3d e = t.unitOrthogonal();
  std::vector<Corner> best;
  double best_cos = -2;
  for (int i = 0; i < 24; ++i) {
    const double side = 2 * M_PI * i / 24;
    std::vector<Corner> c = CurlCorners(d, from, t, std::cos(side) * e + std::sin(side) * t.cross(e));
    if (c.size() < 2) return;
    const Vector3d out = (c.back().p - c[c.size() - 2].p).normalized();
    const double cos = out.dot((next - c.back().p).normalized());
    if (cos > best_cos) best_cos = cos, best = std::move(c);
  }
  k->insert(k->end(), best.begin(), best.end());
}

}  // namespace

double CurlArcMm(const Design& d) { return d.curl_radius_mm * d.curl_turn_deg * M_PI / 180 + kCurlExitMm; }

int TargetBends(const Design& d) {
  return std::max(0, static_cast<int>(std::lround(d.bends_per_m * d.length_mm / 1000.0)) - d.folded_bends);
}

std::vector<Corner> Layout(const Design& d, double correction_mm, int bend_change, Rng& rng, LayoutMarks* marks) {
  const double sc = d.body_scale;
  std::vector<Corner> k = {{{0, 0, 0}, 0}};
  AppendRectum(d, rng, &k);
  Jitter(&k, 6, rng);
  marks->rectosigmoid = static_cast<int>(k.size()) - 1;
  const Vector3d d0 = sc * Vector3d(115 + Uniform(rng, -15, 15), 210 + Uniform(rng, -25, 25), -10);
  AppendCurl(d, d0, &k);
  marks->curl_end = static_cast<int>(k.size()) - 1;
  const Vector3d sf = d0 + Vector3d(Uniform(rng, -10, 15), d.descending_mm, Uniform(rng, -25, 0));
  const Vector3d hf(sc * (-115 + Uniform(rng, -15, 15)), sf.y() - Uniform(rng, 0, 70), Uniform(rng, -15, 15));
  const Vector3d caecum = hf + Vector3d(Uniform(rng, -10, 10), -d.ascending_mm, Uniform(rng, -5, 20));
  // fixed parts: rectum, sigmoid curl, descending, ascending, flexure allowance
  const double fixed =
      (d.rectum_mm + 5) * sc + CurlArcMm(d) + d.descending_wind * d.descending_mm + d.ascending_wind * d.ascending_mm + 40;
  const double redundant = std::max(0.0, d.length_mm + correction_mm - fixed);
  const double sigmoid = d.sigmoid_share * redundant, transverse = redundant - sigmoid;
  // acute flexures beyond the splenic and hepatic ones and the curl (plus `bend_change`), split by arc
  const int extra = std::max(0, TargetBends(d) - 3 + bend_change);
  const int n_sig = static_cast<int>(std::lround(extra * sigmoid / std::max(1.0, redundant)));
  // the abdomen about 30 x 45 x 25 cm (left-right, cranial, anterior); the
  // sigmoid in the pelvis and lower abdomen, the transverse colon hanging
  // below its flexures
  const Box pelvis{sc * Vector3d(-140, 40, -60), sc * Vector3d(140, 330, 120)};
  AppendRedundant(d0, sigmoid, n_sig, d.sigmoid_alpha, Vector3d(-0.3, 1, 0), Vector3d(0, 0.3, 0.3), pelvis, rng, &k);
  marks->descending = static_cast<int>(k.size());
  k.push_back({d0, kGentleFilletMm});
  AppendWinding(sf, d.descending_wind, Vector3d(1, 0, 0.5), rng, &k);
  marks->splenic = static_cast<int>(k.size());
  k.push_back({sf, Uniform(rng, kAcuteFilletLoMm, kAcuteFilletHiMm)});
  const Box below{Vector3d(-150 * sc, 60 * sc, -40 * sc), Vector3d(150 * sc, std::min(sf.y(), hf.y()) - 20, 130 * sc)};
  AppendRedundant(hf, transverse, extra - n_sig, d.transverse_loop, Vector3d(0, 1, 0.3), Vector3d(0, -0.6, 0.3),
                  below, rng, &k);
  marks->hepatic = static_cast<int>(k.size());
  k.push_back({hf, Uniform(rng, kAcuteFilletLoMm, kAcuteFilletHiMm)});
  AppendWinding(caecum, d.ascending_wind, Vector3d(1, 0, 0.5), rng, &k);
  k.push_back({caecum, 0});
  return k;
}

}  // namespace colonsim::geometry::internal
