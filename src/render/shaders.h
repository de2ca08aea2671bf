// GLSL sources of the endoscope view (internal to src/render).
#ifndef COLONSIM_SRC_RENDER_SHADERS_H_
#define COLONSIM_SRC_RENDER_SHADERS_H_

#include <string>

#include "colonsim/render/camera_config.h"

namespace colonsim::render::internal {

// each stage is compiled from kVersion, ShaderConstants, kNoiseLibrary and
// its own source
extern const char* const kVersion;
// the camera config as GLSL constants (kLight, kMucosa, ...): llvmpipe loads
// a uniform per pixel through a bounds-checked gather, ~18 instructions each,
// so the look is compiled in and only the matrices stay uniforms
std::string ShaderConstants(const CameraConfig& config, int width, int height);
// Noise(vec3) -> [-1, 1], used by both stages
extern const char* const kNoiseLibrary;
// attributes: 0 position (mm), 1 normal, 2 rest position (mm, texture anchor)
extern const char* const kVertexShader;
extern const char* const kFragmentShader;

}  // namespace colonsim::render::internal

#endif  // COLONSIM_SRC_RENDER_SHADERS_H_
