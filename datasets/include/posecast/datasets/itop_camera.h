// What makes posecast's frames ITOP's: ITOP's joint 8 (the torso), ITOP's camera, the camera
// record an ITOP pair carries as HDF5 attributes, and the resampling of another sensor's frames
// to ITOP's camera.
//
// ITOP's 15 joints are posecast's (posecast/core/joints.h) but for index 8: ITOP's joint 8 is
// the torso, a point in the middle of the trunk, where posecast has the hip centre (the root of
// the retargeted skeleton, between the hip joints). posecast's ITOP pairs carry ITOP's torso at
// index 8; joints.csv and everything else keep the hip centre.
#pragma once

#include <optional>
#include <string>

#include "posecast/bodies/body.h"
#include "posecast/core/camera.h"
#include "posecast/datasets/dataset_writer.h"

namespace posecast {

/// The index of ITOP's torso in ITOP's joint order (posecast's Joint::kHipCentre there).
inline constexpr int kItopTorsoIndex = 8;
/// What the labels file's 'joint_8' attribute says joint 8 is.
inline constexpr const char* kItopTorsoDefinition = "torso: midpoint of neck and hip_centre";

/// ITOP's torso from posecast's joints, in any one frame: the midpoint of the neck and the hip
/// centre, (neck + hip_centre) / 2. A rig's own spine joints sit at heights that differ from
/// rig to rig and are not among the 15 joints a dataset records; the midpoint is computed alike
/// from any posecast joints (joints.csv, a plug-in's buffers), so truth and predictions meet.
Eigen::Vector3d ItopTorso(const Eigen::Vector3d& neck, const Eigen::Vector3d& hip_centre);

/// posecast's 15 joints (ITOP order, any frame) with joint 8 replaced by ItopTorso().
JointPositions15 ToItopJoints(const JointPositions15& joints);

/// The camera of the ITOP dataset, as ITOP distributes it (data/presets/itop.yaml): 320 x 240,
/// fx = fy = 285.71, cx = 160, cy = 120 pixels.
CameraIntrinsics ItopIntrinsics();

/// The camera an ITOP pair's frames were taken with, recorded as attributes of the root group
/// of both files ('width', 'height' int32; 'fx', 'fy', 'cx', 'cy' float64 pixels; 'sensor' and,
/// when resampled, 'resampled_from' strings) so that a loader that assumes ITOP's camera can
/// tell. The ITOP dataset's own files carry none.
struct ItopCamera {
  CameraIntrinsics intrinsics;  ///< of the frames in the file
  std::string sensor;           ///< the sensor preset's name, e.g. "sr4000"
  /// The preset the frames were rendered with before resampling; empty = not resampled.
  std::string resampled_from;
};

/// Frame `frame` reprojected into a camera with intrinsics `to` at the same centre and axes:
/// each output pixel takes the depth and label of the input pixel nearest to where its centre
/// projects (Unproject through `to`, Project through the frame's intrinsics, rounded), so no
/// depth is blended across an edge, a reading stays the reading it was (camera z is the same
/// in both cameras), and an output pixel outside the input image or on an invalid input pixel
/// holds no reading (depth 0, label 0). Joints and occlusion fields are copied; the occlusion
/// mask and amodal labels are dropped (the ITOP pair holds neither). The result's camera has
/// `to` as intrinsics, so joints project through it.
FrameRecord ResampleFrame(const FrameRecord& frame, const CameraIntrinsics& to);

}  // namespace posecast
