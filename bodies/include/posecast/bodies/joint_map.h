// Joint maps: how one skeleton naming (a BVH convention or a mesh rig) names posecast's
// canonical joints. Each naming is a data file (data/maps/<name>.yaml); a user with a new BVH
// naming or a new rig adds a map file, not code.
//
// File format (schema posecast.joint_map/1):
//   schema: posecast.joint_map/1
//   name: cmu-motionbuilder        # how messages and `mocap info` call the naming
//   kind: mocap | rig
//   up_axis: y | z                 # mocap only: the file's up axis (default y)
//   detect: [Hips, LHipJoint, ...] # a skeleton uses this naming when all of these are present
//   joints:                        # canonical joint -> this naming's joint name
//     hips: Hips
//     ...
#pragma once

#include <array>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "posecast/core/joints.h"
#include "posecast/core/status.h"

namespace posecast {

/// posecast's canonical skeleton: the joints retargeting transfers between namings.
enum class CanonicalJoint : uint8_t {
  kHips,
  kSpine,
  kChest,
  kNeck,
  kHead,
  kLeftClavicle,
  kLeftUpperArm,
  kLeftForearm,
  kLeftHand,
  kRightClavicle,
  kRightUpperArm,
  kRightForearm,
  kRightHand,
  kLeftThigh,
  kLeftShin,
  kLeftFoot,
  kLeftToe,
  kRightThigh,
  kRightShin,
  kRightFoot,
  kRightToe,
};
inline constexpr int kCanonicalJointCount = 21;

/// snake_case names of the canonical joints, indexed by CanonicalJoint.
inline constexpr std::array<std::string_view, kCanonicalJointCount> kCanonicalJointNames = {
    "hips",       "spine",          "chest",           "neck",
    "head",       "left_clavicle",  "left_upper_arm",  "left_forearm",
    "left_hand",  "right_clavicle", "right_upper_arm", "right_forearm",
    "right_hand", "left_thigh",     "left_shin",       "left_foot",
    "left_toe",   "right_thigh",    "right_shin",      "right_foot",
    "right_toe"};

/// The canonical parent of a canonical joint (hips has none). Clavicles are optional: when a
/// naming has none, the upper arm hangs from the chest.
std::optional<CanonicalJoint> CanonicalParent(CanonicalJoint j);
/// Whether every naming must map this joint (clavicles and toes are optional).
bool CanonicalRequired(CanonicalJoint j);
/// The canonical joint whose position gives each of the 15 ground-truth joints (ITOP order):
/// head -> head, neck -> neck, shoulders -> upper arms, elbows -> forearms, wrists -> hands,
/// hip centre -> hips, hips -> thighs, knees -> shins, ankles -> feet.
CanonicalJoint CanonicalForJoint(Joint j);
/// The body part (Fig. 3.10) of skin dominated by a canonical joint's bone. Hips map to the
/// torso here; the left/right hip parts are assigned by side (see BodyPartsForMesh).
BodyPart BodyPartForCanonical(CanonicalJoint j);
/// Parses a canonical name such as "left_forearm".
std::optional<CanonicalJoint> CanonicalFromName(std::string_view name);

/// A naming's map.
struct JointMap {
  std::string name;
  std::string source;  ///< the file it was read from
  enum class Kind { kMocap, kRig } kind = Kind::kMocap;
  char up_axis = 'y';  ///< 'y' or 'z'
  std::vector<std::string> detect;
  /// This naming's joint name per canonical joint; empty when the naming lacks it.
  std::array<std::string, kCanonicalJointCount> joints;

  const std::string& Name(CanonicalJoint j) const { return joints[static_cast<int>(j)]; }
  /// True when every `detect` name is among `joint_names`.
  bool Matches(const std::vector<std::string>& joint_names) const;
};

/// Parses a map file's text; errors name `source`, the line and the key.
StatusOr<JointMap> ParseJointMap(const std::string& yaml_text, const std::string& source);
/// Reads a map file.
StatusOr<JointMap> LoadJointMap(const std::string& path);
/// Reads every *.yaml map of `folder`, sorted by file name. Without a folder: the maps/ folder
/// of every folder of the data search path (posecast/core/data_paths.h), the user's first; a
/// map whose `name` an earlier folder has is shadowed by it.
StatusOr<std::vector<JointMap>> LoadJointMaps(const std::string& folder = "");

/// Where a user puts a new map, for messages: `maps_folder` when given, else the maps/ folder
/// of the first non-shipped folder of the search path ($POSECAST_DATA_PATH's first, else
/// ~/.local/share/posecast), followed by "(searched ...)" naming every maps/ folder.
std::string JointMapFolderHint(const std::string& maps_folder = "");

/// A draft map file for a skeleton no map matches, for the user to check and save in the maps
/// folder: schema, `name`, `kind` (mocap with `up_axis: y`, or rig), a `detect` list of four of
/// its joints, and each canonical joint's guess by its name (hips, spine, chest, neck, head,
/// clavicle / collar, upper arm, forearm, hand, thigh / up leg, shin / leg, foot, toe; the side
/// from "Left", "L", "l" before a capital or "_l"), `?` where nothing fits. A comment lists
/// every joint name. Names alone cannot tell numbered joints apart ("leg_joint_L_1"): such a
/// draft is mostly guesses for the user to fix.
std::string DraftJointMap(const std::vector<std::string>& joint_names, bool mocap,
                          const std::string& name);

/// The map whose `detect` joints are all present in `joint_names`; NotFound listing the known
/// namings and where to add a map (JointMapFolderHint(maps_folder)) when none matches,
/// InvalidArgument when several do.
StatusOr<JointMap> DetectJointMap(const std::vector<std::string>& joint_names,
                                  const std::vector<JointMap>& maps,
                                  const std::string& maps_folder = "");

/// Per canonical joint, the index of the mapped joint in `joint_names` (-1 when not mapped).
/// Fails when a required canonical joint is missing or a mapped name is not in `joint_names`;
/// the message names the map file, the canonical key and the missing joint.
StatusOr<std::array<int, kCanonicalJointCount>> ResolveJointMap(
    const JointMap& map, const std::vector<std::string>& joint_names);

}  // namespace posecast
