#include "colonsim/geometry/shape_stats.h"

#include <algorithm>
#include <cmath>
#include <complex>
#include <numeric>
#include <unsupported/Eigen/FFT>

#include "colonsim/geometry/stats.h"

namespace colonsim::geometry {
namespace {

double LandmarkArc(const std::vector<Landmark>& landmarks, const std::string& name) {
  for (const auto& l : landmarks)
    if (l.name == name) return l.arc_mm;
  return -1;
}

SegmentTortuosity Stretch(const Centerline& c, const std::string& name, double from_mm, double to_mm) {
  SegmentTortuosity t;
  t.name = name;
  t.arc_mm = to_mm - from_mm;
  t.chord_mm = (c.PointAt(to_mm) - c.PointAt(from_mm)).norm();
  t.tortuosity = t.chord_mm > 1e-9 ? t.arc_mm / t.chord_mm : 1.0;
  return t;
}

// linear interpolation between the order statistics of sorted `v`
double Quantile(const std::vector<double>& v, double q) {
  if (v.empty()) return 0;
  const double at = q * (v.size() - 1);
  const size_t lo = static_cast<size_t>(std::floor(at));
  const size_t hi = std::min(v.size() - 1, lo + 1);
  return v[lo] + (at - lo) * (v[hi] - v[lo]);
}

}  // namespace

std::vector<SegmentTortuosity> SegmentTortuosities(const Centerline& c, const std::vector<Landmark>& landmarks,
                                                   bool* from_landmarks) {
  const double len = c.length_mm();
  const char* names[] = {"rectosigmoid", "descending", "transverse", "ascending"};
  std::vector<double> cuts = {0, LandmarkArc(landmarks, "descending"), LandmarkArc(landmarks, "splenic_flexure"),
                              LandmarkArc(landmarks, "hepatic_flexure"), len};
  bool ok = true;
  for (size_t k = 1; k < cuts.size(); ++k) ok = ok && cuts[k] > cuts[k - 1];
  if (!ok)
    for (size_t k = 1; k + 1 < cuts.size(); ++k) cuts[k] = len * k / 4.0;
  if (from_landmarks) *from_landmarks = ok;
  std::vector<SegmentTortuosity> out;
  for (size_t k = 0; k + 1 < cuts.size(); ++k) out.push_back(Stretch(c, names[k], cuts[k], cuts[k + 1]));
  return out;
}

std::vector<double> CurvatureSpectrum(const Centerline& c, const std::vector<double>& band_edges_mm) {
  const int bands = std::max<int>(0, static_cast<int>(band_edges_mm.size()) - 1);
  std::vector<double> rms(bands, 0.0);
  const int n = static_cast<int>(std::floor(c.length_mm()));
  if (n < 8 || bands == 0) return rms;
  // unit tangent at 1 mm stations, Hann-windowed and zero-padded to a power
  // of two; the window's mean square restores the power it takes away
  int m = 1;
  while (m < 2 * n) m *= 2;
  std::vector<double> window(n);
  double w2 = 0;
  for (int i = 0; i < n; ++i) {
    window[i] = 0.5 - 0.5 * std::cos(2 * M_PI * (i + 0.5) / n);
    w2 += window[i] * window[i] / n;
  }
  Eigen::FFT<double> fft;
  std::vector<double> power(m / 2 + 1, 0.0);  // |T(f)|^2 (2 pi f)^2 summed over x, y, z
  for (int axis = 0; axis < 3; ++axis) {
    std::vector<double> x(m, 0.0);
    double mean = 0;
    for (int i = 0; i < n; ++i) mean += c.TangentAt(i + 0.5)[axis] / n;
    for (int i = 0; i < n; ++i) x[i] = (c.TangentAt(i + 0.5)[axis] - mean) * window[i];
    std::vector<std::complex<double>> spectrum;
    fft.fwd(spectrum, x);
    for (int k = 1; k <= m / 2; ++k) {
      const double omega = 2 * M_PI * k / m;  // rad per mm
      // one-sided: the negative frequencies mirror the positive ones
      const double both_sides = (k == m / 2) ? 1.0 : 2.0;
      power[k] += both_sides * std::norm(spectrum[k]) * omega * omega;
    }
  }
  // Parseval: mean of |dt/ds|^2 over the n stations = sum / (m n w2)
  for (int k = 1; k <= m / 2; ++k) {
    const double wavelength_mm = static_cast<double>(m) / k;
    for (int b = 0; b < bands; ++b)
      if (wavelength_mm >= band_edges_mm[b] && wavelength_mm < band_edges_mm[b + 1])
        rms[b] += power[k] / (static_cast<double>(m) * n * w2);
  }
  for (double& r : rms) r = 1000.0 * std::sqrt(r);  // rad/mm -> rad/m
  return rms;
}

double MaxTurning(const Centerline& c, double window_mm) {
  constexpr double kStepMm = 10.0;
  const int n = static_cast<int>(std::floor(c.length_mm() / kStepMm));
  if (n < 2) return 0;
  // turn[i]: the angle between the chords into and out of station i (kStepMm apart)
  std::vector<double> turn(n, 0.0);
  Eigen::Vector3d prev = (c.PointAt(kStepMm) - c.PointAt(0)).normalized();
  for (int i = 1; i < n; ++i) {
    const Eigen::Vector3d next = (c.PointAt((i + 1) * kStepMm) - c.PointAt(i * kStepMm)).normalized();
    turn[i] = std::atan2(prev.cross(next).norm(), prev.dot(next));
    prev = next;
  }
  const int w = std::max(1, static_cast<int>(std::lround(window_mm / kStepMm)));
  double sum = 0, best = 0;
  for (int i = 0; i < n; ++i) {
    sum += turn[i];
    if (i >= w) sum -= turn[i - w];
    best = std::max(best, sum);
  }
  return best * 180.0 / M_PI;
}

ShapeStats ComputeShapeStats(const ColonModel& model) {
  ShapeStats s;
  s.name = model.name;
  const Centerline& c = model.centerline;
  s.length_mm = c.length_mm();
  s.acute_bends = CountAcuteBends(c);
  s.bends_per_m = s.length_mm > 0 ? 1000.0 * s.acute_bends / s.length_mm : 0.0;
  s.segments = SegmentTortuosities(c, model.landmarks, &s.segments_from_landmarks);
  double arc = 0, chord = 0;
  for (const auto& seg : s.segments) arc += seg.arc_mm, chord += seg.chord_mm;
  s.tortuosity = chord > 1e-9 ? arc / chord : 1.0;
  s.curvature_rms_per_m = CurvatureSpectrum(c, kCurvatureBandEdgesMm);
  double total = 0;
  for (double r : s.curvature_rms_per_m) total += r * r;
  s.curvature_rms_total_per_m = std::sqrt(total);
  s.max_turn_deg = MaxTurning(c, kTurnWindowMm);
  if (!model.vertex_radius_mm.empty()) {
    std::vector<double> r(model.vertex_radius_mm.begin(), model.vertex_radius_mm.end());
    std::sort(r.begin(), r.end());
    s.radius_p10_mm = Quantile(r, 0.1);
    s.radius_median_mm = Quantile(r, 0.5);
    s.radius_p90_mm = Quantile(r, 0.9);
  }
  if (!model.radius_profile_mm.empty())
    s.radius_min_mm = *std::min_element(model.radius_profile_mm.begin(), model.radius_profile_mm.end());
  return s;
}

Distribution Summarise(std::vector<double> values) {
  Distribution d;
  d.n = static_cast<int>(values.size());
  if (values.empty()) return d;
  std::sort(values.begin(), values.end());
  d.p10 = Quantile(values, 0.1);
  d.p50 = Quantile(values, 0.5);
  d.p90 = Quantile(values, 0.9);
  d.mean = std::accumulate(values.begin(), values.end(), 0.0) / d.n;
  double ss = 0;
  for (double v : values) ss += (v - d.mean) * (v - d.mean);
  d.sd = d.n > 1 ? std::sqrt(ss / (d.n - 1)) : 0.0;
  return d;
}

double PercentileRank(const std::vector<double>& values, double x) {
  if (values.empty()) return 0;
  double below = 0;
  for (double v : values) below += v < x ? 1.0 : (v == x ? 0.5 : 0.0);
  return 100.0 * below / values.size();
}

}  // namespace colonsim::geometry
