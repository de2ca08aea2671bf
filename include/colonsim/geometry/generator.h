// Procedural colons of rising complexity, from anatomy: rectum, sigmoid,
// descending colon, splenic flexure, transverse colon, hepatic flexure,
// ascending colon, caecum; haustral folds; the flexures as acute bends.
#ifndef COLONSIM_GEOMETRY_GENERATOR_H_
#define COLONSIM_GEOMETRY_GENERATOR_H_

#include <cstdint>
#include <string>

#include "colonsim/geometry/colon.h"
#include "colonsim/geometry/insufflate.h"

namespace colonsim::geometry {

struct GeneratorParams {
  double complexity = 0.0;     // 0 = simplified average colon (C0) .. 1 = C3
  uint64_t seed = 0;           // shape variation; same seed, same colon
  double ring_step_mm = 3.0;   // spacing of the wall rings along the centreline
  int ring_vertices = 24;      // vertices per wall ring
  double fold_depth = 0.18;    // haustral fold depth, fraction of the radius
  double jitter_mm = 10.0;     // random displacement of the layout corners (0: the average shape)
};

// builds a closed tube (both ends capped) with centreline and landmarks
ColonModel GenerateColon(const GeneratorParams& params, const std::string& name);

// the parameters of the shipped models C0..C3 (index 0..3)
GeneratorParams NamedColonParams(int index);

// The realistic family (generator_realistic.cc): a distribution of colons
// that covers real anatomy as users bring it, segmented from CT colonography
// (insufflated, longer) and from ordinary abdominal CT (collapsed, shorter).
// Each seed draws its kind, a total length from that kind's published
// population and a rate of acute flexures, segment lengths and radii from
// anatomy, and builds the path inside an adult abdomen (smaller only for
// colons under 1200 mm) with tortuosity at every scale: N- or alpha-shaped
// sigmoid loops, a sagging, looping transverse colon (redundant segments
// that fold more the longer the colon is), gently winding descending and
// ascending colons, sharp flexures and local kinks. Where passes of the
// tube come close or the path bends tightly the lumen narrows, never below
// `min_radius_mm`; a draw that cannot keep it is drawn again. The swept
// colon is then insufflated as a collapsed CT colon is at load
// (insufflate.h): its wall grows towards the segment radii, held back from
// neighbouring loops and the inside of tight bends, so the colons a policy
// trains on are built as the real ones it meets. Last, up to
// `collapsed_stretches_hi` stretches stay collapsed as in the real colons'
// sigmoids: the wall, flattened front to back and keeping its folds, lies
// closer to the axis than the capsule's radius, and the narrowed lumen folds
// to and fro (each sharp fold one of the design's acute flexures), so the
// tip presses the wall aside, catches at each turn, and its camera sees
// mostly wall.
struct RealisticParams {
  uint64_t seed = 0;              // same seed, same colon
  double ring_step_mm = 3.0;      // spacing of the wall rings (as GeneratorParams)
  int ring_vertices = 24;         // vertices per wall ring (as GeneratorParams)
  double length_lo_mm = 700.0;    // Madiba & Haffajee 2009 (109 barium enemas): shortest colon 88 cm, widened (ours)
  double length_hi_mm = 2800.0;   // Madiba & Haffajee 2009: longest colon 262 cm, widened (ours)
  double coverage_share = 0.9;    // share drawn evenly over the length range, the rest from the populations (ours)
  double collapsed_share = 0.5;   // of the population draws, from ordinary abdominal CT (ours: public CT sets of both kinds)
  double bends_per_m_lo = 1.0;    // Khashab 2009: (10.9 - 2.5 x 2.4) per 1.895 m = 2.6, widened below ct00090's 3.3 (ours)
  double bends_per_m_hi = 14.0;   // Khashab 2009: (10.9 + 2.5 x 2.4) per 1.895 m = 8.9, widened to hold ct00020 (17 bends) inside the p90 (ours)
  double fold_depth_lo_mm = 3.0;  // haustral fold height into the distended lumen (CTC anatomy, ours)
  double fold_depth_hi_mm = 8.0;  // taller folds of the proximal colon (CTC anatomy, ours)
  double fold_spacing_lo_mm = 20.0;  // haustra 2-4 cm long (Gray's Anatomy)
  double fold_spacing_hi_mm = 40.0;  // haustra 2-4 cm long (Gray's Anatomy)
  double kink_amplitude_mm = 5.0;    // largest local kink, wavelength 20-150 mm (ours)
  double min_radius_mm = 7.5;        // narrowest free lumen: the 14 mm capsule passes (ours; the real colons' 6.9-8.7 mm)
  double bend_radius_mm = 10.0;      // narrowest lumen on the inside of a bend: bends are relaxed to hold it (ours)
  double pass_radius_lo_mm = 8.0;    // passes of the path are pushed apart to hold two lumens this wide, drawn per colon from lo..hi (ours:
  double pass_radius_hi_mm = 15.0;   // loops pressed together as in collapsed CT colons, whose lumen narrows to 6.9-8.7 mm)
  double clearance_mm = 4.0;         // gap kept between the walls of neighbouring passes (as insufflation)
  double sack_depth_lo_mm = 8;       // the rectosigmoid sack: the outer wall of the curl's first bend bulges out by lo..hi (ours:
  double sack_depth_hi_mm = 16;      // ct00060's first sharp bend lies in a chamber of median wall distance 34-36 mm)
  InsufflationConfig insufflation;   // how the swept colon is inflated, as a loaded one (insufflate.h; enabled: false keeps it as swept)
  int collapsed_stretches_hi = 3;    // collapsed stretches per colon, 0..hi evenly; the first in the sigmoid, the others sigmoid to ascending (ours)
  double collapsed_length_lo_mm = 30;  // length of a stretch at full narrowing, drawn lo..hi, ramps of 15 mm either end (ours:
  double collapsed_length_hi_mm = 80;  // ct00090's sigmoid is narrower than the capsule over arc 150-220 mm)
  double collapsed_radius_lo_mm = 8;   // mean wall distance from the centreline in a stretch, drawn lo..hi (ours: ct00090's sigmoid,
  double collapsed_radius_hi_mm = 11;  // median wall distance 8-11 mm per 10 mm of arc, nearest vertex 6.1-7.4 mm)
  double collapsed_flattening_hi = 0.2;  // front-to-back flattening of a stretch, 0..hi: wall distance x(1 -+ f) front-back / sideways (ours)
  double collapsed_fold_deg_hi = 65;     // deg, a stretch's lumen folds to and fro, its axis turning (0.6..1) x hi either way (ours: smoothed
                                         // over 8 mm, ct00090's sigmoid turns 126 deg within 20 mm, ct00060's 106; the family unfolded <= 80)
};

ColonModel GenerateRealisticColon(const RealisticParams& params, const std::string& name);

// a colon spec "gen:realistic:SEED" -> true and its seed; any other text -> false
// (and Error for a malformed gen: spec)
bool ParseGeneratedSpec(const std::string& spec, uint64_t* seed);

}  // namespace colonsim::geometry

#endif  // COLONSIM_GEOMETRY_GENERATOR_H_
