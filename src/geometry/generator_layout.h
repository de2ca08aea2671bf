// The realistic family's large-scale route (generator_layout.cc): where the
// rectum, sigmoid, descending, transverse and ascending colons run and fold,
// as corners of a polyline that FilletPath rounds. generator_realistic.cc
// draws the Design, and kinks, relaxes and sweeps the path along it.
#ifndef COLONSIM_GEOMETRY_GENERATOR_LAYOUT_H_
#define COLONSIM_GEOMETRY_GENERATOR_LAYOUT_H_

#include <Eigen/Core>
#include <array>
#include <random>
#include <vector>

#include "generator_internal.h"

namespace colonsim::geometry::internal {

using Rng = std::mt19937_64;

inline double Uniform(Rng& rng, double lo, double hi) { return std::uniform_real_distribution<double>(lo, hi)(rng); }

// what one seed draws before the path is built
struct Design {
  double length_mm, bends_per_m;
  // Gray's Anatomy: descending about 25 cm; ascending 12-20 cm plus a 6 cm
  // caecum (the chords between their flexures)
  double descending_mm, ascending_mm;
  // the rectum's chord, anus to rectosigmoid junction (Gray's Anatomy: the
  // rectum 12-15 cm long; the real colons' centrelines reach the sigmoid's
  // curl 60-100 mm in)
  double rectum_mm;
  // arc over chord of the descending and ascending colons: retroperitoneal,
  // mostly straight, winding over the psoas and kidneys (1.0-1.5, ours)
  double descending_wind, ascending_wind;
  // the abdomen's size (adult abdominal widths vary by about 15%, ours),
  // the same for every colon over 1200 mm: a long colon folds into the same
  // frame; a shorter one lies in a smaller body
  double body_scale;
  double sigmoid_share;                // of the redundant length, the rest goes to the transverse
  bool sigmoid_alpha, transverse_loop;  // loop styles: alpha / N sigmoid, gamma loop / plain sag
  LumenDesign tube;
  std::array<double, 3> kink_amplitude_mm, kink_wavelength_mm, kink_phase;
  std::array<Eigen::Vector3d, 3> kink_direction;
  // the curl of the proximal sigmoid past the rectosigmoid junction: how far
  // it turns in all, its radius of curvature and how much the plane of its
  // turn twists per corner (see AppendCurl)
  double curl_turn_deg, curl_radius_mm, curl_twist_deg;
  // passes of the path are pushed apart to hold two lumens this wide
  double pass_radius_mm;
  // acute bends the collapsed stretches' folds add to the path's
  // (AcutelyFoldedStretches), counted in the design's rate
  int folded_bends = 0;
};

// where the layout's landmarks sit: indices into the corner list
struct LayoutMarks {
  int rectosigmoid = 0, descending = 0, splenic = 0, hepatic = 0;
  int curl_end = 0;  // the corner the sigmoid's curl leaves by
};

// the arc a design's sigmoid curl takes, its exit run included (mm)
double CurlArcMm(const Design& d);

// the acute bends a design asks of its path: its flexure rate over its
// length, less those its folds will add
int TargetBends(const Design& d);

// the corners of the whole route, anus to caecum, for a design whose
// redundant segments (sigmoid, transverse) take `correction_mm` more arc and
// `bend_change` more acute corners than it asks for (fewer when negative);
// `marks` receives where the landmarks' corners sit
std::vector<Corner> Layout(const Design& d, double correction_mm, int bend_change, Rng& rng, LayoutMarks* marks);

}  // namespace colonsim::geometry::internal

#endif  // COLONSIM_GEOMETRY_GENERATOR_LAYOUT_H_
