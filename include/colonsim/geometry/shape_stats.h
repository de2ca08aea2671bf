// Shape statistics of a colon and of a set of colons, for comparing a
// generated distribution with real colons and published figures: length,
// acute bends, tortuosity per segment, the curvature spectrum and the radius.
#ifndef COLONSIM_GEOMETRY_SHAPE_STATS_H_
#define COLONSIM_GEOMETRY_SHAPE_STATS_H_

#include <string>
#include <vector>

#include "colonsim/geometry/colon.h"

namespace colonsim::geometry {

// wavelength band edges of the curvature spectrum (mm): 20-50 (local kinks,
// folds), 50-100 (sharp flexures), 100-250 (bends, loops), 250-500 (loops,
// redundant segments), 500-2000 (the colon's frame)
inline const std::vector<double> kCurvatureBandEdgesMm = {20, 50, 100, 250, 500, 2000};

// a stretch of centreline and how much longer it is than its chord
struct SegmentTortuosity {
  std::string name;
  double arc_mm = 0;
  double chord_mm = 0;
  double tortuosity = 1;  // arc / chord
};

struct ShapeStats {
  std::string name;
  double length_mm = 0;
  int acute_bends = 0;  // CountAcuteBends: > 90 deg within 40 mm
  double bends_per_m = 0;
  // the four major segments (SegmentTortuosities) and their pooled
  // tortuosity: sum of arcs / sum of chords
  std::vector<SegmentTortuosity> segments;
  bool segments_from_landmarks = false;
  double tortuosity = 1;
  // rms curvature (rad/m) in each band of kCurvatureBandEdgesMm, and overall
  std::vector<double> curvature_rms_per_m;
  double curvature_rms_total_per_m = 0;
  // the most the centreline turns within kTurnWindowMm of its arc (deg,
  // MaxTurning): how tightly a stretch such as a sigmoid winds on itself
  double max_turn_deg = 0;
  // wall distance from the centreline over all vertices, and the narrowest
  // free lumen of the radius profile (folds count); 0 without a mesh
  double radius_p10_mm = 0, radius_median_mm = 0, radius_p90_mm = 0, radius_min_mm = 0;
};

// the four major segments every colon here names: rectosigmoid (start ->
// `descending`), descending (-> `splenic_flexure`), transverse (->
// `hepatic_flexure`), ascending with caecum (-> end). A colon missing one of
// those three landmarks is cut into four equal arcs instead.
std::vector<SegmentTortuosity> SegmentTortuosities(const Centerline& c, const std::vector<Landmark>& landmarks,
                                                   bool* from_landmarks = nullptr);

// rms curvature (rad/m) of the centreline's tangent in each wavelength band
// between consecutive `band_edges_mm`: the bending energy (integral of
// curvature squared) split by spatial wavelength with a Hann-windowed FFT
// of the tangent at 1 mm steps; the squares of the bands sum to the mean
// squared curvature resolved between the outer edges
std::vector<double> CurvatureSpectrum(const Centerline& c, const std::vector<double>& band_edges_mm);

// the arc over which ShapeStats::max_turn_deg adds up turning (mm, ours:
// about one sigmoid's worth of flexures)
inline constexpr double kTurnWindowMm = 150.0;

// the most total turning (deg, the sum of the angles between successive
// chord tangents at 10 mm stations) within any `window_mm` of the centreline;
// the 10 mm chords keep sub-millimetre jitter of a CT centreline from adding
// turns. A centreline shorter than the window counts whole.
double MaxTurning(const Centerline& c, double window_mm);

ShapeStats ComputeShapeStats(const ColonModel& model);

// 10/50/90 percentiles (linear between order statistics), mean and sd
struct Distribution {
  int n = 0;
  double p10 = 0, p50 = 0, p90 = 0, mean = 0, sd = 0;
};
Distribution Summarise(std::vector<double> values);

// where `x` falls among `values`, in percent: the share below it, ties half
double PercentileRank(const std::vector<double>& values, double x);

}  // namespace colonsim::geometry

#endif  // COLONSIM_GEOMETRY_SHAPE_STATS_H_
