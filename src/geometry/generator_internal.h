// The path and tube building blocks the colon generators share
// (generator.cc, generator_realistic.cc).
#ifndef COLONSIM_GEOMETRY_GENERATOR_INTERNAL_H_
#define COLONSIM_GEOMETRY_GENERATOR_INTERNAL_H_

#include <Eigen/Core>
#include <array>
#include <vector>

#include "colonsim/geometry/colon.h"

namespace colonsim::geometry {
struct RealisticParams;
}  // namespace colonsim::geometry

namespace colonsim::geometry::internal {

// a corner of the path polyline, rounded by a circular fillet of that radius
struct Corner {
  Eigen::Vector3d p;
  double fillet_mm;
};

// dense polyline (about 1 mm steps) along the filleted corners; a fillet uses
// at most half of each neighbouring leg; corner_arc receives the arc length
// of each fillet's midpoint
std::vector<Eigen::Vector3d> FilletPath(const std::vector<Corner>& k, std::vector<double>* corner_arc);

// uniform resampling of a polyline at step ds (mm)
std::vector<Eigen::Vector3d> Resample(const std::vector<Eigen::Vector3d>& poly, double ds);

// 0 below e0, 1 above e1, a smooth cubic between
double Smoothstep(double e0, double e1, double x);

// closes the tube of `rings` rings of `nr` vertices: a flat cap behind the
// rectum, and the caecum's dome of radius `re` about the frame normal `nrm`
// of the last ring
void CloseEnds(const Centerline& cl, int rings, int nr, double re, const Eigen::Vector3d& nrm, Mesh* mesh);

// ------------------- the realistic family's lumen (generator_tube.cc) ---------

// the eight segments, rectum to caecum, as the landmarks name them
inline constexpr int kLumenSegments = 8;
// the lumen may fill at most this share of the local radius of curvature
// (the inner wall of a tighter bend would fold through itself)
inline constexpr double kBendRadiusShare = 0.85;

// the cross-section's harmonics of inward deformation: 1 puts the lumen off
// the centreline, 2 flattens it, 3 makes it triangular
inline constexpr int kLobes = 3;

// one harmonic along the colon: its largest share of the radius, which its
// amplitude swings up to and back (0 to share) over amp_wavelength_mm, and
// its angle about the centreline, turning once per turn_wavelength_mm (signed)
struct Lobe {
  double share = 0, amp_wavelength_mm = 1, amp_phase = 0, turn_wavelength_mm = 1, angle0 = 0;
};

// per segment: rest radius and haustral fold spacing (mm, 0: no folds); one
// haustral fold depth (mm); the cross-section's harmonics (none: circular)
struct LumenDesign {
  std::array<double, kLumenSegments> radius_mm{}, fold_spacing_mm{};
  double fold_depth_mm = 0;
  std::array<Lobe, kLobes> lobes{};
};

// per 1 mm station: wall radius, fold depth and haustral period (mm); each
// harmonic's share of the radius taken inwards and its angle (rad) on the
// sweep's frame
struct LumenProfile {
  std::vector<double> radius_mm, fold_mm, period_mm;
  std::vector<std::array<double, kLobes>> lobe_share, lobe_angle;
};

// the segments' radii blended over 40 mm at each of the 8 landmarks, capped
// at kBendRadiusShare of the local radius of curvature and at half the
// distance to other passes of the tube less `clearance_mm`, smoothed without
// exceeding the caps; the harmonics take at most 60% of radius -
// min_radius_mm, fold depth the rest. False when the lumen somewhere cannot
// stay min_radius_mm (+1 mm) wide.
bool BuildLumenProfile(const Centerline& c, const std::vector<Landmark>& marks, const LumenDesign& d,
                      double min_radius_mm, double clearance_mm, LumenProfile* out);

// the path smoothed (moving average of +-5 mm) wherever its radius of
// curvature, measured as the turn between 1 mm steps 12 mm apart, is under
// `min_bend_mm`, until nowhere is; resampled at 1 mm
std::vector<Eigen::Vector3d> RelaxTightBends(std::vector<Eigen::Vector3d> p, double min_bend_mm);

// the path with its passes pushed apart wherever two stations more than
// `exclusion_mm` apart along it (as BuildLumenProfile pairs them) are closer
// than `gap_mm`: position-based, each push spread over 24 mm of the path,
// every 4 mm step kept at its length, the rectum's end fixed; the same arc
// length stays at the same place along it; resampled at 1 mm
std::vector<Eigen::Vector3d> SeparatePasses(const std::vector<Eigen::Vector3d>& path, double gap_mm,
                                            double exclusion_mm);

// moves each arc length in `arc_mm` (ascending, along `from`) to the arc of
// `to` at the same place: the two paths walked together in 1 mm steps, each
// station of `from` matched to the nearest of `to` within the next 30 mm
// (for a `to` that differs from `from` only locally, as relaxed or kinked)
void FollowArcs(const Centerline& from, const Centerline& to, std::vector<double>* arc_mm);

// rings of `ring_vertices` every `ring_step_mm` swept along the centreline on
// a rotation-minimising frame, with haustral folds (a ridge of `fold_mm`
// every haustral period, crescents between the three taeniae), taeniae and
// the profile's harmonics, joined into a tube; returns the frame's normal at
// the last ring
Eigen::Vector3d SweepLumen(const Centerline& cl, const LumenProfile& pr, double ring_step_mm, int ring_vertices,
                          Mesh* mesh);

// -------- the realistic family's collapsed stretches (generator_stretch.cc) ---

// narrows the colon's wall in up to params.collapsed_stretches_hi stretches
// (drawn from the seed; the first in the sigmoid, by the landmarks) and folds
// their lumen to and fro as a collapsed sigmoid lies: the wall shrinks
// about the centreline until its mean distance meets the stretch's cap,
// keeping its folds and flattened front to back; the narrowed lumen is
// offset sideways, its axis turning up to collapsed_fold_deg_hi either side
// at a radius of curvature of 10 mm or tighter, as far as the wide wall
// around it leaves room.
// The centreline follows the folded lumen and the landmarks keep their
// places on it.
void CollapseStretches(const RealisticParams& params, ColonModel& model);

// how many of the stretches CollapseStretches draws for params.seed fold
// their axis more than 90 deg to and fro (twice the fold's angle): each is an
// acute bend of the colon (CountAcuteBends), known before the path is built
int AcutelyFoldedStretches(const RealisticParams& params);

}  // namespace colonsim::geometry::internal

#endif  // COLONSIM_GEOMETRY_GENERATOR_INTERNAL_H_
