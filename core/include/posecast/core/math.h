// Small geometric helpers shared by the modules: rigid transforms and frame conversions.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace posecast {

/// A rotation followed by a translation: x' = rotation * x + translation.
struct RigidTransform {
  Eigen::Quaterniond rotation = Eigen::Quaterniond::Identity();
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();

  Eigen::Vector3d operator*(const Eigen::Vector3d& x) const { return rotation * x + translation; }
  RigidTransform operator*(const RigidTransform& o) const {
    return {rotation * o.rotation, rotation * o.translation + translation};
  }
  RigidTransform Inverse() const {
    const Eigen::Quaterniond inv = rotation.conjugate();
    return {inv, -(inv * translation)};
  }
  Eigen::Isometry3d ToIsometry() const {
    Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
    t.linear() = rotation.toRotationMatrix();
    t.translation() = translation;
    return t;
  }
};

/// Rotation that takes a Y-up frame (glTF, most BVH files) to the posecast Z-up world frame:
/// +90 degrees about X, so (x, y, z) -> (x, -z, y).
inline Eigen::Quaterniond YUpToZUp() {
  return Eigen::Quaterniond(Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitX()));
}

/// Spherical interpolation that takes the short way round (q and -q are the same rotation).
inline Eigen::Quaterniond SlerpShortest(const Eigen::Quaterniond& a, Eigen::Quaterniond b,
                                        double t) {
  if (a.dot(b) < 0) b.coeffs() = -b.coeffs();
  return a.slerp(t, b);
}

}  // namespace posecast
