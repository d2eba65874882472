// A user's own data through the command line: a motion-capture naming no shipped map knows is
// refused with the folders searched; the user's map, in a `--data` folder, in
// $POSECAST_DATA_PATH or in the user's folder ($XDG_DATA_HOME/posecast), is found by `mocap
// info` and by `generate` (whose plug-in sees the same search path); a user's file shadows the
// shipped one of the same relative path, and `posecast data` says which is used.
#include <gtest/gtest.h>

#include <unistd.h>

#include <sys/wait.h>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>
#include "posecast/testing/cli_files.h"

namespace {

namespace fs = std::filesystem;
using posecast::testing::ReadAll;

class UserDataTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("posecast_userdata_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_ / "mine" / "maps");
    fs::create_directories(dir_ / "xdg");
    // a CMU clip whose joints a studio renamed: "Hips" -> "rig_Hips", ...
    const std::string bvh =
        ReadAll(fs::path(POSECAST_TEST_DATA_DIR) / "mocap/cmu-3dsmax/131_01.bvh");
    ASSERT_FALSE(bvh.empty());
    std::ofstream(dir_ / "studio.bvh")
        << std::regex_replace(bvh, std::regex("(ROOT|JOINT) (\\w+)"), "$1 rig_$2");
    // its map, from the shipped one: every joint name prefixed, another naming's name
    std::string map = ReadAll(fs::path(POSECAST_TEST_DATA_DIR) / "maps/cmu-3dsmax.yaml");
    map = std::regex_replace(map, std::regex("name: cmu-3dsmax"), "name: studio");
    map = std::regex_replace(map, std::regex("(\\n  \\w+: )(\\w+)"), "$1rig_$2");
    map = std::regex_replace(map, std::regex("([\\[ ])(\\w+)(?=[,\\]])"), "$1rig_$2");
    std::ofstream(dir_ / "mine" / "maps" / "studio.yaml") << map;
  }
  void TearDown() override { fs::remove_all(dir_); }

  // runs the CLI with `env` before it and an empty user folder unless `env` names another
  int Posecast(const std::string& env, const std::string& args, std::string* out) {
    return posecast::testing::RunLogged(
        "env -u POSECAST_DATA_PATH XDG_DATA_HOME=" + (dir_ / "xdg").string() + " " + env + " " +
            POSECAST_CLI + " " + args,
        dir_ / "log.txt", out);
  }

  fs::path dir_;
};

TEST_F(UserDataTest, AnUnknownNamingNamesEveryFolderSearched) {
  std::string out;
  const std::string clip = (dir_ / "studio.bvh").string();
  EXPECT_EQ(Posecast("", "mocap info " + clip, &out), 0) << out;
  EXPECT_NE(out.find("no joint map matches"), std::string::npos) << out;
  // where to put the map (the user's folder), and every maps/ folder searched
  EXPECT_NE(out.find((dir_ / "xdg" / "posecast" / "maps").string()), std::string::npos) << out;
  EXPECT_NE(out.find(std::string(POSECAST_TEST_DATA_DIR) + "/maps"), std::string::npos) << out;
  // the draft names the renamed joints
  EXPECT_NE(out.find("hips: rig_Hips"), std::string::npos) << out;
}

TEST_F(UserDataTest, TheUsersMapIsFoundInEachPlaceOfTheSearchPath) {
  const std::string clip = (dir_ / "studio.bvh").string();
  std::string out;
  // --data DIR, before or after the subcommand
  ASSERT_EQ(Posecast("", "--data " + (dir_ / "mine").string() + " mocap info " + clip, &out), 0);
  EXPECT_NE(out.find("naming:     studio"), std::string::npos) << out;
  ASSERT_EQ(Posecast("", "mocap info " + clip + " --data " + (dir_ / "mine").string(), &out), 0);
  EXPECT_NE(out.find("naming:     studio"), std::string::npos) << out;
  // $POSECAST_DATA_PATH, with a folder that does not exist before it
  ASSERT_EQ(
      Posecast("POSECAST_DATA_PATH=" + (dir_ / "none").string() + ":" + (dir_ / "mine").string(),
               "mocap info " + clip, &out),
      0);
  EXPECT_NE(out.find("naming:     studio"), std::string::npos) << out;
  // the user's folder
  fs::create_directories(dir_ / "xdg" / "posecast");
  fs::copy(dir_ / "mine" / "maps", dir_ / "xdg" / "posecast" / "maps");
  ASSERT_EQ(Posecast("", "mocap info " + clip, &out), 0);
  EXPECT_NE(out.find("naming:     studio"), std::string::npos) << out;
  // a folder given to --data must exist
  EXPECT_NE(Posecast("", "--data " + (dir_ / "none").string() + " data", &out), 0);
  EXPECT_NE(out.find("none"), std::string::npos) << out;
}

TEST_F(UserDataTest, GenerateRetargetsTheStudioClipWithTheUsersMap) {
  const std::string scenario = R"(schema_version: 1
name: studio
seed: 3
frames: 3
bodies:
  - {name: male, file: bodies/quaternius-human-male.glb}
clips:
  - {file: )" + (dir_ / "studio.bvh").string() +
                               R"(, action: walk}
sensors:
  - {name: cam, preset: sr4000, follow: true, pose: {position: [0.0, -3.0, 1.0], look_at: [0.0, 0.0, 0.95]}}
outputs: {itop_h5: false}
)";
  std::ofstream(dir_ / "s.yaml") << scenario;
  std::string out;
  const std::string args =
      "generate " + (dir_ / "s.yaml").string() + " --out " + (dir_ / "out").string();
  // without the map the plug-in refuses the clip and names the folders it searched
  EXPECT_NE(Posecast("", args, &out), 0);
  EXPECT_NE(out.find("no joint map matches"), std::string::npos) << out;
  EXPECT_NE(out.find((dir_ / "xdg" / "posecast" / "maps").string()), std::string::npos) << out;
  ASSERT_EQ(Posecast("", args + " --data " + (dir_ / "mine").string(), &out), 0) << out;
  int depth_pngs = 0;
  for (const auto& e : fs::recursive_directory_iterator(dir_ / "out"))
    depth_pngs += e.path().parent_path().filename() == "depth" && e.path().extension() == ".png";
  EXPECT_EQ(depth_pngs, 3) << out;
}

TEST_F(UserDataTest, AUsersFileShadowsTheShippedOne) {
  fs::create_directories(dir_ / "mine" / "presets");
  fs::copy_file(fs::path(POSECAST_TEST_DATA_DIR) / "presets/sr4000.yaml",
                dir_ / "mine" / "presets" / "sr4000.yaml");
  std::string out;
  const std::string mine = "--data " + (dir_ / "mine").string();
  ASSERT_EQ(Posecast("", mine + " data presets/sr4000.yaml", &out), 0) << out;
  EXPECT_NE(out.find("presets/sr4000.yaml: " + (dir_ / "mine").string()), std::string::npos) << out;
  ASSERT_EQ(Posecast("", "data presets/sr4000.yaml", &out), 0) << out;
  EXPECT_NE(out.find("presets/sr4000.yaml: " + std::string(POSECAST_TEST_DATA_DIR)),
            std::string::npos)
      << out;
  // a map of a shipped naming's name replaces the shipped map; the listing says whose it is
  fs::copy_file(fs::path(POSECAST_TEST_DATA_DIR) / "maps/cmu-daz.yaml",
                dir_ / "mine" / "maps" / "my-daz.yaml");
  ASSERT_EQ(Posecast("", mine + " data", &out), 0) << out;
  EXPECT_NE(out.find("cmu-daz                " + (dir_ / "mine" / "maps" / "my-daz.yaml").string()),
            std::string::npos)
      << out;
  EXPECT_EQ(out.find("maps/cmu-daz.yaml"), std::string::npos) << out;
  // the search path, in order, with the folders that do not exist marked
  EXPECT_LT(out.find((dir_ / "mine").string()), out.find((dir_ / "xdg").string())) << out;
  EXPECT_NE(out.find("(does not exist)"), std::string::npos) << out;
  // an unknown preset names every place it looked
  EXPECT_NE(Posecast("", mine + " data presets/nope.yaml", &out), 0);
  EXPECT_NE(out.find((dir_ / "mine" / "presets" / "nope.yaml").string()), std::string::npos) << out;
}

}  // namespace
