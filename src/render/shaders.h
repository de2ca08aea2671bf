// GLSL sources of the endoscope view (internal to src/render).
#ifndef COLONSIM_SRC_RENDER_SHADERS_H_
#define COLONSIM_SRC_RENDER_SHADERS_H_

namespace colonsim::render::internal {

// attributes: 0 position (mm), 1 normal, 2 rest position (mm, texture anchor)
extern const char* const kVertexShader;
extern const char* const kFragmentShader;

}  // namespace colonsim::render::internal

#endif  // COLONSIM_SRC_RENDER_SHADERS_H_
