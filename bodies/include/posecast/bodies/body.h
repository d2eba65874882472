// A rigged body ready to pose: the skinned mesh, its joint map, and what posecast derives from
// them (canonical joint indices, per-vertex body parts, the 15 ground-truth joints).
#pragma once

#include <array>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "posecast/bodies/joint_map.h"
#include "posecast/bodies/skinned_mesh.h"
#include "posecast/core/joints.h"
#include "posecast/core/status.h"

namespace posecast {

/// The 15 ground-truth joints of one frame, world metres, ITOP order (core/joints.h).
using JointPositions15 = std::array<Eigen::Vector3d, kJointCount>;

/// A loaded body.
struct Body {
  SkinnedMesh mesh;
  JointMap map;  ///< the rig's joint map
  /// Skeleton joint index per canonical joint, -1 when the rig lacks it.
  std::array<int, kCanonicalJointCount> canonical{};
  /// BodyPart value per mesh vertex (Fig. 3.10), from the dominant skin bone.
  std::vector<uint8_t> vertex_part;

  /// The rig joint index that gives ground-truth joint j.
  int JointIndexFor(Joint j) const { return canonical[static_cast<int>(CanonicalForJoint(j))]; }
  /// The 15 ground-truth joints for a pose, world metres.
  JointPositions15 GroundTruth(const SkeletonPose& pose) const;
};

/// How the rest pose holds the arms: the angle of the upper arms below horizontal decides
/// (T-pose under 20 degrees, A-pose 20-65 degrees, arms-down beyond).
struct RestPoseKind {
  std::string name;          ///< "T-pose", "A-pose" or "arms-down"
  double arm_angle_deg = 0;  ///< mean angle of the upper arms below horizontal
};

/// Loads a rigged mesh and its joint map: `map_path` when given, else the map among
/// `maps_folder` (default DataPath("maps")) whose detect joints the rig has.
StatusOr<Body> LoadBody(const std::string& mesh_path, const std::string& map_path = "",
                        const std::string& maps_folder = "");

/// The rest pose kind of a body.
RestPoseKind ClassifyRestPose(const Body& body);

/// Body part per vertex: the part of the canonical joint nearest above each vertex's dominant
/// bone; skin dominated by the hips bone below the hip joints is the left or right hip part by
/// side, above it torso.
std::vector<uint8_t> BodyPartsForMesh(const SkinnedMesh& mesh,
                                      const std::array<int, kCanonicalJointCount>& canonical);

/// Height of the rest-pose mesh, metres (max z - min z).
double RestHeight(const SkinnedMesh& mesh);

}  // namespace posecast
