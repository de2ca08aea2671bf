// The tube of the realistic colon family around its centreline: the lumen
// radius along it (segment radii from anatomy, narrowed where the path bends
// tightly or passes itself) and the swept wall with haustral folds; and the
// path steps that keep it buildable (relaxing tight bends, separating passes
// that come too close, following arcs across the changed path).
#include <algorithm>
#include <cmath>

#include "generator_internal.h"

namespace colonsim::geometry::internal {
namespace {

using Eigen::Vector3d;

// the segments' radii blended over 40 mm at each landmark
std::vector<double> SegmentRadii(int stations, const std::vector<Landmark>& marks, const LumenDesign& d,
                                 std::vector<double>* period) {
  std::vector<double> r(stations);
  period->assign(stations, 0.0);
  for (int i = 0; i < stations; ++i) {
    double v = d.radius_mm[0], per = d.fold_spacing_mm[0];
    for (size_t m = 1; m < marks.size(); ++m) {
      const double w = Smoothstep(marks[m].arc_mm - 20, marks[m].arc_mm + 20, i);
      v += w * (d.radius_mm[m] - v);
      per = w > 0.5 ? d.fold_spacing_mm[m] : per;
    }
    r[i] = v;
    (*period)[i] = per;
  }
  return r;
}

// caps each station's radius at kBendRadiusShare of the local radius of
// curvature (the inner wall of a bend would fold through itself) and at half
// the distance to other passes of the tube less the clearance
void CapRadii(const Centerline& c, double clearance_mm, std::vector<double>* r) {
  const int n = static_cast<int>(r->size());
  const double len = c.length_mm();
  std::vector<Vector3d> at(n);
  for (int i = 0; i < n; ++i) at[i] = c.PointAt(i);
  std::vector<double> cap(*r);
  for (int i = 0; i < n; ++i) {
    const Vector3d t0 = c.TangentAt(i - 6.0), t1 = c.TangentAt(i + 6.0);
    const double turn = std::acos(std::clamp(t0.dot(t1), -1.0, 1.0));
    if (turn > 1e-6 && i > 6 && i < len - 6) cap[i] = std::min(cap[i], kBendRadiusShare * 12.0 / turn);
  }
  const int step = 2;
  for (int i = 0; i < n; i += step)
    for (int j = i + step; j < n; j += step) {
      if (j - i < 1.2 * M_PI * std::max((*r)[i], (*r)[j])) continue;
      const double gap = (at[i] - at[j]).norm() - clearance_mm;
      if (gap >= (*r)[i] + (*r)[j]) continue;
      for (int k : {i, j})
        for (int q = std::max(0, k - step); q < std::min(n, k + step + 1); ++q) cap[q] = std::min(cap[q], 0.5 * gap);
    }
  // smooth without exceeding the caps: moving minimum, then moving average
  const int h = 8;
  std::vector<double> lo(n);
  for (int i = 0; i < n; ++i)
    lo[i] = *std::min_element(cap.begin() + std::max(0, i - h), cap.begin() + std::min(n, i + h + 1));
  for (int i = 0; i < n; ++i) {
    double sum = 0;
    int cnt = 0;
    for (int j = std::max(0, i - h); j < std::min(n, i + h + 1); ++j) sum += lo[j], ++cnt;
    (*r)[i] = sum / cnt;
  }
}

}  // namespace

bool BuildLumenProfile(const Centerline& c, const std::vector<Landmark>& marks, const LumenDesign& d,
                      double min_radius_mm, double clearance_mm, LumenProfile* out) {
  const int stations = static_cast<int>(std::floor(c.length_mm())) + 1;
  out->radius_mm = SegmentRadii(stations, marks, d, &out->period_mm);
  CapRadii(c, clearance_mm, &out->radius_mm);
  out->fold_mm.assign(stations, 0.0);
  out->lobe_share.assign(stations, {});
  out->lobe_angle.assign(stations, {});
  for (int i = 0; i < stations; ++i) {
    const double r = out->radius_mm[i], room_mm = r - min_radius_mm;
    if (r < min_radius_mm + 1.0) return false;
    double taken = 0;  // share of the radius the harmonics take at their deepest
    for (int m = 0; m < kLobes; ++m) {
      const Lobe& l = d.lobes[m];
      out->lobe_share[i][m] = l.share * (0.5 + 0.5 * std::sin(2 * M_PI * i / l.amp_wavelength_mm + l.amp_phase));
      out->lobe_angle[i][m] = l.angle0 + 2 * M_PI * i / l.turn_wavelength_mm;
      taken += out->lobe_share[i][m];
    }
    if (taken * r > 0.6 * room_mm)
      for (double& a : out->lobe_share[i]) a *= 0.6 * room_mm / (taken * r);
    taken = std::min(taken, 0.6 * room_mm / r);
    out->fold_mm[i] = std::min(d.fold_depth_mm, room_mm - taken * r);
  }
  return true;
}

// smooths the path where its radius of curvature (the turn between the
// 1 mm steps 12 mm apart, as BuildLumenProfile measures it) is under `min_bend_mm`: a
// moving average of +-5 mm about each such place, until none is left
std::vector<Vector3d> RelaxTightBends(std::vector<Vector3d> p, double min_bend_mm) {
  for (int pass = 0; pass < 300; ++pass) {
    p = Resample(p, 1.0);
    const int n = static_cast<int>(p.size());
    std::vector<int> tight;
    for (int i = 7; i + 7 < n; ++i) {
      const Vector3d t0 = (p[i - 5] - p[i - 6]).normalized(), t1 = (p[i + 7] - p[i + 6]).normalized();
      const double turn = std::acos(std::clamp(t0.dot(t1), -1.0, 1.0));
      if (turn * min_bend_mm > 12.0) tight.push_back(i);
    }
    if (tight.empty()) break;
    std::vector<Vector3d> q = p;
    for (int i : tight)
      for (int j = std::max(5, i - 10); j < std::min(n - 5, i + 11); ++j) {
        Vector3d sum = Vector3d::Zero();
        for (int k = -5; k <= 5; ++k) sum += p[j + k];
        q[j] = sum / 11.0;
      }
    p.swap(q);
  }
  return Resample(p, 1.0);
}

std::vector<Vector3d> SeparatePasses(const std::vector<Vector3d>& path, double gap_mm, double exclusion_mm) {
  constexpr double kStepMm = 4.0, kSpreadMm = 24.0;
  constexpr int kIterations = 300, kLengthPasses = 10;
  std::vector<Vector3d> p = Resample(path, kStepMm);
  const int n = static_cast<int>(p.size());
  const int skip = static_cast<int>(std::ceil(exclusion_mm / kStepMm)), w = static_cast<int>(kSpreadMm / kStepMm);
  for (int it = 0; it < kIterations; ++it) {
    // each close pair pushed half its overlap apart, spread with a tent over +-w stations
    std::vector<Vector3d> push(n, Vector3d::Zero());
    std::vector<double> weight(n, 0.0);
    bool close = false;
    for (int i = 0; i < n; ++i)
      for (int j = i + skip; j < n; ++j) {
        const Vector3d d = p[j] - p[i];
        if (d.squaredNorm() >= gap_mm * gap_mm) continue;
        close = true;
        const double dist = d.norm();
        const Vector3d u = dist > 1e-9 ? Vector3d(d / dist) : Vector3d(p[std::min(i + 1, n - 1)] - p[i]).unitOrthogonal();
        const double depth = 0.5 * (gap_mm - dist);
        for (int k = -w; k <= w; ++k) {
          const double f = 1.0 - std::abs(k) / (w + 1.0);
          if (i + k >= 0 && i + k < n) push[i + k] -= f * depth * u, weight[i + k] += f;
          if (j + k >= 0 && j + k < n) push[j + k] += f * depth * u, weight[j + k] += f;
        }
      }
    if (!close) break;
    for (int i = 1; i < n; ++i)
      if (weight[i] > 0) p[i] += 0.5 * push[i] / std::max(1.0, weight[i]);
    // every step back to its length, the rectum's end held
    for (int pass = 0; pass < kLengthPasses; ++pass)
      for (int i = 1; i < n; ++i) {
        const Vector3d d = p[i] - p[i - 1];
        const double len = d.norm();
        const Vector3d fix = 0.5 * (len - kStepMm) * d / std::max(1e-9, len);
        if (i > 1) p[i - 1] += fix;
        p[i] -= (i > 1 ? 1.0 : 2.0) * fix;
      }
  }
  return Resample(p, 1.0);
}

void FollowArcs(const Centerline& from, const Centerline& to, std::vector<double>* arc_mm) {
  const int n = static_cast<int>(from.length_mm()), m = static_cast<int>(to.length_mm());
  std::vector<int> match(n + 1, 0);
  int j = 0;
  for (int i = 0; i <= n; ++i) {
    const Vector3d p = from.PointAt(i);
    int best = j;
    double best_d = (to.PointAt(j) - p).squaredNorm();
    for (int q = j + 1; q <= std::min(m, j + 30); ++q) {
      const double dist = (to.PointAt(q) - p).squaredNorm();
      if (dist < best_d) best_d = dist, best = q;
    }
    match[i] = j = best;
  }
  for (double& a : *arc_mm) a = match[std::clamp(static_cast<int>(std::lround(a)), 0, n)];
}

Vector3d SweepLumen(const Centerline& cl, const LumenProfile& pr, double ring_step_mm, int ring_vertices, Mesh* mesh) {
  const double len = cl.length_mm();
  const int stations = static_cast<int>(pr.radius_mm.size());
  const int nr = ring_vertices;
  const int rings = static_cast<int>(std::floor(len / ring_step_mm)) + 1;
  Vector3d nrm = cl.TangentAt(0).unitOrthogonal();
  double phase = 0;  // haustral phase: a fold where it crosses a half-integer
  for (int r = 0; r < rings; ++r) {
    const double s = std::min(len, r * ring_step_mm);
    const Vector3d t = cl.TangentAt(s);
    nrm = (nrm - nrm.dot(t) * t).normalized();
    const Vector3d bin = t.cross(nrm);
    const int st = std::min(stations - 1, static_cast<int>(s));
    const double per = pr.period_mm[st];
    if (r > 0 && per > 0) phase += ring_step_mm / per;
    const double frac = phase - std::floor(phase) - 0.5;
    const double fold = per > 0 ? std::exp(-0.5 * std::pow(frac * per / 3.5, 2)) : 0.0;
    for (int k = 0; k < nr; ++k) {
      const double th = 2 * M_PI * k / nr;
      const double taenia = 0.5 + 0.5 * std::cos(3 * (th - 0.004 * s));  // 1 on a taenia, 0 between
      double rr = pr.radius_mm[st] * (1.0 - (per > 0 ? 0.05 * taenia : 0.0));
      for (int m = 0; m < kLobes; ++m)
        rr -= pr.radius_mm[st] * pr.lobe_share[st][m] * 0.5 * (1.0 - std::cos((m + 1) * (th - pr.lobe_angle[st][m])));
      rr -= pr.fold_mm[st] * fold * (1.0 - 0.5 * taenia);
      mesh->vertices_mm.push_back((cl.PointAt(s) + rr * (std::cos(th) * nrm + std::sin(th) * bin)).cast<float>());
    }
    if (r == 0) continue;
    const int a0 = (r - 1) * nr, b0 = r * nr;
    for (int k = 0; k < nr; ++k) {
      const int k1 = (k + 1) % nr;
      mesh->triangles.emplace_back(a0 + k, a0 + k1, b0 + k1);
      mesh->triangles.emplace_back(a0 + k, b0 + k1, b0 + k);
    }
  }
  return nrm;
}

}  // namespace colonsim::geometry::internal
