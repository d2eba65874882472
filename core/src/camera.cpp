#include "posecast/core/camera.h"

#include <cmath>
#include <string>

namespace posecast {
namespace {

double Deg2Rad(double d) { return d * M_PI / 180.0; }
double Rad2Deg(double r) { return r * 180.0 / M_PI; }

}  // namespace

CameraIntrinsics CameraIntrinsics::FromFov(int width, int height, double fov_x_deg,
                                           double fov_y_deg) {
  CameraIntrinsics k;
  k.width = width;
  k.height = height;
  k.fx = 0.5 * width / std::tan(0.5 * Deg2Rad(fov_x_deg));
  k.fy = 0.5 * height / std::tan(0.5 * Deg2Rad(fov_y_deg));
  k.cx = 0.5 * width - 0.5;
  k.cy = 0.5 * height - 0.5;
  return k;
}

Eigen::Matrix3d CameraIntrinsics::K() const {
  Eigen::Matrix3d k;
  k << fx, skew, cx, 0, fy, cy, 0, 0, 1;
  return k;
}

double CameraIntrinsics::fov_x_deg() const { return Rad2Deg(2 * std::atan(0.5 * width / fx)); }
double CameraIntrinsics::fov_y_deg() const { return Rad2Deg(2 * std::atan(0.5 * height / fy)); }

Status CameraIntrinsics::Validate() const {
  auto bad = [](const char* key, double v, const char* want) {
    return InvalidArgumentError(std::string("'") + key + "' must be " + want + ", got " +
                                std::to_string(v));
  };
  if (width <= 0 || width > 16384) return bad("width", width, "in [1, 16384] pixels");
  if (height <= 0 || height > 16384) return bad("height", height, "in [1, 16384] pixels");
  if (!(fx > 0) || !std::isfinite(fx)) return bad("fx", fx, "a positive finite number of pixels");
  if (!(fy > 0) || !std::isfinite(fy)) return bad("fy", fy, "a positive finite number of pixels");
  if (!std::isfinite(cx)) return bad("cx", cx, "finite");
  if (!std::isfinite(cy)) return bad("cy", cy, "finite");
  if (!std::isfinite(skew)) return bad("skew", skew, "finite");
  return Status::Ok();
}

Eigen::Vector2d CameraIntrinsics::Project(const Eigen::Vector3d& p) const {
  const double x = p.x() / p.z(), y = p.y() / p.z();
  return {fx * x + skew * y + cx, fy * y + cy};
}

Eigen::Vector3d CameraIntrinsics::Unproject(double u, double v) const {
  const double y = (v - cy) / fy;
  const double x = (u - cx - skew * y) / fx;
  return {x, y, 1.0};
}

CameraPose CameraPose::LookAt(const Eigen::Vector3d& eye, const Eigen::Vector3d& target,
                              const Eigen::Vector3d& world_up) {
  CameraPose pose;
  pose.centre = eye;
  Eigen::Vector3d z = (target - eye).normalized();
  Eigen::Vector3d up = world_up.normalized();
  if (std::abs(z.dot(up)) > 0.999)
    up = std::abs(z.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
  // x right = forward x up, y down = forward x right: a right-handed frame with z forward
  const Eigen::Vector3d x = z.cross(up).normalized();
  const Eigen::Vector3d y = z.cross(x);
  pose.R.row(0) = x.transpose();
  pose.R.row(1) = y.transpose();
  pose.R.row(2) = z.transpose();
  return pose;
}

Eigen::Matrix<double, 3, 4> CameraPose::Extrinsic() const {
  Eigen::Matrix<double, 3, 4> e;
  e.leftCols<3>() = R;
  e.col(3) = -R * centre;
  return e;
}

bool Camera::ProjectWorld(const Eigen::Vector3d& x_world, Eigen::Vector2d* uv, double* z) const {
  const Eigen::Vector3d p = pose.WorldToCamera(x_world);
  if (z) *z = p.z();
  if (p.z() <= 0) return false;
  if (uv) *uv = intrinsics.Project(p);
  return true;
}

}  // namespace posecast
