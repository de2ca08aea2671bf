// The endoscope camera: an off-screen OpenGL (OSMesa, llvmpipe) rendering of
// the colon wall as seen from the capsule tip, lit by a light at the tip.
// No GL types leak from here; each Renderer owns its own OSMesa context.
//
// Threads: a Renderer is used by one thread at a time. Several Renderers may
// live in one process and render concurrently on different threads; each
// makes its own context current on the calling thread before drawing.
#ifndef COLONSIM_RENDER_RENDERER_H_
#define COLONSIM_RENDER_RENDERER_H_

#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <vector>

#include "colonsim/common/image.h"
#include "colonsim/geometry/colon.h"
#include "colonsim/render/camera_config.h"

namespace colonsim::render {

class Renderer {
 public:
  // ------------------------------ construction -------------------------------
  // `mesh` is the rest wall (its vertices also anchor the mucosa texture, so
  // the vessels move with the tissue); `vertex_arc_mm` is each vertex's arc
  // length along the centreline (ColonModel::vertex_arc_mm), or empty; by it
  // the wall is drawn in compact pieces, each skipped where it lies wholly
  // outside the cone of the view or past the far plane. Throws Error if
  // OSMesa or the shaders fail.
  Renderer(const geometry::Mesh& mesh, const std::vector<float>& vertex_arc_mm, int width,
           int height, const CameraConfig& config);
  ~Renderer();
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;

  // ------------------------------- per episode -------------------------------
  // another look or sensor (domain randomisation; recompiles the shaders when
  // the config differs); `noise_seed` seeds the sensor noise from here on
  void SetConfig(const CameraConfig& config, uint64_t noise_seed);

  // -------------------------------- per step ---------------------------------
  // the deformed wall, same indexing as the mesh; recomputes vertex normals
  // (CPU, O(triangles)); the upload happens in the next Render
  void UpdateVertices(const std::vector<Eigen::Vector3f>& vertices_mm);
  // draws the view from `camera` (looks along body +z, image x = body +x,
  // image y = body +y). Returns an internal buffer (top row first) valid
  // until the next call.
  const Image& Render(const geometry::Pose& camera);

  // --------------------------------- queries ---------------------------------
  int width() const;
  int height() const;
  const CameraConfig& config() const;
  // triangles drawn by the last Render (for benchmarks)
  int last_triangles_drawn() const;
  // the automatic light control's share of the light for the next frame
  // (1 when off, and after SetConfig)
  double auto_light() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace colonsim::render

#endif  // COLONSIM_RENDER_RENDERER_H_
