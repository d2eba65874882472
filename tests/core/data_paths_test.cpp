// The data search path: $POSECAST_DATA_PATH's folders in order, the user's folder, the shipped
// data last; the first folder holding a relative path wins; --data folders go in front in the
// order given.
#include "posecast/core/data_paths.h"

#include <gtest/gtest.h>

#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>

namespace posecast {
namespace {

namespace fs = std::filesystem;

class DataPathsTest : public ::testing::Test {
 protected:
  void SetUp() override {
    root_ = fs::temp_directory_path() / ("posecast_datapaths_" + std::to_string(::getpid()));
    fs::remove_all(root_);
    for (const char* d : {"a/presets", "b/presets", "xdg/posecast/maps", "shipped/maps"})
      fs::create_directories(root_ / d);
    std::ofstream(root_ / "b/presets/x.yaml") << "b";
    std::ofstream(root_ / "shipped/maps/m.yaml") << "shipped";
    std::ofstream(root_ / "xdg/posecast/maps/m.yaml") << "user";
    setenv("POSECAST_DATA_DIR", (root_ / "shipped").c_str(), 1);
    setenv("XDG_DATA_HOME", (root_ / "xdg").c_str(), 1);
    // an empty entry and a folder that does not exist are kept out / marked
    setenv(
        "POSECAST_DATA_PATH",
        ((root_ / "a").string() + "::" + (root_ / "b").string() + ":" + (root_ / "gone").string())
            .c_str(),
        1);
  }
  void TearDown() override { fs::remove_all(root_); }
  fs::path root_;
};

TEST_F(DataPathsTest, SearchPathIsTheEnvironmentsThenTheUsersThenTheShipped) {
  const std::vector<DataFolder> path = DataSearchPath();
  ASSERT_EQ(path.size(), 5u);
  EXPECT_EQ(path[0].path, (root_ / "a").string());
  EXPECT_EQ(path[1].path, (root_ / "b").string());
  EXPECT_EQ(path[2].path, (root_ / "gone").string());
  EXPECT_FALSE(path[2].exists);
  EXPECT_EQ(path[3].path, (root_ / "xdg/posecast").string());
  EXPECT_EQ(path[3].origin, "user");
  EXPECT_EQ(path[4].path, (root_ / "shipped").string());
  EXPECT_EQ(path[4].origin, "shipped");
  EXPECT_EQ(ShippedDataDir(), (root_ / "shipped").string());
}

TEST_F(DataPathsTest, TheFirstFolderHoldingAPathWins) {
  EXPECT_EQ(DataPath("presets/x.yaml"), (root_ / "b/presets/x.yaml").string());
  EXPECT_EQ(DataPath("maps/m.yaml"), (root_ / "xdg/posecast/maps/m.yaml").string());
  // nowhere: the shipped candidate, so that an error names a real place
  EXPECT_EQ(DataPath("presets/none.yaml"), (root_ / "shipped/presets/none.yaml").string());
  EXPECT_EQ(DataCandidates("presets/none.yaml").size(), 5u);
  const std::vector<std::string> maps = DataFolders("maps");
  ASSERT_EQ(maps.size(), 2u);
  EXPECT_EQ(maps[0], (root_ / "xdg/posecast/maps").string());
  EXPECT_EQ(maps[1], (root_ / "shipped/maps").string());
  EXPECT_NE(DataCandidatesText("maps").find((root_ / "gone/maps").string()), std::string::npos);
}

TEST_F(DataPathsTest, ARelativeXdgDataHomeIsIgnoredAsTheSpecificationSays) {
  setenv("XDG_DATA_HOME", "relative/dir", 1);
  setenv("HOME", root_.c_str(), 1);
  const std::vector<DataFolder> path = DataSearchPath();
  EXPECT_EQ(path[3].path, (root_ / ".local/share/posecast").string());
}

TEST_F(DataPathsTest, AddedFoldersGoInFrontInTheOrderGiven) {
  AddDataFolder((root_ / "b").string());
  AddDataFolder((root_ / "a").string());
  const std::vector<DataFolder> path = DataSearchPath();
  ASSERT_GE(path.size(), 2u);
  EXPECT_EQ(path[0].path, (root_ / "b").string());
  EXPECT_EQ(path[1].path, (root_ / "a").string());
}

// with $POSECAST_DATA_DIR unset, a test binary of the build tree uses the source tree's data
TEST(DataPathsLocateTest, ABuildTreeBinaryUsesTheSourceData) {
  unsetenv("POSECAST_DATA_DIR");
  EXPECT_EQ(fs::weakly_canonical(ShippedDataDir()), fs::weakly_canonical(POSECAST_TEST_DATA_DIR));
}

}  // namespace
}  // namespace posecast
