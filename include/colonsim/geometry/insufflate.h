// Insufflation: colonoscopy distends the colon with CO2, but a segmented CT
// colon is usually collapsed (ct00090: wall distance median 12.7 mm, p10
// 7.3 mm, too narrow for a 14 mm capsule). Insufflate() inflates such a
// colon's rest wall about its centreline towards a target lumen radius per
// segment, held back where the wall would come within a gap of another part of
// the colon (a neighbouring loop), would fold over the inside of a tight bend
// or joins two parts (a seam), and smooth along the centreline so that
// haustral folds keep their relative depth. An already inflated colon is left
// exactly as it is.
#ifndef COLONSIM_GEOMETRY_INSUFFLATE_H_
#define COLONSIM_GEOMETRY_INSUFFLATE_H_

#include "colonsim/geometry/colon.h"

namespace colonsim::geometry {

struct InsufflationConfig {
  bool enabled = true;               // -, inflate collapsed colons at load (ours)
  double inflated_median_mm = 18;    // mm, a colon whose wall-radius median is at least this is taken as inflated and left as it is (ours; ct00020 22.6, C0-C3 21.8-24.7)
  double target_radius_mm = 25;      // mm, lumen radius (median wall distance) aimed at per segment (ours; the paper's models average 5 cm diameter)
  double min_gap_mm = 4;             // mm, wall-to-wall clearance kept between neighbouring loops (ours)
  double neighbour_arc_mm = 30;      // mm, wall points this far apart along the centreline belong to another part; a triangle whose corners are is a seam where two parts touch, and stays (ours)
  double facing_min_cos = 0.3;       // -, two such walls are neighbours only where each lies outside the other: the cosine between a wall's outward normal and the direction to the other is at least this (ours)
  double smoothing_mm = 20;          // mm, half-width of the centreline window whose median wall radius sets the inflation factor, and of the factor's smoothing along the centreline (ours)
  double axis_smoothing_mm = 8;      // mm, Gaussian sigma (along the arc) of the centreline's smoothing into the axis the wall is inflated about; a CT centreline wiggles by voxels (ours)
  double bend_window_mm = 10;        // mm, half-length of the axis chords a bend's curvature is measured over (ours)
  double bend_reach = 0.9;           // -, on the inside of a bend the wall stays within this fraction of the radius of curvature from the axis (ours)
  double max_dent_slope = 0.7;       // -, where the wall is held back, its growth rises by at most this many mm per mm along the surface (ours)
  double surface_smoothing_mm = 3;   // mm, scale of the inflation factor's final smoothing over the surface (ours)
  double max_factor = 3;             // -, largest radial scale (ours)
  int max_repair_passes = 16;        // -, passes that cut the growth where the inflated wall came too close to another part, crossed itself or turned a triangle over (ours)
  bool operator==(const InsufflationConfig&) const = default;
};

// percentiles of the wall distance from the centreline over the vertices
// (model.vertex_radius_mm, as ComputeStats takes them)
struct RadiusStats {
  double p10_mm = 0, median_mm = 0, p90_mm = 0;
};

struct InsufflationReport {
  bool applied = false;                // false: already inflated (or disabled), mesh untouched
  RadiusStats before, after;           // wall distance from the centreline over the vertices
  double max_growth_mm = 0;            // largest vertex displacement
  int clearance_limited_vertices = 0;  // vertices held back by a neighbouring loop
  int bend_limited_vertices = 0;       // vertices held back on the inside of a tight bend
  int seam_limited_vertices = 0;       // vertices held back at or near a seam between two parts
  int repaired_vertices = 0;           // vertices whose growth a repair pass cut
  int flipped_triangles = 0;           // triangles whose normal turned by more than 90 degrees (0 unless the repair passes ran out)
  int new_crossings = 0;               // pairs of triangles crossing each other that did not at rest (0 unless the repair passes ran out)
  int loop_gap_violations = 0;         // vertices closer than min_gap_mm to another part's wall facing them, and closer than at rest (0 unless the repair passes ran out)
  // nearest approach of two different parts' walls: a vertex to a triangle
  // facing it, more than neighbour_arc_mm apart along the centreline (capped
  // at 50 mm); measured only when applied
  double min_loop_gap_before_mm = 0, min_loop_gap_after_mm = 0;
  double seconds = 0;                  // wall time, the final FinalizeColon included
};

// the percentiles of model.vertex_radius_mm
RadiusStats MeasureRadii(const ColonModel& model);

// inflates model.mesh's vertices in place and calls FinalizeColon again; the
// model must be finalized (FinalizeColon) on entry. Leaves the model untouched
// (bitwise) if disabled or if its wall-radius median is at least
// inflated_median_mm. Throws colonsim::Error if the model is not finalized or
// a config value is out of range.
InsufflationReport Insufflate(ColonModel& model, const InsufflationConfig& config);

}  // namespace colonsim::geometry

#endif  // COLONSIM_GEOMETRY_INSUFFLATE_H_
