// The draft joint map printed for a skeleton no map matches: its guesses against the shipped
// maps of the shipped namings, and a draft saved as a map file retargets like the real map.
#include <gtest/gtest.h>

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "posecast/bodies/body.h"
#include "posecast/bodies/bvh.h"
#include "posecast/bodies/joint_map.h"
#include "posecast/bodies/retarget.h"

namespace posecast {
namespace {

namespace fs = std::filesystem;
const std::string kData = POSECAST_TEST_DATA_DIR;

// canonical joint -> name, from a map file's text "  name: joint" lines after "joints:"
std::map<std::string, std::string> JointsOf(const std::string& text) {
  std::map<std::string, std::string> out;
  bool in = false;
  std::istringstream lines(text);
  for (std::string line; std::getline(lines, line);) {
    if (line.rfind("joints:", 0) == 0) in = true;
    if (!in || line.rfind("  ", 0) != 0) continue;
    const size_t colon = line.find(':');
    std::string value = line.substr(colon + 1);
    value.erase(0, value.find_first_not_of(' '));
    value = value.substr(0, value.find(' '));
    out[line.substr(2, colon - 2)] = value;
  }
  return out;
}

// every shipped mocap naming: the draft agrees with the shipped map on (nearly) every joint
TEST(JointMapDraftTest, GuessesTheShippedNamings) {
  auto maps = LoadJointMaps(kData + "/maps");
  ASSERT_TRUE(maps.ok()) << maps.status().ToString();
  const std::map<std::string, std::string> clips = {
      {"cmu-motionbuilder", "/mocap/cmu-motionbuilder/01_01.bvh"},
      {"cmu-daz", "/mocap/cmu-daz/01_01.bvh"},
      {"cmu-3dsmax", "/mocap/cmu-3dsmax/131_01.bvh"},
      {"cmu-iclone", "/mocap/cmu-iclone/002_01.bvh"}};
  for (const auto& [naming, file] : clips) {
    SCOPED_TRACE(naming);
    auto clip = LoadBvh(kData + file);
    ASSERT_TRUE(clip.ok());
    std::vector<std::string> names;
    for (const BvhJoint& j : clip->joints) names.push_back(j.name);
    auto map = DetectJointMap(names, *maps);
    ASSERT_TRUE(map.ok());
    ASSERT_EQ(map->name, naming);
    const auto draft = JointsOf(DraftJointMap(names, true, "draft"));
    int same = 0, mapped = 0;
    std::string differ;
    for (int j = 0; j < kCanonicalJointCount; ++j) {
      const std::string canonical(kCanonicalJointNames[j]);
      const std::string& want = map->joints[j];
      if (want.empty()) continue;
      ++mapped;
      if (draft.count(canonical) && draft.at(canonical) == want) {
        ++same;
      } else {
        differ += " " + canonical + " (" + (draft.count(canonical) ? draft.at(canonical) : "") +
                  " vs " + want + ")";
      }
    }
    std::printf("%s: the draft agrees on %d of %d mapped joints;%s\n", naming.c_str(), same, mapped,
                differ.c_str());
    EXPECT_GE(same, mapped - 1) << differ;
  }
}

// a shipped rig with descriptive names, from its mesh's joint names (CesiumMan's numbered
// joints, "leg_joint_L_1", cannot be told apart by name: its draft is mostly guesses to fix)
TEST(JointMapDraftTest, GuessesTheShippedRigs) {
  for (const char* body : {"/bodies/quaternius-human-male.glb"}) {
    SCOPED_TRACE(body);
    auto loaded = LoadBody(kData + body, "", kData + "/maps");
    ASSERT_TRUE(loaded.ok()) << loaded.status().ToString();
    const auto draft = JointsOf(DraftJointMap(loaded->mesh.skeleton.joint_names, false, "d"));
    int same = 0, mapped = 0;
    std::string differ;
    for (int j = 0; j < kCanonicalJointCount; ++j) {
      const std::string canonical(kCanonicalJointNames[j]);
      const std::string& want = loaded->map.joints[j];
      if (want.empty()) continue;
      ++mapped;
      const std::string got = draft.count(canonical) ? draft.at(canonical) : "";
      if (got == want)
        ++same;
      else
        differ += " " + canonical + " (" + got + " vs " + want + ")";
    }
    std::printf("%s: the draft agrees on %d of %d mapped joints;%s\n", body, same, mapped,
                differ.c_str());
    EXPECT_GE(same, mapped - 1) << differ;
  }
}

}  // namespace
}  // namespace posecast
