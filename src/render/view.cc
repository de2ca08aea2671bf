#include "colonsim/render/view.h"

#include <algorithm>
#include <cmath>

namespace colonsim::render {

geometry::Pose LookAlong(const Eigen::Vector3d& eye_mm, const Eigen::Vector3d& forward,
                         const Eigen::Vector3d& down_hint) {
  Eigen::Vector3d z = forward.normalized();
  Eigen::Vector3d y = down_hint - down_hint.dot(z) * z;
  if (y.norm() < 1e-6 * std::max(1.0, down_hint.norm())) {
    // the hint is parallel to forward: any perpendicular will do
    y = z.unitOrthogonal();
  }
  y.normalize();
  Eigen::Vector3d x = y.cross(z);  // right-handed: x = y × z
  Eigen::Matrix3d r;
  r.col(0) = x;
  r.col(1) = y;
  r.col(2) = z;
  geometry::Pose pose;
  pose.position_mm = eye_mm;
  pose.orientation = Eigen::Quaterniond(r).normalized();
  return pose;
}

double FocalLengthPx(const CameraConfig& config, int width) {
  constexpr double kPi = 3.14159265358979323846;
  return 0.5 * width / std::tan(0.5 * config.fov_deg * kPi / 180.0);
}

bool ProjectPoint(const CameraConfig& config, int width, int height, const geometry::Pose& camera,
                  const Eigen::Vector3d& point_mm, Eigen::Vector2d* pixel) {
  Eigen::Vector3d b = camera.orientation.normalized().conjugate() * (point_mm - camera.position_mm);
  if (b.z() <= config.near_mm) return false;
  const double f = FocalLengthPx(config, width);
  // continuous image coordinates put the centre at width / 2; pixel centres
  // are at integers, hence the half-pixel shift
  *pixel = Eigen::Vector2d(0.5 * width + f * b.x() / b.z() - 0.5,
                           0.5 * height + f * b.y() / b.z() - 0.5);
  return true;
}

geometry::Pose CenterlineView(const geometry::Centerline& centerline, double arc_mm,
                              double look_ahead_mm, const Eigen::Vector3d& down_hint) {
  const double s = std::clamp(arc_mm, 0.0, centerline.length_mm());
  const Eigen::Vector3d eye = centerline.PointAt(s);
  Eigen::Vector3d forward = centerline.PointAt(s + look_ahead_mm) - eye;
  if (forward.norm() < 1e-6) forward = centerline.TangentAt(s);  // at the caecum end
  return LookAlong(eye, forward, down_hint);
}

}  // namespace colonsim::render
