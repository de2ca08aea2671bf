// The realistic colon family: see RealisticParams in generator.h. Axes as in
// generator.cc: x the patient's left, y cranial, z anterior; millimetres.
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "colonsim/common/error.h"
#include "colonsim/geometry/generator.h"
#include "colonsim/geometry/stats.h"
#include "generator_internal.h"
#include "generator_layout.h"

namespace colonsim::geometry {
namespace {

using Eigen::Vector3d;
using internal::Corner;
using internal::Design;
using internal::Layout;
using internal::LayoutMarks;
using internal::Rng;
using internal::TargetBends;
using internal::Uniform;

// a shape is kept when its acute bends lie within the design's -1..+2; not
// every sharp corner turns past 90 deg within 40 mm, and a long winding
// segment may turn past it between corners, so draws place 2 corners fewer to
// 2 more than asked; a design that no draw meets takes, after kBestOfDraws
// draws, the valid shape nearest that band so far
constexpr int kMaxDraws = 200;
constexpr int kBestOfDraws = 24;
constexpr int kBendsBelow = 1, kBendsAbove = 2;
int BendChange(int draw) { return std::array{0, 1, 2, -1, -2}[draw % 5]; }
// how far `bends` lies outside the band about `target` (0: inside)
int BendMiss(int bends, int target) {
  return std::max({0, target - kBendsBelow - bends, bends - target - kBendsAbove});
}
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

Design Draw(const RealisticParams& p, Rng& rng) {
  Design d;
  d.length_mm = DrawLength(p, rng);
  d.bends_per_m = Uniform(rng, p.bends_per_m_lo, p.bends_per_m_hi);
  // a short colon lies in a small body: below 1200 mm the frame (rectum,
  // descending, ascending, the bays) shrinks with the length, to 0.75 at 700
  // mm, else the fixed parts alone would keep every colon over about 1000 mm
  // (ours: ct00060, from ordinary CT, measures 1046 mm)
  d.body_scale = Uniform(rng, 0.85, 1.0) * std::clamp(0.75 + 0.25 * (d.length_mm - 700) / 500, 0.75, 1.0);
  d.descending_mm = d.body_scale * Uniform(rng, 170, 250);
  d.ascending_mm = d.body_scale * Uniform(rng, 180, 260);
  d.descending_wind = Uniform(rng, 1.0, 1.5);
  d.ascending_wind = Uniform(rng, 1.0, 1.5);
  d.rectum_mm = Uniform(rng, 100, 150);
  // the proximal sigmoid's curl (AppendCurl): 120-300 deg on a radius of
  // 20-28 mm (on 18-26 mm insufflation made one of six colons' wall cross
  // itself), twisting
  // 10-35 deg per corner either way (ours: along centrelines smoothed over 8
  // mm the real colons' first 300 mm turn 600-680 deg, the family's without
  // a curl 380-540)
  d.curl_turn_deg = Uniform(rng, 120, 300);
  d.curl_radius_mm = Uniform(rng, 20, 28);
  d.curl_twist_deg = (Uniform(rng, 0, 1) < 0.5 ? -1 : 1) * Uniform(rng, 10, 35);
  // a short colon has little to spare: the winding takes at most what keeps
  // the fixed parts (rectum, curl, descending, ascending) within 75% of its length
  const double base_mm =
      (d.rectum_mm + 5) * d.body_scale + internal::CurlArcMm(d) + d.descending_mm + d.ascending_mm + 40;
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

// the path with its local kinks: small sinusoidal displacements across the
// tangent, faded in and out over the first and last 60 mm and over 30 mm
// either side of the sigmoid's curl (arc `curl_from_mm` to `curl_to_mm`),
// which keeps its one radius and so stays one acute bend
std::vector<Vector3d> AddKinks(const Centerline& c, const Design& d, double curl_from_mm, double curl_to_mm) {
  std::vector<Vector3d> out;
  const double len = c.length_mm();
  for (double s = 0; s <= len; s += 1.0) {
    const Vector3d t = c.TangentAt(s);
    const double curl = internal::Smoothstep(curl_from_mm - 30, curl_from_mm, s) *
                        (1 - internal::Smoothstep(curl_to_mm, curl_to_mm + 30, s));
    const double fade = internal::Smoothstep(0, 60, s) * internal::Smoothstep(0, 60, len - s) * (1 - curl);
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
// relaxed, its passes pushed apart to a lumen of d.pass_radius_mm each
// and clearance_mm between them; laid out again with its length corrected
// (secant steps on the correction) until within 2% of the design's, the
// closest of six passes kept. `rng` ends where the draw's layout left it.
Path TracePath(const Design& d, int draw, const RealisticParams& params, Rng& rng) {
  const double min_bend_mm = (params.bend_radius_mm + 2.0) / internal::kBendRadiusShare;
  const double gap_mm = 2 * d.pass_radius_mm + params.clearance_mm;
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
    const double curl_from_mm = path.corner_arc_mm[path.marks.rectosigmoid];
    const double curl_to_mm = path.corner_arc_mm[path.marks.curl_end];
    const Centerline relaxed(internal::RelaxTightBends(AddKinks(smooth, d, curl_from_mm, curl_to_mm), min_bend_mm));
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

// the rectosigmoid's sack: the outer wall of the curl's first bend (arc
// sigmoid + 20 mm) bulges out by a depth drawn from its own stream of the
// seed, most on the side facing away from the bend's centre (as the square
// of the cosine), faded in over the 40 mm before the bend and out over the
// 30 mm after it, never nearer another pass's wall than clearance_mm. A
// swept lumen stays within kBendRadiusShare of the bend's radius; the sack
// is wider than the bend is tight, as ct00060's first sharp bend (124-132
// deg within 40 mm) lies in a chamber of median wall distance 34-36 mm,
// about twice its radius of curvature
void BulgeSack(const RealisticParams& p, ColonModel& model) {
  // vertices this far apart along the colon lie on other passes of it
  constexpr double kOtherPassMm = 120;
  Rng rng(p.seed * 0x9E3779B97F4A7C15ull + 31);
  const double depth_mm = Uniform(rng, p.sack_depth_lo_mm, p.sack_depth_hi_mm);
  const Centerline& cl = model.centerline;
  const double bend_mm = model.landmarks[1].arc_mm + 20;
  const Vector3d inward = cl.TangentAt(bend_mm + 5) - cl.TangentAt(bend_mm - 5);
  if (inward.norm() < 1e-6) return;
  const Vector3d outer = -inward.normalized();
  const std::vector<Eigen::Vector3f> rest = model.mesh.vertices_mm;
  for (size_t v = 0; v < rest.size(); ++v) {
    const double s = model.vertex_arc_mm[v];
    const double w = internal::Smoothstep(bend_mm - 50, bend_mm - 10, s) *
                     (1 - internal::Smoothstep(bend_mm + 10, bend_mm + 40, s));
    if (w <= 0) continue;
    const Vector3d c = cl.PointAt(s), t = cl.TangentAt(s);
    const Vector3d out = rest[v].cast<double>() - c;
    const double r = out.norm();
    Vector3d away = outer - outer.dot(t) * t;
    if (r < 1e-6 || away.norm() < 1e-6) continue;
    away.normalize();
    const double along = std::max(0.0, out.dot(away) / r);
    double bulge_mm = depth_mm * w * along * along;
    if (bulge_mm <= 0) continue;
    // never nearer another pass's wall than the clearance
    double gap_mm = std::numeric_limits<double>::infinity();
    for (size_t u = 0; u < rest.size(); ++u)
      if (std::abs(model.vertex_arc_mm[u] - s) > kOtherPassMm)
        gap_mm = std::min(gap_mm, static_cast<double>((rest[u] - rest[v]).norm()));
    bulge_mm = std::min(bulge_mm, std::max(0.0, gap_mm - p.clearance_mm));
    model.mesh.vertices_mm[v] = (c + out + bulge_mm * (out / r)).cast<float>();
  }
  FinalizeColon(model);
}

// the colon of a candidate: the lumen swept along its centreline, its ends
// closed, insufflated, its rectosigmoid sack bulged out, its collapsed
// stretches narrowed and folded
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
  BulgeSack(params, model);
  internal::CollapseStretches(params, model);
  return model;
}

}  // namespace

ColonModel GenerateRealisticColon(const RealisticParams& params, const std::string& name) {
  if (params.ring_vertices < 8 || params.ring_step_mm < 1 || params.ring_step_mm > 10)
    throw Error("realistic colon generator: ring_vertices must be >= 8 and ring_step_mm in [1, 10]");
  if (!(params.length_lo_mm >= 600 && params.length_hi_mm >= params.length_lo_mm && params.length_hi_mm <= 4000))
    throw Error("realistic colon generator: length range must lie in [600, 4000] mm, lo <= hi");
  if (!(params.pass_radius_lo_mm >= params.min_radius_mm && params.pass_radius_hi_mm >= params.pass_radius_lo_mm))
    throw Error("realistic colon generator: pass radius range must lie above min_radius_mm, lo <= hi");
  if (!(params.collapsed_stretches_hi >= 0 && params.collapsed_length_lo_mm >= 10 &&
        params.collapsed_length_hi_mm >= params.collapsed_length_lo_mm && params.collapsed_length_hi_mm <= 300 &&
        params.collapsed_radius_lo_mm >= 3 && params.collapsed_radius_hi_mm >= params.collapsed_radius_lo_mm &&
        params.collapsed_flattening_hi >= 0 && params.collapsed_flattening_hi < 0.5 &&
        params.collapsed_fold_deg_hi >= 0 && params.collapsed_fold_deg_hi <= 75 && params.sack_depth_lo_mm >= 0 &&
        params.sack_depth_hi_mm >= params.sack_depth_lo_mm && params.sack_depth_hi_mm <= 30))
    throw Error("realistic colon generator: collapsed stretches need a count >= 0, length 10-300 mm, radius >= 3 mm "
                "(lo <= hi each), flattening in [0, 0.5) and a fold of 0-75 deg; the sack 0-30 mm deep, lo <= hi");
  Rng rng(params.seed * 0xD1B54A32D192ED03ull + 7);
  // the design (length, flexure rate, radii, folds) is drawn once; a shape
  // that fails is drawn again with the same design, so the accepted colons
  // keep the design's distribution
  Design d = Draw(params, rng);
  d.tube.lobes = DrawLobes(params.seed);
  d.folded_bends = internal::AcutelyFoldedStretches(params);
  // from its own stream, so the path does not depend on the range
  Rng pass_rng(params.seed * 0x9E3779B97F4A7C15ull + 17);
  d.pass_radius_mm = Uniform(pass_rng, params.pass_radius_lo_mm, params.pass_radius_hi_mm);
  const int target = TargetBends(d);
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
      if (best.acute_bends < 0 || BendMiss(shape.acute_bends, target) < BendMiss(best.acute_bends, target))
        best = std::move(shape);
    }
    if (best.acute_bends >= 0 && (BendMiss(best.acute_bends, target) == 0 || draw + 1 >= kBestOfDraws))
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
