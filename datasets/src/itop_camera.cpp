#include "posecast/datasets/itop_camera.h"

#include <cmath>

namespace posecast {

Eigen::Vector3d ItopTorso(const Eigen::Vector3d& neck, const Eigen::Vector3d& hip_centre) {
  return 0.5 * (neck + hip_centre);
}

JointPositions15 ToItopJoints(const JointPositions15& joints) {
  JointPositions15 out = joints;
  out[kItopTorsoIndex] = ItopTorso(joints[static_cast<int>(Joint::kNeck)],
                                   joints[static_cast<int>(Joint::kHipCentre)]);
  return out;
}

CameraIntrinsics ItopIntrinsics() {
  CameraIntrinsics k;
  k.width = 320;
  k.height = 240;
  k.fx = k.fy = 285.71;
  k.cx = 160.0;
  k.cy = 120.0;
  return k;
}

FrameRecord ResampleFrame(const FrameRecord& frame, const CameraIntrinsics& to) {
  FrameRecord out;
  // everything but the images: joints, occlusion fields, time
  out.joints_world = frame.joints_world;
  out.joint_occlusion = frame.joint_occlusion;
  out.joint_part_occluded = frame.joint_part_occluded;
  out.occluded_fraction = frame.occluded_fraction;
  out.occlusion_target = frame.occlusion_target;
  out.occluder_kind = frame.occluder_kind;
  out.part_pixels = frame.part_pixels;
  out.part_occluded = frame.part_occluded;
  out.time_s = frame.time_s;
  out.camera = frame.camera;
  out.camera.intrinsics = to;
  out.width = to.width;
  out.height = to.height;
  const size_t n = out.pixel_count();
  out.depth_m.assign(n, 0.0f);
  const bool labelled = !frame.labels.empty();
  if (labelled) out.labels.assign(n, 0);
  const CameraIntrinsics& from = frame.camera.intrinsics;
  for (int v = 0; v < to.height; ++v) {
    for (int u = 0; u < to.width; ++u) {
      // the output pixel's centre seen by the input camera, and the input pixel holding it
      const Eigen::Vector2d p = from.Project(to.Unproject(u, v));
      const double col = std::floor(p.x() + 0.5), row = std::floor(p.y() + 0.5);
      if (!(col >= 0 && col < frame.width && row >= 0 && row < frame.height)) continue;
      const size_t src = static_cast<size_t>(row) * frame.width + static_cast<size_t>(col);
      const size_t dst = static_cast<size_t>(v) * to.width + u;
      const float d = frame.depth_m[src];
      if (!(d > 0 && std::isfinite(d))) continue;
      out.depth_m[dst] = d;
      if (labelled) out.labels[dst] = frame.labels[src];
    }
  }
  return out;
}

}  // namespace posecast
