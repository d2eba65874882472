#include "posecast/bodies/joint_map.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "posecast/core/data_paths.h"
#include "posecast/core/file_read.h"

namespace posecast {
namespace {

using CJ = CanonicalJoint;

std::string At(const std::string& source, const YAML::Node& node) {
  const YAML::Mark m = node.Mark();
  if (m.line < 0) return source;
  return source + ":" + std::to_string(m.line + 1) + ":" + std::to_string(m.column + 1);
}

StatusOr<std::string> ReadText(const std::string& path) {
  return ReadInputFile(path, uint64_t{16} << 20, "joint map");
}

}  // namespace

std::optional<CanonicalJoint> CanonicalParent(CanonicalJoint j) {
  switch (j) {
    case CJ::kHips: return std::nullopt;
    case CJ::kSpine: return CJ::kHips;
    case CJ::kChest: return CJ::kSpine;
    case CJ::kNeck: return CJ::kChest;
    case CJ::kHead: return CJ::kNeck;
    case CJ::kLeftClavicle: return CJ::kChest;
    case CJ::kLeftUpperArm: return CJ::kLeftClavicle;
    case CJ::kLeftForearm: return CJ::kLeftUpperArm;
    case CJ::kLeftHand: return CJ::kLeftForearm;
    case CJ::kRightClavicle: return CJ::kChest;
    case CJ::kRightUpperArm: return CJ::kRightClavicle;
    case CJ::kRightForearm: return CJ::kRightUpperArm;
    case CJ::kRightHand: return CJ::kRightForearm;
    case CJ::kLeftThigh: return CJ::kHips;
    case CJ::kLeftShin: return CJ::kLeftThigh;
    case CJ::kLeftFoot: return CJ::kLeftShin;
    case CJ::kLeftToe: return CJ::kLeftFoot;
    case CJ::kRightThigh: return CJ::kHips;
    case CJ::kRightShin: return CJ::kRightThigh;
    case CJ::kRightFoot: return CJ::kRightShin;
    case CJ::kRightToe: return CJ::kRightFoot;
  }
  return std::nullopt;
}

bool CanonicalRequired(CanonicalJoint j) {
  return j != CJ::kLeftClavicle && j != CJ::kRightClavicle && j != CJ::kLeftToe &&
         j != CJ::kRightToe;
}

CanonicalJoint CanonicalForJoint(Joint j) {
  switch (j) {
    case Joint::kHead: return CJ::kHead;
    case Joint::kNeck: return CJ::kNeck;
    case Joint::kRightShoulder: return CJ::kRightUpperArm;
    case Joint::kLeftShoulder: return CJ::kLeftUpperArm;
    case Joint::kRightElbow: return CJ::kRightForearm;
    case Joint::kLeftElbow: return CJ::kLeftForearm;
    case Joint::kRightWrist: return CJ::kRightHand;
    case Joint::kLeftWrist: return CJ::kLeftHand;
    case Joint::kHipCentre: return CJ::kHips;
    case Joint::kRightHip: return CJ::kRightThigh;
    case Joint::kLeftHip: return CJ::kLeftThigh;
    case Joint::kRightKnee: return CJ::kRightShin;
    case Joint::kLeftKnee: return CJ::kLeftShin;
    case Joint::kRightAnkle: return CJ::kRightFoot;
    case Joint::kLeftAnkle: return CJ::kLeftFoot;
  }
  return CJ::kHips;
}

BodyPart BodyPartForCanonical(CanonicalJoint j) {
  switch (j) {
    case CJ::kHips:
    case CJ::kSpine:
    case CJ::kChest: return BodyPart::kTorso;
    case CJ::kNeck:
    case CJ::kHead: return BodyPart::kHead;
    case CJ::kLeftClavicle: return BodyPart::kLeftShoulder;
    case CJ::kLeftUpperArm: return BodyPart::kLeftUpperArm;
    case CJ::kLeftForearm:
    case CJ::kLeftHand: return BodyPart::kLeftLowerArm;
    case CJ::kRightClavicle: return BodyPart::kRightShoulder;
    case CJ::kRightUpperArm: return BodyPart::kRightUpperArm;
    case CJ::kRightForearm:
    case CJ::kRightHand: return BodyPart::kRightLowerArm;
    case CJ::kLeftThigh: return BodyPart::kLeftUpperLeg;
    case CJ::kLeftShin:
    case CJ::kLeftFoot:
    case CJ::kLeftToe: return BodyPart::kLeftLowerLeg;
    case CJ::kRightThigh: return BodyPart::kRightUpperLeg;
    case CJ::kRightShin:
    case CJ::kRightFoot:
    case CJ::kRightToe: return BodyPart::kRightLowerLeg;
  }
  return BodyPart::kNone;
}

std::optional<CanonicalJoint> CanonicalFromName(std::string_view name) {
  for (int i = 0; i < kCanonicalJointCount; ++i)
    if (kCanonicalJointNames[i] == name) return static_cast<CanonicalJoint>(i);
  return std::nullopt;
}

bool JointMap::Matches(const std::vector<std::string>& joint_names) const {
  if (detect.empty()) return false;
  for (const std::string& d : detect)
    if (std::find(joint_names.begin(), joint_names.end(), d) == joint_names.end()) return false;
  return true;
}

StatusOr<JointMap> ParseJointMap(const std::string& yaml_text, const std::string& source) {
  YAML::Node root;
  try {
    root = YAML::Load(yaml_text);
  } catch (const YAML::ParserException& e) {
    return InvalidArgumentError(source + ":" + std::to_string(e.mark.line + 1) + ":" +
                                std::to_string(e.mark.column + 1) + ": " + e.msg);
  }
  if (!root.IsMap()) return InvalidArgumentError(source + ": expected a YAML mapping");
  JointMap map;
  map.source = source;
  try {
    for (const auto& kv : root) {
      const std::string key = kv.first.as<std::string>();
      const YAML::Node& v = kv.second;
      if (key == "schema") {
        if (v.as<std::string>() != "posecast.joint_map/1")
          return InvalidArgumentError(At(source, v) +
                                      ": 'schema' must be posecast.joint_map/1, got '" +
                                      v.as<std::string>() + "'");
      } else if (key == "name") {
        map.name = v.as<std::string>();
      } else if (key == "kind") {
        const std::string kind = v.as<std::string>();
        if (kind == "mocap")
          map.kind = JointMap::Kind::kMocap;
        else if (kind == "rig")
          map.kind = JointMap::Kind::kRig;
        else
          return InvalidArgumentError(At(source, v) + ": 'kind' must be mocap or rig, got '" +
                                      kind + "'");
      } else if (key == "up_axis") {
        const std::string axis = v.as<std::string>();
        if (axis != "y" && axis != "z")
          return InvalidArgumentError(At(source, v) + ": 'up_axis' must be y or z, got '" + axis +
                                      "'");
        map.up_axis = axis[0];
      } else if (key == "detect") {
        if (!v.IsSequence())
          return InvalidArgumentError(At(source, v) + ": 'detect' must be a list of joint names");
        for (const auto& d : v) map.detect.push_back(d.as<std::string>());
      } else if (key == "joints") {
        if (!v.IsMap())
          return InvalidArgumentError(At(source, v) +
                                      ": 'joints' must map canonical joints to names");
        for (const auto& j : v) {
          const std::string cname = j.first.as<std::string>();
          const auto cj = CanonicalFromName(cname);
          if (!cj)
            return InvalidArgumentError(At(source, j.first) + ": unknown canonical joint '" +
                                        cname +
                                        "' (expected one of hips, spine, chest, neck, head, "
                                        "left_/right_ clavicle, upper_arm, forearm, hand, thigh, "
                                        "shin, foot, toe)");
          std::string& slot = map.joints[static_cast<int>(*cj)];
          if (!slot.empty())
            return InvalidArgumentError(At(source, j.first) + ": canonical joint '" + cname +
                                        "' mapped twice");
          slot = j.second.as<std::string>();
        }
      } else {
        return InvalidArgumentError(At(source, kv.first) + ": unknown key '" + key +
                                    "' (expected schema, name, kind, up_axis, detect, joints)");
      }
    }
  } catch (const YAML::Exception& e) {
    return InvalidArgumentError(source + ":" + std::to_string(e.mark.line + 1) + ": " + e.msg);
  }
  if (map.name.empty()) return InvalidArgumentError(source + ": missing key 'name'");
  for (int i = 0; i < kCanonicalJointCount; ++i) {
    const auto cj = static_cast<CanonicalJoint>(i);
    if (CanonicalRequired(cj) && map.joints[i].empty())
      return InvalidArgumentError(source + ": 'joints' lacks required canonical joint '" +
                                  std::string(kCanonicalJointNames[i]) + "'");
  }
  return map;
}

StatusOr<JointMap> LoadJointMap(const std::string& path) {
  POSECAST_ASSIGN_OR_RETURN(std::string text, ReadText(path));
  return ParseJointMap(text, path);
}

// The *.yaml maps of one folder, sorted by file name.
static StatusOr<std::vector<JointMap>> LoadMapFolder(const std::string& folder) {
  std::error_code ec;
  std::vector<std::string> files;
  for (const auto& e : std::filesystem::directory_iterator(folder, ec))
    if (e.path().extension() == ".yaml") files.push_back(e.path().string());
  if (ec) return NotFoundError(folder + ": cannot list joint maps: " + ec.message());
  std::sort(files.begin(), files.end());
  std::vector<JointMap> maps;
  for (const std::string& f : files) {
    POSECAST_ASSIGN_OR_RETURN(JointMap m, LoadJointMap(f));
    maps.push_back(std::move(m));
  }
  return maps;
}

StatusOr<std::vector<JointMap>> LoadJointMaps(const std::string& folder) {
  if (!folder.empty()) {
    POSECAST_ASSIGN_OR_RETURN(std::vector<JointMap> maps, LoadMapFolder(folder));
    if (maps.empty()) return NotFoundError(folder + ": no joint maps (*.yaml)");
    return maps;
  }
  // every maps/ folder of the data search path, the user's first: a map whose name an earlier
  // folder already has is shadowed, so a user's edited copy of a shipped map replaces it
  std::vector<JointMap> maps;
  for (const std::string& dir : DataFolders("maps")) {
    POSECAST_ASSIGN_OR_RETURN(std::vector<JointMap> found, LoadMapFolder(dir));
    for (JointMap& m : found) {
      const bool shadowed = std::any_of(maps.begin(), maps.end(),
                                        [&](const JointMap& have) { return have.name == m.name; });
      if (!shadowed) maps.push_back(std::move(m));
    }
  }
  if (maps.empty())
    return NotFoundError("no joint maps (*.yaml) in the data search path (searched " +
                         DataCandidatesText("maps") + ")");
  return maps;
}

std::string JointMapFolderHint(const std::string& maps_folder) {
  if (!maps_folder.empty()) return maps_folder;
  // the first folder of the search path that is not the shipped data: the user's own
  std::string own;
  for (const DataFolder& f : DataSearchPath())
    if (f.origin != "shipped" && own.empty())
      own = (std::filesystem::path(f.path) / "maps").string();
  return (own.empty() ? DataPath("maps") : own) + " (searched " + DataCandidatesText("maps") + ")";
}

StatusOr<JointMap> DetectJointMap(const std::vector<std::string>& joint_names,
                                  const std::vector<JointMap>& maps,
                                  const std::string& maps_folder) {
  std::vector<const JointMap*> hits;
  for (const JointMap& m : maps)
    if (m.Matches(joint_names)) hits.push_back(&m);
  if (hits.size() == 1) return *hits[0];
  std::string names;
  for (const JointMap* m : hits) names += (names.empty() ? "" : ", ") + m->name;
  if (hits.size() > 1)
    return InvalidArgumentError("skeleton matches several joint maps (" + names +
                                "); name one explicitly");
  for (const JointMap& m : maps) names += (names.empty() ? "" : ", ") + m.name;
  return NotFoundError("no joint map matches this skeleton (known namings: " + names +
                       "); add a map file for it to " + JointMapFolderHint(maps_folder) +
                       "; posecast body info and mocap info print a draft from its joint names");
}

StatusOr<std::array<int, kCanonicalJointCount>> ResolveJointMap(
    const JointMap& map, const std::vector<std::string>& joint_names) {
  std::array<int, kCanonicalJointCount> index;
  index.fill(-1);
  for (int i = 0; i < kCanonicalJointCount; ++i) {
    const std::string& name = map.joints[i];
    if (name.empty()) continue;
    const auto it = std::find(joint_names.begin(), joint_names.end(), name);
    if (it == joint_names.end())
      return NotFoundError(map.source + ": '" + std::string(kCanonicalJointNames[i]) +
                           "' maps to joint '" + name + "', which the skeleton does not have");
    index[i] = static_cast<int>(it - joint_names.begin());
  }
  return index;
}

}  // namespace posecast
