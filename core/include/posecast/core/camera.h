// The finite projective camera of the dissertation's Eq. (2.8)-(2.9).
//
// Frames: the world frame is right-handed, Z up, metres, floor at z = 0. The camera frame has
// x right, y down, z forward (optical axis), metres. Pixel (u, v) = (column, row) with (0, 0)
// the centre of the upper-left pixel; a pixel's footprint spans u - 0.5 .. u + 0.5.
//
// x_image ~ K R (X - C)  with  K = [[fx, skew, cx], [0, fy, cy], [0, 0, 1]]   (Eq. 2.9)
// where R rotates world vectors into the camera frame and C is the camera centre in world.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "posecast/core/status.h"

namespace posecast {

/// Intrinsics of Eq. (2.8): fx = c_f m_x, fy = c_f m_y, (cx, cy) = (m_x p_x, m_y p_y), in pixels.
struct CameraIntrinsics {
  int width = 0;          ///< image columns
  int height = 0;         ///< image rows
  double fx = 0, fy = 0;  ///< focal lengths, pixels
  double cx = 0, cy = 0;  ///< principal point, pixels
  double skew = 0;        ///< the s of Eq. (2.8), pixels

  /// Intrinsics for a pinhole with the given full fields of view (degrees), principal point at
  /// the image centre, no skew.
  static CameraIntrinsics FromFov(int width, int height, double fov_x_deg, double fov_y_deg);

  /// The 3x3 calibration matrix K.
  Eigen::Matrix3d K() const;
  /// Full horizontal and vertical fields of view in degrees (ignores skew).
  double fov_x_deg() const;
  double fov_y_deg() const;

  /// Checks sizes and focal lengths are positive and finite; the message names the field.
  Status Validate() const;

  /// Projects a camera-frame point (z > 0) to pixel coordinates (u, v).
  Eigen::Vector2d Project(const Eigen::Vector3d& p_camera) const;
  /// The camera-frame ray direction through pixel (u, v), with z = 1 (not unit length).
  Eigen::Vector3d Unproject(double u, double v) const;
};

/// Extrinsics: R (world to camera) and the camera centre C in world coordinates (Eq. 2.9).
struct CameraPose {
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();   ///< rows are the camera axes in world
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();  ///< metres, world frame

  /// A camera at `eye` looking at `target`, image up as close to `world_up` as possible.
  static CameraPose LookAt(const Eigen::Vector3d& eye, const Eigen::Vector3d& target,
                           const Eigen::Vector3d& world_up = Eigen::Vector3d::UnitZ());

  /// World point to camera frame: R (X - C).
  Eigen::Vector3d WorldToCamera(const Eigen::Vector3d& x_world) const {
    return R * (x_world - centre);
  }
  /// Camera-frame point to world: R^T x + C.
  Eigen::Vector3d CameraToWorld(const Eigen::Vector3d& x_camera) const {
    return R.transpose() * x_camera + centre;
  }
  /// The 3x4 matrix [R | -R C].
  Eigen::Matrix<double, 3, 4> Extrinsic() const;
};

/// A camera: intrinsics plus pose. Projection() is P = K R [I | -C] of Eq. (2.9).
struct Camera {
  CameraIntrinsics intrinsics;
  CameraPose pose;

  Eigen::Matrix<double, 3, 4> Projection() const { return intrinsics.K() * pose.Extrinsic(); }
  /// World point to pixel (u, v) and camera-frame depth z; returns false behind the camera.
  bool ProjectWorld(const Eigen::Vector3d& x_world, Eigen::Vector2d* uv, double* z) const;
};

}  // namespace posecast
