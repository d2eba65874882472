// A parsed BvhClip: its poses and transforms, and the detection of an added reference pose
// at frame 0.
#include "posecast/bodies/bvh.h"

#include <algorithm>
#include <cmath>
#include <utility>
#include <vector>

#include "posecast/core/math.h"

namespace posecast {
namespace {

bool IsRotation(BvhChannel c) {
  return c == BvhChannel::kXrotation || c == BvhChannel::kYrotation || c == BvhChannel::kZrotation;
}

// 0, 1, 2 for the X, Y, Z channels of either kind
int Axis(BvhChannel c) { return static_cast<int>(c) % 3; }

// geodesic angle between two rotations, degrees
double AngleDeg(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b) {
  const double d = std::min(1.0, std::abs(a.dot(b)));
  return 2.0 * std::acos(d) * 180.0 / M_PI;
}

// mean over joints with rotation channels of the local rotation change between two frames
double MeanRotationChange(const BvhPose& a, const BvhPose& b, const std::vector<int>& joints) {
  double sum = 0;
  for (int j : joints) sum += AngleDeg(a.rotation[j], b.rotation[j]);
  return joints.empty() ? 0 : sum / joints.size();
}

// share of a frame's rotation values that are whole degrees (within 1e-6)
double RoundShare(const BvhClip& clip, int frame, const std::vector<int>& columns) {
  int round = 0;
  for (int c : columns) {
    const double v = clip.motion(frame, c);
    if (std::abs(v - std::round(v)) < 1e-6) ++round;
  }
  return columns.empty() ? 0 : static_cast<double>(round) / columns.size();
}

}  // namespace

ReferenceFrameEvidence MeasureReferenceFrame(const BvhClip& clip) {
  ReferenceFrameEvidence e;
  const int frames = clip.frame_count();
  std::vector<int> rotated_joints;
  std::vector<int> rotation_columns;
  for (int j = 0; j < static_cast<int>(clip.joints.size()); ++j) {
    const BvhJoint& joint = clip.joints[j];
    bool rotated = false;
    for (size_t k = 0; k < joint.channels.size(); ++k) {
      if (!IsRotation(joint.channels[k])) continue;
      rotated = true;
      rotation_columns.push_back(joint.first_channel + static_cast<int>(k));
    }
    if (rotated) rotated_joints.push_back(j);
  }
  if (frames < 3 || rotated_joints.empty()) return e;

  std::vector<double> changes;  // frame i -> i + 1 for i >= 1
  changes.reserve(frames - 2);
  BvhPose previous = clip.FramePose(1);
  e.first_change_deg = MeanRotationChange(clip.FramePose(0), previous, rotated_joints);
  for (int f = 2; f < frames; ++f) {
    BvhPose current = clip.FramePose(f);
    changes.push_back(MeanRotationChange(previous, current, rotated_joints));
    previous = std::move(current);
  }
  std::sort(changes.begin(), changes.end());
  e.median_change_deg = changes[changes.size() / 2];
  e.max_change_deg = changes.back();

  e.first_round_share = RoundShare(clip, 0, rotation_columns);
  for (int f = 1; f < frames; ++f) {
    e.max_round_share = std::max(e.max_round_share, RoundShare(clip, f, rotation_columns));
  }
  return e;
}

bool ReferenceFrameEvidence::IsReferenceFrame() const {
  // a jump into the capture far above the typical step (not above every later step: a
  // capture may hold an Euler flip or a glitch as large as the jump)
  const bool jump =
      first_change_deg > kMinJumpDeg && first_change_deg > kJumpOverMedian * median_change_deg;
  // a hand-made pose: clearly more whole-degree values than any frame of the capture
  const bool round = first_round_share >= max_round_share + kRoundMargin;
  return jump && round;
}

double BvhClip::duration_s() const {
  const int steps = frame_count() - first_frame() - 1;
  return steps > 0 ? steps * frame_time_s : 0.0;
}

int BvhClip::JointIndex(const std::string& name) const {
  for (size_t j = 0; j < joints.size(); ++j) {
    if (joints[j].name == name) return static_cast<int>(j);
  }
  return -1;
}

BvhPose BvhClip::FramePose(int frame) const {
  POSECAST_CHECK(frame >= 0 && frame < frame_count());
  BvhPose pose;
  pose.rotation.resize(joints.size(), Eigen::Quaterniond::Identity());
  pose.translation.resize(joints.size());
  for (size_t j = 0; j < joints.size(); ++j) {
    const BvhJoint& joint = joints[j];
    Eigen::Vector3d translation = joint.offset;
    Eigen::Quaterniond rotation = Eigen::Quaterniond::Identity();
    for (size_t k = 0; k < joint.channels.size(); ++k) {
      const double v = motion(frame, joint.first_channel + static_cast<Eigen::Index>(k));
      const int axis = Axis(joint.channels[k]);
      if (IsRotation(joint.channels[k])) {
        // R = R_c1 * R_c2 * R_c3: the first channel listed is the outermost rotation
        rotation = rotation * Eigen::Quaterniond(
                                  Eigen::AngleAxisd(v * M_PI / 180.0, Eigen::Vector3d::Unit(axis)));
      } else {
        translation[axis] += v;
      }
    }
    pose.rotation[j] = rotation.normalized();
    pose.translation[j] = translation;
  }
  return pose;
}

BvhPose BvhClip::SamplePose(double t_s) const {
  const int last = frame_count() - 1;
  const int first = std::min(first_frame(), last);
  double position = first + (std::isfinite(t_s) ? t_s / frame_time_s : 0.0);
  position = std::clamp(position, static_cast<double>(first), static_cast<double>(last));
  const int i0 = std::min(static_cast<int>(std::floor(position)), last);
  const int i1 = std::min(i0 + 1, last);
  const double alpha = position - i0;
  BvhPose a = FramePose(i0);
  if (i1 == i0 || alpha <= 0) return a;
  const BvhPose b = FramePose(i1);
  for (size_t j = 0; j < joints.size(); ++j) {
    a.rotation[j] = SlerpShortest(a.rotation[j], b.rotation[j], alpha);
    a.translation[j] = (1 - alpha) * a.translation[j] + alpha * b.translation[j];
  }
  return a;
}

BvhPose BvhClip::ZeroPose() const {
  BvhPose pose;
  pose.rotation.assign(joints.size(), Eigen::Quaterniond::Identity());
  pose.translation.resize(joints.size());
  for (size_t j = 0; j < joints.size(); ++j) pose.translation[j] = joints[j].offset;
  return pose;
}

std::vector<Eigen::Isometry3d> BvhClip::GlobalTransforms(const BvhPose& pose) const {
  POSECAST_CHECK(pose.rotation.size() == joints.size() && pose.translation.size() == joints.size());
  std::vector<Eigen::Isometry3d> global(joints.size());
  for (size_t j = 0; j < joints.size(); ++j) {
    Eigen::Isometry3d local = Eigen::Isometry3d::Identity();
    local.linear() = pose.rotation[j].toRotationMatrix();
    local.translation() = pose.translation[j];
    const int parent = joints[j].parent;
    global[j] = parent < 0 ? local : global[parent] * local;
  }
  return global;
}

}  // namespace posecast
