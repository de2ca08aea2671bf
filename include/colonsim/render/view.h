// Camera geometry helpers shared by the CLI, the tests and the metrics: how to
// build a camera pose that looks somewhere, and where a 3D point lands in the
// image. Pixel coordinates: (0, 0) is the centre of the top-left pixel, so the
// image centre is ((width - 1) / 2, (height - 1) / 2).
#ifndef COLONSIM_RENDER_VIEW_H_
#define COLONSIM_RENDER_VIEW_H_

#include <Eigen/Core>

#include "colonsim/geometry/colon.h"
#include "colonsim/render/camera_config.h"

namespace colonsim::render {

// a pose at `eye_mm` looking along `forward` with the image's down direction
// as close as possible to `down_hint` (any vector not parallel to forward;
// if it is, a perpendicular is chosen)
geometry::Pose LookAlong(const Eigen::Vector3d& eye_mm, const Eigen::Vector3d& forward,
                         const Eigen::Vector3d& down_hint = Eigen::Vector3d::UnitZ());

// focal length in pixels for an image `width` wide with the config's field of view
double FocalLengthPx(const CameraConfig& config, int width);

// projects `point_mm` into the image of `camera`; false if it is behind the
// camera (z <= near). The pixel may lie outside the image.
bool ProjectPoint(const CameraConfig& config, int width, int height, const geometry::Pose& camera,
                  const Eigen::Vector3d& point_mm, Eigen::Vector2d* pixel);

// the view from the centreline at `arc_mm` looking down the lumen: forward
// is the chord to the point `look_ahead_mm` further on (smoother than the
// local tangent of a CT centreline), image down as close to `down_hint` as
// the forward direction allows
geometry::Pose CenterlineView(const geometry::Centerline& centerline, double arc_mm,
                              double look_ahead_mm = 15.0,
                              const Eigen::Vector3d& down_hint = Eigen::Vector3d::UnitZ());

}  // namespace colonsim::render

#endif  // COLONSIM_RENDER_VIEW_H_
