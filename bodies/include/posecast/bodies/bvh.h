// BVH motion capture: hierarchy, channels and motion, parsed with errors that name file and line.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "posecast/core/status.h"

namespace posecast {

/// One channel of a BVH joint.
enum class BvhChannel { kXposition, kYposition, kZposition, kXrotation, kYrotation, kZrotation };

/// A joint of the BVH hierarchy (End Sites are not joints: they are stored on their parent).
struct BvhJoint {
  std::string name;
  int parent = -1;                                   ///< -1 for the root; parent < own index
  Eigen::Vector3d offset = Eigen::Vector3d::Zero();  ///< file units, parent frame
  std::vector<BvhChannel> channels;                  ///< in file order
  int first_channel = 0;                             ///< column of channels[0] in a motion row
  bool has_end_site = false;
  Eigen::Vector3d end_site = Eigen::Vector3d::Zero();  ///< End Site offset, file units
  int line = 0;                                        ///< line of the JOINT/ROOT keyword
};

/// Local transforms of every joint at one instant, in file units and the file's axes.
/// rotation[j] is the product of the joint's rotation channels in file order (BVH's
/// convention: a channel listed first is applied outermost), R = R_c1 * R_c2 * R_c3 with
/// angles in degrees; translation[j] is offset plus any position channels, per axis.
///
/// On the translation convention: Assimp's and Blender's importers take a position channel
/// as the whole local translation (the OFFSET is ignored once a joint is animated). That and
/// "offset + channels" agree whenever an animated joint's OFFSET is zero, which holds for
/// the cgspeed conversions and for the iClone clips rooted at RL_BoneRoot. The iClone clips
/// rooted at CC_Base_Hip have a hip OFFSET of 105 cm above the floor and Yposition values of
/// a few centimetres, so replacing would sink the pelvis into the floor: posecast follows the
/// data and adds (the zero pose then is all channels zero).
struct BvhPose {
  std::vector<Eigen::Quaterniond> rotation;
  std::vector<Eigen::Vector3d> translation;
};

/// A parsed BVH clip.
struct BvhClip {
  std::string source;            ///< file name used in messages
  std::vector<BvhJoint> joints;  ///< parents first
  int channel_count = 0;
  double frame_time_s = 0;  ///< seconds per frame, > 0
  Eigen::MatrixXd motion;   ///< frames x channel_count, degrees and file units
  /// True when frame 0 is an added reference pose (the cgspeed conversions' T-pose) rather than
  /// part of the capture. first_frame() skips it.
  bool has_reference_frame = false;
  /// What the reader accepted but a user should know, e.g. motion rows beyond the 'Frames:'
  /// count (read as the count says, as Blender and other readers do). One line each, naming
  /// the file and line.
  std::vector<std::string> warnings;

  int frame_count() const { return static_cast<int>(motion.rows()); }
  /// First frame of the capture proper: 1 when has_reference_frame, else 0.
  int first_frame() const { return has_reference_frame ? 1 : 0; }
  double rate_hz() const { return 1.0 / frame_time_s; }
  /// Duration of the capture proper in seconds, (frames - first_frame - 1) * frame_time.
  double duration_s() const;
  /// Index of the joint with this exact name, or -1.
  int JointIndex(const std::string& name) const;

  /// Local transforms at a stored frame; 0 <= frame < frame_count() is a checked
  /// precondition.
  BvhPose FramePose(int frame) const;
  /// Local transforms at time t seconds after first_frame(), clamped to the capture: slerp of
  /// rotations and linear interpolation of translations between neighbouring frames.
  BvhPose SamplePose(double t_s) const;
  /// The zero pose: every rotation identity, translations the offsets (the hierarchy's own
  /// reference pose, which posecast's retargeting uses as the source rest pose).
  BvhPose ZeroPose() const;
  /// Global (file-frame, file-unit) transforms of every joint for a pose:
  /// G_j = G_parent * T(translation[j]) * R(rotation[j]), G_root = T * R of the root. A joint's
  /// End Site is at G_j * end_site. The pose must have one entry per joint (checked).
  std::vector<Eigen::Isometry3d> GlobalTransforms(const BvhPose& pose) const;
};

/// The figures behind reference-frame detection (BvhParseOptions::kDetect). Rotation changes
/// are the mean over joints with rotation channels of the geodesic angle between a joint's
/// local rotations in two consecutive frames, in degrees.
struct ReferenceFrameEvidence {
  double first_change_deg = 0;   ///< change from frame 0 to frame 1
  double median_change_deg = 0;  ///< median change over frames i -> i + 1, i >= 1
  double max_change_deg = 0;     ///< largest change over frames i -> i + 1, i >= 1
  double first_round_share = 0;  ///< share of frame 0's rotation values that are whole degrees
  double max_round_share = 0;    ///< the largest such share over frames 1 and later

  static constexpr double kMinJumpDeg = 1.0;
  static constexpr double kJumpOverMedian = 5.0;
  static constexpr double kRoundMargin = 0.1;

  /// True when frame 0 looks like an added reference pose: the step from it into frame 1 is
  /// above kMinJumpDeg and kJumpOverMedian times the median step, and its share of
  /// whole-degree rotation values exceeds every later frame's by kRoundMargin. On the shipped
  /// clips the cgspeed MotionBuilder and Daz T-poses give jumps of 43x and 14x the median and
  /// round shares 0.76 and 0.20 above the rest; no 3ds Max or iClone clip exceeds 1.1x or 0.
  bool IsReferenceFrame() const;
};

/// Measures the evidence for an added reference pose at frame 0; clips with fewer than three
/// frames or no rotation channels give all zeros (not a reference frame).
ReferenceFrameEvidence MeasureReferenceFrame(const BvhClip& clip);

/// Options for parsing.
struct BvhParseOptions {
  /// How frame 0 is treated: detect an added reference pose, always skip it, or never.
  enum class ReferenceFrame { kDetect, kSkip, kKeep } reference_frame = ReferenceFrame::kDetect;
};

/// Parses BVH text; `source` names it in messages ("walk.bvh:812: ...").
///
/// Accepts any channel order, position channels on any joint, several ROOT blocks, joint
/// names with spaces, LF, CRLF or CR line endings, tabs, "Frames:"/"Frames :" and motion rows
/// wrapped over any number of lines (the motion is read as a stream of exactly
/// frames * channel_count numbers). Every malformed input gives kInvalidArgument with a
/// message "<source>:<line>: expected ...": truncated motion, numbers left over after it,
/// channel counts outside 1..6 or not matched by channel names, non-numbers, NaN or infinity,
/// a missing or non-positive Frames or Frame Time, duplicate joint names, unbalanced braces,
/// a missing HIERARCHY, ROOT or MOTION, an empty file. At most 10000 joints and 10^7 frames;
/// a frame count the remaining text cannot hold is never allocated for.
StatusOr<BvhClip> ParseBvh(const std::string& text, const std::string& source,
                           const BvhParseOptions& options = {});
/// Reads and parses a BVH file (at most 1 GiB); messages name the path as given. A file that
/// cannot be opened gives kNotFound.
StatusOr<BvhClip> LoadBvh(const std::string& path, const BvhParseOptions& options = {});

}  // namespace posecast
