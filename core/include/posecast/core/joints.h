// The 15 ground-truth joints and the body parts shared by every posecast module.
//
// Joint order is the ITOP dataset's, which is also the order of every joint array posecast
// writes (joints.csv, the ITOP HDF5 files, the plug-in's buffers). Body parts are the vertices
// 2-15 of the dissertation's kinematic graph (Fig. 3.10), used for label images.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string_view>

namespace posecast {

/// The dissertation's 15 joints in ITOP order.
enum class Joint : uint8_t {
  kHead = 0,
  kNeck,
  kRightShoulder,
  kLeftShoulder,
  kRightElbow,
  kLeftElbow,
  kRightWrist,
  kLeftWrist,
  kHipCentre,
  kRightHip,
  kLeftHip,
  kRightKnee,
  kLeftKnee,
  kRightAnkle,
  kLeftAnkle,
};

inline constexpr int kJointCount = 15;

/// snake_case names in ITOP order: "head", "neck", "right_shoulder", ..., "left_ankle".
inline constexpr std::array<std::string_view, kJointCount> kJointNames = {
    "head",       "neck",        "right_shoulder", "left_shoulder", "right_elbow",
    "left_elbow", "right_wrist", "left_wrist",     "hip_centre",    "right_hip",
    "left_hip",   "right_knee",  "left_knee",      "right_ankle",   "left_ankle"};

inline std::string_view JointName(Joint j) { return kJointNames[static_cast<int>(j)]; }

/// Looks a joint up by its snake_case name.
std::optional<Joint> JointFromName(std::string_view name);

/// Index of the joint whose position mirrors j across the body's sagittal plane.
Joint MirroredJoint(Joint j);

/// Body parts of the dissertation's Fig. 3.10 (vertices 2-15). Label images store these values;
/// 0 means no body (background or occluder).
enum class BodyPart : uint8_t {
  kNone = 0,
  kTorso = 1,
  kHead,
  kLeftShoulder,
  kLeftUpperArm,
  kLeftLowerArm,
  kRightShoulder,
  kRightUpperArm,
  kRightLowerArm,
  kLeftHip,
  kLeftUpperLeg,
  kLeftLowerLeg,
  kRightHip,
  kRightUpperLeg,
  kRightLowerLeg,
};

inline constexpr int kBodyPartCount = 15;  ///< including kNone

/// snake_case names indexed by BodyPart value: "none", "torso", "head", ...
inline constexpr std::array<std::string_view, kBodyPartCount> kBodyPartNames = {
    "none",           "torso",           "head",
    "left_shoulder",  "left_upper_arm",  "left_lower_arm",
    "right_shoulder", "right_upper_arm", "right_lower_arm",
    "left_hip",       "left_upper_leg",  "left_lower_leg",
    "right_hip",      "right_upper_leg", "right_lower_leg"};

/// Looks a body part up by its snake_case name.
std::optional<BodyPart> BodyPartFromName(std::string_view name);

/// A joint's occlusion state (JointOcclusion, posecast/scenarios/simulation.h: 0..3) that is not
/// known: a dataset row of an older posecast, an empty `occlusion` cell of joints.csv.
inline constexpr uint8_t kJointOcclusionUnknown = 255;

/// The body part a joint lies in, for per-joint occlusion: head and neck the head, the hip
/// centre the torso, shoulders and hips their own parts, elbows and knees the upper arm and
/// leg, wrists and ankles the lower arm and leg.
BodyPart JointBodyPart(Joint j);

}  // namespace posecast
