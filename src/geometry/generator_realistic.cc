// The realistic colon family: see RealisticParams in generator.h. Axes as in
// generator.cc: x the patient's left, y cranial, z anterior; millimetres.
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <random>

#include "colonsim/common/error.h"
#include "colonsim/geometry/generator.h"
#include "colonsim/geometry/stats.h"
#include "generator_internal.h"

namespace colonsim::geometry {
namespace {

using Eigen::Vector3d;
using internal::Corner;
using Rng = std::mt19937_64;

// a shape is kept when its acute bends reach the design's less one; not every
// sharp corner turns past 90 deg within 40 mm, so draws place 0-2 corners
// more than asked; a design whose flexures do not all fit takes, after
// kBestOfDraws draws, the valid shape with the most acute bends so far
constexpr int kMaxDraws = 200;
constexpr int kBestOfDraws = 24;
int BendChange(int draw) { return draw % 3; }
// fillet radius of a sharp flexure: tight enough to turn > 90 deg within 40
// mm (40 / 22 rad = 104 deg), wide enough for a lumen of min_radius_mm inside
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
// the whole centreline fits an abdomen and pelvis this large along each axis
// (mm: left-right, cranio-caudal anus to diaphragm, antero-posterior; adult
// abdominal cavity about 30-35 x 45 x 25 cm, Gray's Anatomy, plus the lumen)
constexpr double kAbdomenSpanMm[3] = {400.0, 500.0, 320.0};

// the length populations (mm): CT colonography, computed centreline, Utano et
// al. 2021 (150.3 +- 18.5 cm) and insufflated, Khashab et al. 2009 (189.5 +-
// 26.3 cm), even odds; ordinary CT, collapsed colon not stretched by gas:
// Madiba & Haffajee 2009 barium enemas, median 133 cm, log-sd 0.22 so that
// its 88-262 cm range spans about +-2.5 sd
constexpr double kUtanoMeanMm = 1503.0, kUtanoSdMm = 185.0;
constexpr double kKhashabMeanMm = 1895.0, kKhashabSdMm = 263.0;
constexpr double kCollapsedMedianMm = 1330.0, kCollapsedLogSd = 0.22;

// the eight segments (as generator.cc names them): rest radius range (mm,
// insufflated CT colonography: caecum widest, sigmoid narrowest; diameters
// about 3.5-7.5 cm) and whether it has haustra
struct SegmentAnatomy {
  const char* name;
  double radius_lo_mm, radius_hi_mm;
  bool haustra;
};
constexpr SegmentAnatomy kAnatomy[] = {
    {"rectum", 22, 30, false},         {"sigmoid", 17, 24, true},    {"descending", 18, 26, true},
    {"splenic_flexure", 18, 26, true}, {"transverse", 20, 30, true}, {"hepatic_flexure", 20, 28, true},
    {"ascending", 22, 32, true},       {"caecum", 26, 36, true},
};
constexpr int kSegments = static_cast<int>(std::size(kAnatomy));
static_assert(kSegments == internal::kLumenSegments);

double Uniform(Rng& rng, double lo, double hi) { return std::uniform_real_distribution<double>(lo, hi)(rng); }

// the colon's length: with odds `coverage_share` evenly over the design
// range (a family to train on covers the tails, where a test colon such as
// ct00020, beyond Khashab's 90th percentile, may lie); else from the
// populations, collapsed (ordinary CT) with odds `collapsed_share`, else
// insufflated (CT colonography), redrawn until inside the design range
double DrawLength(const RealisticParams& p, Rng& rng) {
  std::normal_distribution<double> n(0, 1);
  if (Uniform(rng, 0, 1) < p.coverage_share) return Uniform(rng, p.length_lo_mm, p.length_hi_mm);
  const bool collapsed = Uniform(rng, 0, 1) < p.collapsed_share;
  const bool khashab = Uniform(rng, 0, 1) < 0.5;
  for (int k = 0; k < 100; ++k) {
    const double z = n(rng);
    const double mm = collapsed ? kCollapsedMedianMm * std::exp(kCollapsedLogSd * z)
                                : (khashab ? kKhashabMeanMm + kKhashabSdMm * z : kUtanoMeanMm + kUtanoSdMm * z);
    if (mm >= p.length_lo_mm && mm <= p.length_hi_mm) return mm;
  }
  return 0.5 * (p.length_lo_mm + p.length_hi_mm);
}

// what one seed draws before the path is built
struct Design {
  double length_mm, bends_per_m;
  // Gray's Anatomy: descending about 25 cm; ascending 12-20 cm plus a 6 cm
  // caecum (the chords between their flexures)
  double descending_mm, ascending_mm;
  // arc over chord of the descending and ascending colons: retroperitoneal,
  // mostly straight, winding over the psoas and kidneys (1.0-1.5, ours)
  double descending_wind, ascending_wind;
  // the abdomen's size, independent of the colon's length (adult abdominal
  // widths vary by about 15%, ours): a long colon folds into the same frame
  double body_scale;
  double sigmoid_share;                // of the redundant length, the rest goes to the transverse
  bool sigmoid_alpha, transverse_loop;  // loop styles: alpha / N sigmoid, gamma loop / plain sag
  internal::LumenDesign tube;
  std::array<double, 3> kink_amplitude_mm, kink_wavelength_mm, kink_phase;
  std::array<Vector3d, 3> kink_direction;
};

Design Draw(const RealisticParams& p, Rng& rng) {
  Design d;
  d.length_mm = DrawLength(p, rng);
  d.bends_per_m = Uniform(rng, p.bends_per_m_lo, p.bends_per_m_hi);
  d.body_scale = Uniform(rng, 0.85, 1.0);
  d.descending_mm = d.body_scale * Uniform(rng, 170, 250);
  d.ascending_mm = d.body_scale * Uniform(rng, 180, 260);
  d.descending_wind = Uniform(rng, 1.0, 1.5);
  d.ascending_wind = Uniform(rng, 1.0, 1.5);
  // a short colon has little to spare: the winding takes at most what keeps
  // the fixed parts (rectum, descending, ascending) within 75% of its length
  const double base_mm = 155 * d.body_scale + d.descending_mm + d.ascending_mm + 40;
  const double wind_mm = (d.descending_wind - 1) * d.descending_mm + (d.ascending_wind - 1) * d.ascending_mm;
  const double keep = std::clamp((0.75 * d.length_mm - base_mm) / std::max(1.0, wind_mm), 0.0, 1.0);
  d.descending_wind = 1 + keep * (d.descending_wind - 1);
  d.ascending_wind = 1 + keep * (d.ascending_wind - 1);
  d.sigmoid_share = Uniform(rng, 0.35, 0.65);
  // route styles (ours): an N-shaped sigmoid in 70%, looped in 30% (the
  // N-sigmoid is the commonest loop at colonoscopy, 79%); the transverse
  // colon plainly sagging or looped, even odds
  d.sigmoid_alpha = Uniform(rng, 0, 1) < 0.3;
  d.transverse_loop = Uniform(rng, 0, 1) < 0.5;
  for (int k = 0; k < kSegments; ++k) {
    d.tube.radius_mm[k] = Uniform(rng, kAnatomy[k].radius_lo_mm, kAnatomy[k].radius_hi_mm);
    d.tube.fold_spacing_mm[k] = kAnatomy[k].haustra ? Uniform(rng, p.fold_spacing_lo_mm, p.fold_spacing_hi_mm) : 0.0;
  }
  d.tube.fold_depth_mm = Uniform(rng, p.fold_depth_lo_mm, p.fold_depth_hi_mm);
  std::normal_distribution<double> n(0, 1);
  for (int c = 0; c < 3; ++c) {
    // two kinks at 20-100 mm (the wavelengths of local kinks and sharp
    // flexures), one at 100-150 mm
    d.kink_wavelength_mm[c] = c < 2 ? Uniform(rng, 20, 100) : Uniform(rng, 100, 150);
    // curvature of a kink A (2 pi / wavelength)^2 kept under 1 / 45 mm: the
    // lumen keeps most of its radius on the inner side (kBendRadiusShare)
    const double k = 2 * M_PI / d.kink_wavelength_mm[c];
    d.kink_amplitude_mm[c] = Uniform(rng, 0.3, 1) * std::min(p.kink_amplitude_mm, 1.0 / (45.0 * k * k));
    d.kink_phase[c] = Uniform(rng, 0, 2 * M_PI);
    d.kink_direction[c] = Vector3d(n(rng), n(rng), n(rng)).normalized();
  }
  return d;
}

// the cross-section's harmonics, from their own stream of the seed so the
// path a seed draws does not depend on them. Shares up to 0.3 (off-centre),
// 0.5 (flattened) and 0.3 (triangular): insufflated CT colons are seldom
// round, flattened against the spine, triangular between the taeniae,
// their lumen off the centreline at folds and bends (ours, from the three
// real colons' views); each swings over 80-300 mm and turns once per
// 150-600 mm either way
std::array<internal::Lobe, internal::kLobes> DrawLobes(uint64_t seed) {
  constexpr double kShareHi[internal::kLobes] = {0.3, 0.5, 0.3};
  Rng rng(seed * 0x9E3779B97F4A7C15ull + 11);
  std::array<internal::Lobe, internal::kLobes> lobes;
  for (int m = 0; m < internal::kLobes; ++m) {
    internal::Lobe& l = lobes[m];
    l.share = Uniform(rng, 0.3, 1.0) * kShareHi[m];
    l.amp_wavelength_mm = Uniform(rng, 80, 300);
    l.amp_phase = Uniform(rng, 0, 2 * M_PI);
    l.turn_wavelength_mm = (Uniform(rng, 0, 1) < 0.5 ? -1 : 1) * Uniform(rng, 150, 600);
    l.angle0 = Uniform(rng, 0, 2 * M_PI);
  }
  return lobes;
}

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

// where the layout's landmarks sit: indices into the corner list
struct LayoutMarks {
  int rectosigmoid = 0, descending = 0, splenic = 0, hepatic = 0;
};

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
// junction about 150 mm up the sacrum: three lateral flexures (the valves of
// Houston) swinging 12-28 mm to alternate sides, about 50 mm apart, along the
// sacral curve, so the rectum turns 25-100 deg in every 40 mm as the three
// real colons' first 150 mm do (20-130 deg; ours, measured); the junction
// itself is a sharp flexure
void AppendRectum(double sc, Rng& rng, std::vector<Corner>* k) {
  const Vector3d a = k->back().p, b = sc * Vector3d(10, 150, -15);
  const Vector3d sacral = sc * Vector3d(0, 0, -35);
  const double first_side = Uniform(rng, 0, 1) < 0.5 ? -1.0 : 1.0;
  for (int i = 0; i < 3; ++i) {
    const double u = (i + Uniform(rng, 0.35, 0.65)) / 3;
    const double swing_mm = (i % 2 ? -first_side : first_side) * Uniform(rng, 8, 22);
    const Vector3d across(sc * swing_mm, 0, Uniform(rng, -8, 8));
    k->push_back({a + u * (b - a) + std::sin(M_PI * u) * sacral + across, Uniform(rng, 16, 24)});
  }
  k->push_back({b, kWindFilletMm});
}

// the acute bends a design asks for: its flexure rate over its length
int TargetBends(const Design& d) { return static_cast<int>(std::lround(d.bends_per_m * d.length_mm / 1000.0)); }

std::vector<Corner> Layout(const Design& d, double correction_mm, int bend_change, Rng& rng, LayoutMarks* marks) {
  const double sc = d.body_scale;
  std::vector<Corner> k = {{{0, 0, 0}, 0}};
  AppendRectum(sc, rng, &k);
  Jitter(&k, 6, rng);
  marks->rectosigmoid = static_cast<int>(k.size()) - 1;
  const Vector3d d0 = sc * Vector3d(115 + Uniform(rng, -15, 15), 210 + Uniform(rng, -25, 25), -10);
  const Vector3d sf = d0 + Vector3d(Uniform(rng, -10, 15), d.descending_mm, Uniform(rng, -25, 0));
  const Vector3d hf(sc * (-115 + Uniform(rng, -15, 15)), sf.y() - Uniform(rng, 0, 70), Uniform(rng, -15, 15));
  const Vector3d caecum = hf + Vector3d(Uniform(rng, -10, 10), -d.ascending_mm, Uniform(rng, -5, 20));
  // fixed parts: rectum (~155 mm), descending, ascending, flexure allowance
  const double fixed = 155 * sc + d.descending_wind * d.descending_mm + d.ascending_wind * d.ascending_mm + 40;
  const double redundant = std::max(0.0, d.length_mm + correction_mm - fixed);
  const double sigmoid = d.sigmoid_share * redundant, transverse = redundant - sigmoid;
  // acute flexures beyond the splenic and hepatic ones (plus `bend_change`), split by arc
  const int extra = std::max(0, TargetBends(d) - 2 + bend_change);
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

// the path with its local kinks: small sinusoidal displacements across the
// tangent, faded in and out over the first and last 60 mm
std::vector<Vector3d> AddKinks(const Centerline& c, const Design& d) {
  std::vector<Vector3d> out;
  const double len = c.length_mm();
  for (double s = 0; s <= len; s += 1.0) {
    const Vector3d t = c.TangentAt(s);
    const double fade = internal::Smoothstep(0, 60, s) * internal::Smoothstep(0, 60, len - s);
    Vector3d p = c.PointAt(s);
    for (int k = 0; k < 3; ++k) {
      const Vector3d across = d.kink_direction[k] - d.kink_direction[k].dot(t) * t;
      p += fade * d.kink_amplitude_mm[k] * std::sin(2 * M_PI * s / d.kink_wavelength_mm[k] + d.kink_phase[k]) * across;
    }
    out.push_back(p);
  }
  return out;
}

std::vector<Landmark> Landmarks(const std::vector<double>& corner_arc, const LayoutMarks& m, double len) {
  return {
      {"rectum", 0.0},
      {"sigmoid", corner_arc[m.rectosigmoid] - 20},
      {"descending", corner_arc[m.descending]},
      {"splenic_flexure", corner_arc[m.splenic] - 30},
      {"transverse", corner_arc[m.splenic] + 30},
      {"hepatic_flexure", corner_arc[m.hepatic] - 30},
      {"ascending", corner_arc[m.hepatic] + 30},
      {"caecum", len - 70},
  };
}

// whether the centreline fits the abdomen (kAbdomenSpanMm along each axis)
bool FitsAbdomen(const Centerline& c) {
  Vector3d lo = c.PointAt(0), hi = lo;
  for (double s = 0; s <= c.length_mm(); s += 5.0) {
    lo = lo.cwiseMin(c.PointAt(s));
    hi = hi.cwiseMax(c.PointAt(s));
  }
  for (int a = 0; a < 3; ++a)
    if (hi[a] - lo[a] > kAbdomenSpanMm[a]) return false;
  return true;
}

bool Increasing(const std::vector<Landmark>& marks, double len) {
  for (size_t i = 1; i < marks.size(); ++i)
    if (!(marks[i].arc_mm > marks[i - 1].arc_mm + 20)) return false;
  return marks.back().arc_mm < len;
}

// a drawn path: its centreline, each layout corner's arc along it, the landmarks' corners
struct Path {
  Centerline centerline;
  std::vector<double> corner_arc_mm;
  LayoutMarks marks;
};

// the path of one draw: the layout filleted, kinked, its tight bends
// relaxed, its passes pushed apart to a lumen of pass_radius_mm each
// and clearance_mm between them; laid out again with its length corrected
// (secant steps on the correction) until within 2% of the design's, the
// closest of six passes kept. `rng` ends where the draw's layout left it.
Path TracePath(const Design& d, int draw, const RealisticParams& params, Rng& rng) {
  const double min_bend_mm = (params.min_radius_mm + 2.0) / internal::kBendRadiusShare;
  const double gap_mm = 2 * params.pass_radius_mm + params.clearance_mm;
  // as BuildLumenProfile pairs stations: 1.2 pi times a 20 mm lumen radius
  const double exclusion_mm = 1.2 * M_PI * 20.0;
  const Rng start = rng;
  Path best;
  Rng best_rng = rng;
  double best_short = std::numeric_limits<double>::infinity();
  double correction_mm = 0, last_correction_mm = 0, last_short_mm = 0;
  for (int pass = 0; pass < 6; ++pass) {
    rng = start;
    Path path;
    const std::vector<Corner> layout = Layout(d, correction_mm, BendChange(draw), rng, &path.marks);
    const Centerline smooth(internal::Resample(internal::FilletPath(layout, &path.corner_arc_mm), 1.0));
    const Centerline relaxed(internal::RelaxTightBends(AddKinks(smooth, d), min_bend_mm));
    // relaxing and separating change the path locally: each corner is found
    // again where the relaxed path passes nearest it, and separating keeps arcs
    internal::FollowArcs(smooth, relaxed, &path.corner_arc_mm);
    const Centerline separated(internal::SeparatePasses(relaxed.points_mm(), gap_mm, exclusion_mm));
    path.centerline = Centerline(internal::RelaxTightBends(separated.points_mm(), min_bend_mm));
    internal::FollowArcs(separated, path.centerline, &path.corner_arc_mm);
    const double short_mm = d.length_mm - path.centerline.length_mm();
    if (std::abs(short_mm) < std::abs(best_short)) best_short = short_mm, best = path, best_rng = rng;
    if (std::abs(short_mm) < 0.02 * d.length_mm) break;
    // mm of path gained per mm of correction, from the last two passes (1 at first)
    const double gain = pass == 0 ? 1.0
                                  : std::clamp((last_short_mm - short_mm) / (correction_mm - last_correction_mm), 0.3, 3.0);
    last_correction_mm = correction_mm, last_short_mm = short_mm;
    correction_mm += short_mm / gain;
  }
  rng = best_rng;
  return best;
}

// a valid shape of the colon: its path, landmarks, lumen and acute bends (-1: none yet)
struct Candidate {
  Path path;
  std::vector<Landmark> marks;
  internal::LumenProfile profile;
  int acute_bends = -1;
};

// the colon of a candidate: the lumen swept along its centreline, its ends closed
ColonModel Build(const Candidate& s, const RealisticParams& params, const std::string& name) {
  const Centerline& cl = s.path.centerline;
  ColonModel model;
  model.name = name;
  model.centerline = cl;
  model.landmarks = s.marks;
  const Vector3d last_normal = internal::SweepLumen(cl, s.profile, params.ring_step_mm, params.ring_vertices, &model.mesh);
  const int rings = static_cast<int>(std::floor(cl.length_mm() / params.ring_step_mm)) + 1;
  internal::CloseEnds(cl, rings, params.ring_vertices, s.profile.radius_mm.back(), last_normal, &model.mesh);
  FinalizeColon(model);
  Insufflate(model, params.insufflation);
  return model;
}

}  // namespace

ColonModel GenerateRealisticColon(const RealisticParams& params, const std::string& name) {
  if (params.ring_vertices < 8 || params.ring_step_mm < 1 || params.ring_step_mm > 10)
    throw Error("realistic colon generator: ring_vertices must be >= 8 and ring_step_mm in [1, 10]");
  if (!(params.length_lo_mm >= 600 && params.length_hi_mm >= params.length_lo_mm && params.length_hi_mm <= 4000))
    throw Error("realistic colon generator: length range must lie in [600, 4000] mm, lo <= hi");
  Rng rng(params.seed * 0xD1B54A32D192ED03ull + 7);
  // the design (length, flexure rate, radii, folds) is drawn once; a shape
  // that fails is drawn again with the same design, so the accepted colons
  // keep the design's distribution
  Design d = Draw(params, rng);
  d.tube.lobes = DrawLobes(params.seed);
  Candidate best;
  for (int draw = 0; draw < kMaxDraws; ++draw) {
    Candidate shape;
    shape.path = TracePath(d, draw, params, rng);
    const Centerline& cl = shape.path.centerline;
    const double len = cl.length_mm();
    shape.marks = Landmarks(shape.path.corner_arc_mm, shape.path.marks, len);
    if (Increasing(shape.marks, len) && FitsAbdomen(cl) &&
        internal::BuildLumenProfile(cl, shape.marks, d.tube, params.min_radius_mm, params.clearance_mm,
                                    &shape.profile)) {
      shape.acute_bends = CountAcuteBends(cl);
      if (shape.acute_bends > best.acute_bends) best = std::move(shape);
    }
    if (best.acute_bends >= TargetBends(d) - 1 || (draw + 1 >= kBestOfDraws && best.acute_bends >= 0))
      return Build(best, params, name);
  }
  throw Error("realistic colon generator: no valid colon for seed " + std::to_string(params.seed) + " in " +
              std::to_string(kMaxDraws) + " draws (widen the ranges or lower min_radius_mm)");
}

bool ParseGeneratedSpec(const std::string& spec, uint64_t* seed) {
  const std::string prefix = "gen:realistic:";
  if (spec.rfind("gen:", 0) != 0) return false;
  const std::string digits = spec.substr(std::min(spec.size(), prefix.size()));
  if (spec.rfind(prefix, 0) != 0 || digits.empty() || digits.size() > 18 ||
      digits.find_first_not_of("0123456789") != std::string::npos)
    throw Error("colon '" + spec + "': a generated colon is gen:realistic:SEED (SEED up to 18 digits, e.g. gen:realistic:7)");
  *seed = std::stoull(digits);
  return true;
}

}  // namespace colonsim::geometry
