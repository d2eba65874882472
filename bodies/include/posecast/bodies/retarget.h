// Retargeting: BVH motion of any mapped naming transferred onto a rigged body.
//
// Method (posecast's own; no Debian library retargets between rigs):
// 1. The source is evaluated in the posecast world frame (the map's up axis turned to Z).
//    Its reference pose is the added T-pose of frame 0 when the clip has one (the cgspeed
//    conversions: it is the pose every naming of a capture shares), else the BVH zero pose
//    (all rotations identity, offsets only). The target's reference is its rest pose (T-pose or
//    A-pose).
// 2. A fixed alignment C_j per canonical joint takes the target's rest bone onto the source's
//    reference bone: the swing between the bone directions (joint to canonical child); for
//    hips and chest, which carry several children, a two-vector alignment (up the spine, and
//    left minus right thigh / upper arm); a leaf (hand, head, a foot without toe) takes the
//    alignment of its nearest driven ancestor. This absorbs T-pose vs A-pose and any difference
//    of bone axes.
// 3. In every frame a driven joint's world orientation is D_j(t) C_j Q_j(rest), with D_j(t) the
//    source joint's world rotation relative to its reference pose. Joints the map does not name
//    keep their rest rotation relative to their parent.
// 4. The hips follow the source: the midpoint of the two hip (thigh) joints, scaled by the
//    ratio of leg lengths (thigh + shin, rest vs zero pose), lands where the source's does, so
//    BVH units and where a naming puts its root joint never matter. The first frame's
//    hip-joint midpoint is put above the world origin, and a constant height offset puts the
//    feet on the floor: the 5th percentile over frames of the lowest foot's height above its
//    rest height is set to 0.
// 5. Frames are resampled to the requested rate by slerp of the source's local rotations.
// Bone lengths are the target's, so they are constant over every frame by construction.
#pragma once

#include <string>
#include <vector>

#include "posecast/bodies/body.h"
#include "posecast/bodies/bvh.h"
#include "posecast/bodies/joint_map.h"

namespace posecast {

/// Options of one retargeting run.
struct RetargetOptions {
  double fps = 0;              ///< output rate; 0 = the clip's own rate
  double start_s = 0;          ///< first output time, seconds after the clip's first_frame()
  double end_s = -1;           ///< last output time; negative = end of clip
  bool place_on_floor = true;  ///< step 4's height offset
  bool centre_start = true;    ///< step 4's horizontal offset
};

/// A clip posed onto a body, frame by frame.
struct RetargetedClip {
  std::string source;  ///< the BVH file
  std::string naming;  ///< the source joint map's name
  double fps = 0;
  double metres_per_source_unit = 0;     ///< the leg-length scale of step 4
  std::vector<double> times_s;           ///< per frame, from 0
  std::vector<SkeletonPose> poses;       ///< per frame, the body's skeleton pose
  std::vector<JointPositions15> joints;  ///< per frame, the 15 ground-truth joints (world m)

  int frame_count() const { return static_cast<int>(times_s.size()); }
};

/// Retargets `clip` (named by `source_map`) onto `body`.
StatusOr<RetargetedClip> Retarget(const Body& body, const BvhClip& clip, const JointMap& source_map,
                                  const RetargetOptions& options = {});

/// Convenience: loads the BVH, detects its naming among `maps_folder` (default DataPath("maps"))
/// and retargets it.
StatusOr<RetargetedClip> RetargetFile(const Body& body, const std::string& bvh_path,
                                      const RetargetOptions& options = {},
                                      const std::string& maps_folder = "");

}  // namespace posecast
