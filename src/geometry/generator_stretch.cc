// The realistic family's collapsed stretches: see RealisticParams in
// generator.h and CollapseStretches in generator_internal.h.
#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "colonsim/geometry/generator.h"
#include "generator_internal.h"
#include "generator_layout.h"

namespace colonsim::geometry::internal {
namespace {

using Eigen::Vector3d;

constexpr double kRampMm = 15.0;  // a stretch narrows and folds in over this arc at either end
constexpr double kFoldRadiusMm = 10.0;  // a folded lumen turns at this radius of curvature or tighter (ours: ct00090's 9 mm)
constexpr double kMeanBinMm = 2.0;      // the wall's mean distance is taken per this much arc
constexpr int kMeanHalfBins = 10;       // over +-20 mm: longer than a haustrum, so a fold lies below it

// one collapsed stretch: its full narrowing over arc from_mm..to_mm, the wall
// capped at radius_mm (x 1 -+ flattening front-back / sideways); its lumen
// folded to and fro along `fold_direction` (off the tangent), its axis
// turning up to fold_deg either side of the centreline, once per
// fold_wavelength_mm (30-45 mm: a haustrum or two)
struct Stretch {
  double from_mm, to_mm, radius_mm, flattening;
  double fold_deg, fold_wavelength_mm;
  Vector3d fold_direction;
};

// 1 over from..to, ramps of kRampMm either end, 0 beyond
double Weight(const Stretch& k, double s) {
  return Smoothstep(k.from_mm - kRampMm, k.from_mm, s) * (1 - Smoothstep(k.to_mm, k.to_mm + kRampMm, s));
}

// a colon's stretches and their folds come from their own streams of the
// seed, so the path and the lumen a seed draws do not depend on them, nor
// their places and widths on the folding
Rng StretchRng(const RealisticParams& p) { return Rng(p.seed * 0x9E3779B97F4A7C15ull + 23); }
Rng FoldRng(const RealisticParams& p) { return Rng(p.seed * 0x9E3779B97F4A7C15ull + 29); }

// the number of stretches, 0..collapsed_stretches_hi evenly
int DrawCount(const RealisticParams& p, Rng& rng) {
  return static_cast<int>(std::floor(Uniform(rng, 0, p.collapsed_stretches_hi + 1 - 1e-9)));
}

// a stretch's fold: its angle, wavelength and direction (`normal` kept
// across a colon's stretches, as it caches every second draw)
void DrawFold(const RealisticParams& p, Rng& fold_rng, std::normal_distribution<double>& normal, Stretch* s) {
  s->fold_deg = Uniform(fold_rng, 0.6, 1) * p.collapsed_fold_deg_hi;
  s->fold_wavelength_mm = Uniform(fold_rng, 30, 45);
  s->fold_direction = Vector3d(normal(fold_rng), normal(fold_rng), normal(fold_rng)).normalized();
}

// the collapsed stretches of a colon: the first in the sigmoid, the others
// anywhere from the sigmoid to the ascending colon (`marks` in the order
// Landmarks gives them: 1 sigmoid, 2 descending, 7 caecum)
std::vector<Stretch> DrawStretches(const RealisticParams& p, const std::vector<Landmark>& marks) {
  Rng rng = StretchRng(p), fold_rng = FoldRng(p);
  std::normal_distribution<double> normal(0, 1);
  const int count = DrawCount(p, rng);
  std::vector<Stretch> out;
  for (int k = 0; k < count; ++k) {
    Stretch s;
    const double len = Uniform(rng, p.collapsed_length_lo_mm, p.collapsed_length_hi_mm);
    const double lo = marks[1].arc_mm + 15, hi = (k == 0 ? marks[2].arc_mm : marks[7].arc_mm - 100) - len - 15;
    s.from_mm = Uniform(rng, lo, std::max(lo, hi));
    s.to_mm = s.from_mm + len;
    s.radius_mm = Uniform(rng, p.collapsed_radius_lo_mm, p.collapsed_radius_hi_mm);
    s.flattening = Uniform(rng, 0, p.collapsed_flattening_hi);
    DrawFold(p, fold_rng, normal, &s);
    out.push_back(s);
  }
  return out;
}

// the mean distance of the wall from the centreline per kMeanBinMm of arc,
// over the +-kMeanHalfBins bins around it
std::vector<double> MeanWallRadius(const ColonModel& model) {
  const int bins = static_cast<int>(model.centerline.length_mm() / kMeanBinMm) + 1;
  std::vector<double> sum(bins, 0.0), count(bins, 0.0);
  for (size_t v = 0; v < model.mesh.vertices_mm.size(); ++v) {
    const double s = model.vertex_arc_mm[v];
    const int b = std::clamp(static_cast<int>(s / kMeanBinMm), 0, bins - 1);
    sum[b] += (model.mesh.vertices_mm[v].cast<double>() - model.centerline.PointAt(s)).norm();
    count[b] += 1;
  }
  std::vector<double> mean(bins, 0.0);
  for (int b = 0; b < bins; ++b) {
    double s = 0, n = 0;
    for (int k = std::max(0, b - kMeanHalfBins); k <= std::min(bins - 1, b + kMeanHalfBins); ++k)
      s += sum[k], n += count[k];
    mean[b] = n > 0 ? s / n : 0.0;
  }
  return mean;
}

double MeanAt(const std::vector<double>& mean_mm, double s) {
  return mean_mm[std::clamp(static_cast<int>(s / kMeanBinMm), 0, static_cast<int>(mean_mm.size()) - 1)];
}

// the stretch's sideways offset of the lumen per 1 mm of arc over its
// window from_mm - kRampMm on: the axis's angle to the centreline swings
// between +-fold_deg as a cosine of the arc, clipped so that where it swings
// it turns at a radius of curvature of kFoldRadiusMm (a plain cosine where
// that would not reach fold_deg: tighter, 4-10 mm for the folds drawn), its
// weight ramped in and out; integrated, less the drift the ramps leave
// (spread by the weight), so the offset starts and ends at 0; scaled down to
// the room the wall's mean distance leaves beside the narrowed lumen
std::vector<double> FoldOffsets(const Stretch& k, const std::vector<double>& mean_mm) {
  const double s0 = k.from_mm - kRampMm;
  const int n = static_cast<int>(k.to_mm + kRampMm - s0) + 1;
  const double theta = k.fold_deg * M_PI / 180, wave = 2 * M_PI / k.fold_wavelength_mm;
  // the clipped swing turns at theta * gain * wave = 1 / kFoldRadiusMm, a plain cosine's at theta * wave
  const double gain = std::max(1.0, 1.0 / (kFoldRadiusMm * theta * wave + 1e-12));
  std::vector<double> y(n, 0.0), weight_share(n, 0.0);
  for (int i = 1; i < n; ++i) {
    const double s = s0 + i, w = Weight(k, s);
    const double angle = theta * w * std::clamp(gain * std::cos(wave * (s - k.from_mm)), -1.0, 1.0);
    y[i] = y[i - 1] + std::tan(angle);
    weight_share[i] = weight_share[i - 1] + w;
  }
  double largest = 0, room = 1e9;
  for (int i = 0; i < n; ++i) {
    y[i] -= y[n - 1] * weight_share[i] / std::max(1e-9, weight_share[n - 1]);
    largest = std::max(largest, std::abs(y[i]));
    if (Weight(k, s0 + i) > 0.5) room = std::min(room, MeanAt(mean_mm, s0 + i) - k.radius_mm);
  }
  const double scale = largest > 1e-9 ? std::clamp(room / largest, 0.0, 1.0) : 0.0;
  for (double& v : y) v *= scale;
  return y;
}

// the lumen's offset off the centreline per 1 mm station of arc, all
// stretches summed (each along its fold direction, off the tangent)
std::vector<Vector3d> Offsets(const std::vector<Stretch>& stretches, const Centerline& cl,
                              const std::vector<double>& mean_mm) {
  const int n = static_cast<int>(cl.length_mm()) + 1;
  std::vector<Vector3d> out(n, Vector3d::Zero());
  for (const Stretch& k : stretches) {
    const std::vector<double> y = FoldOffsets(k, mean_mm);
    const int i0 = static_cast<int>(std::lround(k.from_mm - kRampMm));
    for (int i = 0; i < static_cast<int>(y.size()); ++i) {
      if (i0 + i < 0 || i0 + i >= n) continue;
      const Vector3d t = cl.TangentAt(i0 + i);
      const Vector3d e = k.fold_direction - k.fold_direction.dot(t) * t;
      if (e.norm() > 1e-6) out[i0 + i] += y[i] * e.normalized();
    }
  }
  return out;
}

Vector3d At(const std::vector<Vector3d>& per_mm, double s) {
  return per_mm[std::clamp(static_cast<int>(std::lround(s)), 0, static_cast<int>(per_mm.size()) - 1)];
}

// the centreline through the folded lumen, and the landmarks moved to the
// same places along it
void FoldCenterline(const std::vector<Vector3d>& offset_mm, ColonModel& model) {
  const Centerline& cl = model.centerline;
  std::vector<Vector3d> points = cl.points_mm();
  for (size_t i = 0; i < points.size(); ++i) points[i] += At(offset_mm, cl.arc_mm(static_cast<int>(i)));
  const Centerline folded(points);
  for (Landmark& m : model.landmarks) {
    const int last = static_cast<int>(points.size()) - 1;
    int j = 0;
    while (j + 1 < last && cl.arc_mm(j + 1) <= m.arc_mm) ++j;
    const double span = std::max(1e-9, cl.arc_mm(j + 1) - cl.arc_mm(j));
    const double f = std::clamp((m.arc_mm - cl.arc_mm(j)) / span, 0.0, 1.0);
    m.arc_mm = folded.arc_mm(j) + f * (folded.arc_mm(j + 1) - folded.arc_mm(j));
  }
  model.centerline = folded;
}

}  // namespace

int AcutelyFoldedStretches(const RealisticParams& params) {
  Rng rng = StretchRng(params), fold_rng = FoldRng(params);
  std::normal_distribution<double> normal(0, 1);
  const int count = DrawCount(params, rng);
  int acute = 0;
  for (int k = 0; k < count; ++k) {
    Stretch s;
    DrawFold(params, fold_rng, normal, &s);
    if (2 * s.fold_deg > 90) ++acute;
  }
  return acute;
}

void CollapseStretches(const RealisticParams& params, ColonModel& model) {
  const std::vector<Stretch> stretches = DrawStretches(params, model.landmarks);
  if (stretches.empty()) return;
  const Centerline& cl = model.centerline;
  const std::vector<double> mean_mm = MeanWallRadius(model);
  const std::vector<Vector3d> offset_mm = Offsets(stretches, cl, mean_mm);
  for (size_t v = 0; v < model.mesh.vertices_mm.size(); ++v) {
    const double s = model.vertex_arc_mm[v];
    const Vector3d c = cl.PointAt(s), t = cl.TangentAt(s);
    Vector3d out = model.mesh.vertices_mm[v].cast<double>() - c;
    const double r = out.norm(), mean = MeanAt(mean_mm, s);
    if (r < 1e-6 || mean < 1e-6) continue;
    // front to back is z (anterior); a stretch running along z flattens along x
    Vector3d front = Vector3d::UnitZ() - t.z() * t;
    if (front.norm() < 0.3) front = Vector3d::UnitX() - t.x() * t;
    const double cos_front = out.dot(front.normalized()) / r;
    double scale = 1.0;
    for (const Stretch& k : stretches) {
      const double w = Weight(k, s);
      const double cap = k.radius_mm * (1 - k.flattening * (2 * cos_front * cos_front - 1));
      if (w > 0 && mean > cap) scale = std::min(scale, 1 - w * (1 - cap / mean));
    }
    // where the folded axis runs at a slant, the wall's ring (across the
    // centreline) widens along the slant, so the lumen across its own axis
    // keeps its width
    const Vector3d slope = (At(offset_mm, s + 1) - At(offset_mm, s - 1)) / 2;
    if (slope.norm() > 1e-9) {
      const Vector3d u = slope.normalized();
      out += (std::sqrt(1 + slope.squaredNorm()) - 1) * out.dot(u) * u;
    }
    model.mesh.vertices_mm[v] = (c + At(offset_mm, s) + scale * out).cast<float>();
  }
  FoldCenterline(offset_mm, model);
  FinalizeColon(model);
}

}  // namespace colonsim::geometry::internal
