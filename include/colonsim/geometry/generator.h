// Procedural colons of rising complexity, from anatomy: rectum, sigmoid,
// descending colon, splenic flexure, transverse colon, hepatic flexure,
// ascending colon, caecum; haustral folds; the flexures as acute bends.
#ifndef COLONSIM_GEOMETRY_GENERATOR_H_
#define COLONSIM_GEOMETRY_GENERATOR_H_

#include <cstdint>
#include <string>

#include "colonsim/geometry/colon.h"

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

}  // namespace colonsim::geometry

#endif  // COLONSIM_GEOMETRY_GENERATOR_H_
