// Analytic depth frames for the feature tests and benchmark: capsules (and an optional floor
// and back wall) sphere-traced into a pinhole camera. Header-only; no renderer dependency.
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <vector>

#include "posecast/core/camera.h"
#include "posecast/core/depth_image.h"
#include "posecast/core/rng.h"

namespace posecast::testing {

/// A segment a-b swept by a ball of radius r, world frame, metres.
struct Capsule {
  Eigen::Vector3d a, b;
  double r;
  uint8_t label = 1;
};

struct SyntheticScene {
  std::vector<Capsule> capsules;
  bool floor = false;  ///< the plane z = 0
  double wall_y = 0;   ///< a wall at y = wall_y when > 0
};

inline double CapsuleDistance(const Capsule& c, const Eigen::Vector3d& p) {
  const Eigen::Vector3d ab = c.b - c.a;
  const double len2 = ab.squaredNorm();
  const double t = len2 > 0 ? std::clamp((p - c.a).dot(ab) / len2, 0.0, 1.0) : 0.0;
  return (p - (c.a + t * ab)).norm() - c.r;
}

/// SR4000-like intrinsics (176 x 144, 43.6 x 34.6 deg) at `eye` looking at `target`.
inline Camera Sr4000Camera(const Eigen::Vector3d& eye = Eigen::Vector3d(0, -2.5, 1.0),
                           const Eigen::Vector3d& target = Eigen::Vector3d(0, 0, 1.0)) {
  Camera cam;
  cam.intrinsics = CameraIntrinsics::FromFov(176, 144, 43.6, 34.6);
  cam.pose = CameraPose::LookAt(eye, target);
  return cam;
}

/// Sphere-traces the scene; depth = camera-frame z of the first hit, 0 where nothing is hit
/// within 8 m. Gaussian depth noise of `noise_m` (seeded) when positive. Labels: the capsule's
/// label, 0 for floor, wall and misses.
inline DepthImage RenderSynthetic(const SyntheticScene& scene, const Camera& cam,
                                  double noise_m = 0.0, uint64_t seed = 1) {
  DepthImage in;
  in.width = cam.intrinsics.width;
  in.height = cam.intrinsics.height;
  in.camera = cam;
  in.depth_m.assign(static_cast<size_t>(in.width) * in.height, 0.f);
  in.labels.assign(in.depth_m.size(), 0);
  Rng rng(seed);
  const Eigen::Matrix3d rt = cam.pose.R.transpose();
  for (int v = 0; v < in.height; ++v) {
    for (int u = 0; u < in.width; ++u) {
      const Eigen::Vector3d ray_cam = cam.intrinsics.Unproject(u, v).normalized();
      const Eigen::Vector3d dir = rt * ray_cam;
      double t = 0.05;
      bool hit = false;
      uint8_t label = 0;
      for (int step = 0; step < 400 && t < 8.0; ++step) {
        const Eigen::Vector3d p = cam.pose.centre + t * dir;
        double d = 1e9;
        label = 0;
        for (const Capsule& c : scene.capsules) {
          const double dc = CapsuleDistance(c, p);
          if (dc < d) {
            d = dc;
            label = c.label;
          }
        }
        if (scene.floor && p.z() < d) {
          d = p.z();
          label = 0;
        }
        if (scene.wall_y > 0 && scene.wall_y - p.y() < d) {
          d = scene.wall_y - p.y();
          label = 0;
        }
        if (d < 1e-6) {
          hit = true;
          break;
        }
        t += d;
      }
      if (!hit) continue;
      double z = t * ray_cam.z();
      if (noise_m > 0) z += rng.Normal(0.0, noise_m);
      in.depth_m[v * in.width + u] = static_cast<float>(z);
      in.labels[v * in.width + u] = label;
    }
  }
  return in;
}

/// Body poses of a simple stick figure standing at the origin, facing -Y (the default camera).
enum class StickPose {
  kArmsDown,
  kLeftArmUp,
  kRightArmUp,
  kBothArmsUp,
  kLeftArmSide,
  kLeftArmForward
};

/// The stick figure; "left" is the figure's +X side (image right for the default camera).
/// kRightArmUp is the exact mirror image (x -> -x) of kLeftArmUp.
inline SyntheticScene StickFigure(StickPose pose) {
  SyntheticScene s;
  auto add = [&](Eigen::Vector3d a, Eigen::Vector3d b, double r, uint8_t label) {
    s.capsules.push_back({a, b, r, label});
  };
  add({0, 0, 0.95}, {0, 0, 1.38}, 0.14, 1);         // torso
  add({0, 0, 1.60}, {0, 0, 1.62}, 0.10, 2);         // head
  add({0.10, 0, 0.88}, {0.11, 0, 0.08}, 0.065, 3);  // legs
  add({-0.10, 0, 0.88}, {-0.11, 0, 0.08}, 0.065, 3);
  const Eigen::Vector3d left_sh(0.22, 0, 1.40), right_sh(-0.22, 0, 1.40);
  const Eigen::Vector3d down_l(0.27, 0, 0.88), down_r(-0.27, 0, 0.88);
  const Eigen::Vector3d up_l(0.34, 0, 1.95), up_r(-0.34, 0, 1.95);
  Eigen::Vector3d left_hand = down_l, right_hand = down_r;
  switch (pose) {
    case StickPose::kArmsDown: break;
    case StickPose::kLeftArmUp: left_hand = up_l; break;
    case StickPose::kRightArmUp: right_hand = up_r; break;
    case StickPose::kBothArmsUp:
      left_hand = up_l;
      right_hand = up_r;
      break;
    case StickPose::kLeftArmSide: left_hand = Eigen::Vector3d(0.80, 0, 1.42); break;
    case StickPose::kLeftArmForward: left_hand = Eigen::Vector3d(0.24, -0.55, 1.40); break;
  }
  add(left_sh, left_hand, 0.045, 4);
  add(right_sh, right_hand, 0.045, 4);
  return s;
}

}  // namespace posecast::testing
