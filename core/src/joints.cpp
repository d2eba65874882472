#include "posecast/core/joints.h"

namespace posecast {

std::optional<Joint> JointFromName(std::string_view name) {
  for (int i = 0; i < kJointCount; ++i)
    if (kJointNames[i] == name) return static_cast<Joint>(i);
  return std::nullopt;
}

Joint MirroredJoint(Joint j) {
  switch (j) {
    case Joint::kRightShoulder: return Joint::kLeftShoulder;
    case Joint::kLeftShoulder: return Joint::kRightShoulder;
    case Joint::kRightElbow: return Joint::kLeftElbow;
    case Joint::kLeftElbow: return Joint::kRightElbow;
    case Joint::kRightWrist: return Joint::kLeftWrist;
    case Joint::kLeftWrist: return Joint::kRightWrist;
    case Joint::kRightHip: return Joint::kLeftHip;
    case Joint::kLeftHip: return Joint::kRightHip;
    case Joint::kRightKnee: return Joint::kLeftKnee;
    case Joint::kLeftKnee: return Joint::kRightKnee;
    case Joint::kRightAnkle: return Joint::kLeftAnkle;
    case Joint::kLeftAnkle: return Joint::kRightAnkle;
    default: return j;
  }
}

std::optional<BodyPart> BodyPartFromName(std::string_view name) {
  for (int i = 0; i < kBodyPartCount; ++i)
    if (kBodyPartNames[i] == name) return static_cast<BodyPart>(i);
  return std::nullopt;
}

BodyPart JointBodyPart(Joint j) {
  switch (j) {
    case Joint::kHead:
    case Joint::kNeck: return BodyPart::kHead;
    case Joint::kRightShoulder: return BodyPart::kRightShoulder;
    case Joint::kLeftShoulder: return BodyPart::kLeftShoulder;
    case Joint::kRightElbow: return BodyPart::kRightUpperArm;
    case Joint::kLeftElbow: return BodyPart::kLeftUpperArm;
    case Joint::kRightWrist: return BodyPart::kRightLowerArm;
    case Joint::kLeftWrist: return BodyPart::kLeftLowerArm;
    case Joint::kHipCentre: return BodyPart::kTorso;
    case Joint::kRightHip: return BodyPart::kRightHip;
    case Joint::kLeftHip: return BodyPart::kLeftHip;
    case Joint::kRightKnee: return BodyPart::kRightUpperLeg;
    case Joint::kLeftKnee: return BodyPart::kLeftUpperLeg;
    case Joint::kRightAnkle: return BodyPart::kRightLowerLeg;
    case Joint::kLeftAnkle: return BodyPart::kLeftLowerLeg;
  }
  return BodyPart::kNone;
}

}  // namespace posecast
