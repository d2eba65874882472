// A draft joint map from a skeleton's joint names (joint_map.h): guesses by name, for the user
// to check.
#include <algorithm>
#include <cctype>
#include <string>
#include <vector>

#include "posecast/bodies/joint_map.h"

namespace posecast {
namespace {

enum class Side { kNone, kLeft, kRight };

std::string Lower(const std::string& s) {
  std::string out;
  for (char c : s) out += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return out;
}

// the letters and digits of a name, lower case ("mixamorig:LeftUpLeg" -> "mixamorigleftupleg")
std::string Squeezed(const std::string& s) {
  std::string out;
  for (char c : s)
    if (std::isalnum(static_cast<unsigned char>(c)))
      out += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return out;
}

// "Left..."/"left", a leading "L" before a capital ("LHipJoint"), or a separate "l" token
// ("thigh_l", "arm.L", "L_Foot")
Side SideOf(const std::string& name) {
  const std::string lower = Lower(name);
  if (lower.find("left") != std::string::npos) return Side::kLeft;
  if (lower.find("right") != std::string::npos) return Side::kRight;
  const size_t colon = name.rfind(':');
  const std::string base = colon == std::string::npos ? name : name.substr(colon + 1);
  if (base.size() > 1 && std::isupper(static_cast<unsigned char>(base[1]))) {
    if (base[0] == 'L' || base[0] == 'l') return Side::kLeft;
    if (base[0] == 'R' || base[0] == 'r') return Side::kRight;
  }
  std::string token;
  for (size_t i = 0; i <= lower.size(); ++i) {
    const char c = i < lower.size() ? lower[i] : '_';
    if (std::isalnum(static_cast<unsigned char>(c))) {
      token += c;
      continue;
    }
    if (token == "l") return Side::kLeft;
    if (token == "r") return Side::kRight;
    token.clear();
  }
  return Side::kNone;
}

struct Guess {
  CanonicalJoint joint;
  Side side;
  std::vector<const char*> words;  // in order of preference
  std::vector<const char*> not_words;
};

}  // namespace

std::string DraftJointMap(const std::vector<std::string>& joint_names, bool mocap,
                          const std::string& name) {
  using CJ = CanonicalJoint;
  const Side L = Side::kLeft, R = Side::kRight, N = Side::kNone;
  // limb words: the most specific first, and the words of the joints below excluded
  const std::vector<Guess> guesses = {
      {CJ::kHips, N, {"hips", "pelvis", "hip", "root"}, {"end"}},
      {CJ::kSpine, N, {"waist", "lowerback", "spine", "abdomen", "torso"}, {"end", "2", "3"}},
      {CJ::kChest,
       N,
       {"chest", "spine02", "spine2", "spine1", "spine01", "thorax", "upperback"},
       {"end"}},
      {CJ::kNeck, N, {"neck"}, {"end"}},
      {CJ::kHead, N, {"head"}, {"end", "top", "nub"}},
      {CJ::kLeftClavicle, L, {"clavicle", "collar", "shoulder"}, {}},
      {CJ::kLeftUpperArm,
       L,
       {"upperarm", "uparm", "humerus", "shldr", "arm", "shoulder"},
       {"fore", "lower", "low"}},
      {CJ::kLeftForearm, L, {"forearm", "lowerarm", "lowarm", "elbow"}, {}},
      {CJ::kLeftHand, L, {"hand", "wrist"}, {"end", "thumb", "index", "finger"}},
      {CJ::kRightClavicle, R, {"clavicle", "collar", "shoulder"}, {}},
      {CJ::kRightUpperArm,
       R,
       {"upperarm", "uparm", "humerus", "shldr", "arm", "shoulder"},
       {"fore", "lower", "low"}},
      {CJ::kRightForearm, R, {"forearm", "lowerarm", "lowarm", "elbow"}, {}},
      {CJ::kRightHand, R, {"hand", "wrist"}, {"end", "thumb", "index", "finger"}},
      {CJ::kLeftThigh, L, {"upleg", "thigh", "upperleg", "femur", "hip"}, {"joint"}},
      {CJ::kLeftShin, L, {"shin", "calf", "lowerleg", "knee", "leg"}, {"up"}},
      {CJ::kLeftFoot, L, {"foot", "ankle"}, {"end", "toe"}},
      {CJ::kLeftToe, L, {"toebase", "toe", "ball"}, {"end", "share"}},
      {CJ::kRightThigh, R, {"upleg", "thigh", "upperleg", "femur", "hip"}, {"joint"}},
      {CJ::kRightShin, R, {"shin", "calf", "lowerleg", "knee", "leg"}, {"up"}},
      {CJ::kRightFoot, R, {"foot", "ankle"}, {"end", "toe"}},
      {CJ::kRightToe, R, {"toebase", "toe", "ball"}, {"end", "share"}}};
  std::vector<bool> taken(joint_names.size(), false);
  std::vector<std::string> chosen(kCanonicalJointCount, "?");
  for (const Guess& g : guesses) {
    bool found = false;
    for (const char* word : g.words) {
      for (size_t i = 0; i < joint_names.size() && !found; ++i) {
        if (taken[i]) continue;
        const std::string s = Squeezed(joint_names[i]);
        if (s.find(word) == std::string::npos) continue;
        if (SideOf(joint_names[i]) != g.side) continue;
        bool excluded = false;
        for (const char* w : g.not_words) excluded |= s.find(w) != std::string::npos;
        if (excluded) continue;
        taken[i] = true;
        chosen[static_cast<int>(g.joint)] = joint_names[i];
        found = true;
      }
      if (found) break;
    }
  }
  std::string out =
      "# Joint map draft for '" + name +
      "', guessed from its joint names by posecast: check every line (a wrong guess retargets "
      "the wrong bone), replace each ? or delete its line (a joint may be unmapped), then save "
      "it as <maps folder>/" +
      name + ".yaml.\n# The skeleton's joints:";
  for (size_t i = 0; i < joint_names.size(); ++i)
    out += (i % 6 == 0 ? "\n#   " : ", ") + joint_names[i];
  out += "\nschema: posecast.joint_map/1\nname: " + name +
         "\nkind: " + (mocap ? "mocap\nup_axis: y  # the file's up axis: y or z\n" : "rig\n") +
         "detect: [";
  int listed = 0;
  for (CJ j : {CJ::kHips, CJ::kNeck, CJ::kLeftThigh, CJ::kRightShin}) {
    const std::string& c = chosen[static_cast<int>(j)];
    if (c == "?") continue;
    out += (listed++ ? ", " : "") + c;
  }
  out += "]\njoints:\n";
  for (int j = 0; j < kCanonicalJointCount; ++j)
    out += "  " + std::string(kCanonicalJointNames[j]) + ": " + chosen[j] + "\n";
  return out;
}

}  // namespace posecast
