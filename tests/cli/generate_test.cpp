// `posecast generate` renders through the plug-in ABI; its files must equal the library's own.
#include <gtest/gtest.h>

#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "posecast/core/data_paths.h"
#include "posecast/datasets/generator.h"
#include "posecast/scenarios/scenario.h"
#include "posecast/testing/cli_files.h"

namespace posecast {
namespace {

namespace fs = std::filesystem;
using posecast::testing::ReadAll;

TEST(GenerateCliTest, FramesThroughTheAbiEqualTheLibrarysBytes) {
  const fs::path dir =
      fs::temp_directory_path() / ("posecast_gencli_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string yaml = R"(schema_version: 1
name: cli-walk
seed: 11
frames: 3
bodies:
  - {name: female, file: bodies/quaternius-human-female.glb}
clips:
  - {file: mocap/cmu-iclone/002_01.bvh, action: walk}
sensors:
  - name: cam
    preset: sr4000
    follow: true
    pose: {position: [1.0, -2.8, 1.1], look_at: [0.0, 0.0, 0.9]}
occluders:
  - {type: box, position: [0.3, -1.4, 0.4], size_m: [0.3, 0.6, 0.8]}
)";
  { std::ofstream(dir / "s.yaml") << yaml; }
  const std::string cmd = std::string(POSECAST_CLI) + " generate " + (dir / "s.yaml").string() +
                          " --out " + (dir / "cli").string() + " --plugin " + POSECAST_PLUGIN_FILE +
                          " > " + (dir / "log.txt").string() + " 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << ReadAll(dir / "log.txt");
  const std::string log = ReadAll(dir / "log.txt");
  EXPECT_NE(log.find("frames rendered through"), std::string::npos);
  // the end-to-end rate and where the time went
  EXPECT_NE(log.find("3 frames in "), std::string::npos) << log;
  EXPECT_NE(log.find(" frames/s (render "), std::string::npos) << log;
  EXPECT_NE(log.find("on a writer thread)"), std::string::npos) << log;
  // the serial writer gives the same bytes
  const std::string serial = std::string(POSECAST_CLI) + " generate " + (dir / "s.yaml").string() +
                             " --out " + (dir / "serial").string() + " --writer-threads 0" +
                             " --plugin " + POSECAST_PLUGIN_FILE + " > " +
                             (dir / "log0.txt").string() + " 2>&1";
  ASSERT_EQ(std::system(serial.c_str()), 0) << ReadAll(dir / "log0.txt");
  EXPECT_NE(ReadAll(dir / "log0.txt").find("serial)"), std::string::npos);

  auto scenario = LoadScenario((dir / "s.yaml").string());
  ASSERT_TRUE(scenario.ok()) << scenario.status().ToString();
  auto sim = Simulation::Create(*scenario);
  ASSERT_TRUE(sim.ok()) << sim.status().ToString();
  GenerateOptions o;
  o.out_dir = (dir / "lib").string();
  ASSERT_TRUE(Generate(**sim, o).ok());
  const fs::path a = dir / "cli" / "female_002_01_cam", b = dir / "lib" / "female_002_01_cam";
  for (const char* f :
       {"depth/000000.png", "depth/000002.png", "labels/000001.png", "joints.csv", "camera.json"}) {
    const std::string x = ReadAll(a / f);
    EXPECT_FALSE(x.empty()) << f;
    EXPECT_EQ(x, ReadAll(b / f)) << f;
    EXPECT_EQ(x, ReadAll(dir / "serial" / "female_002_01_cam" / f)) << f;
  }
  fs::remove_all(dir);
}

// A clip whose motion runs past its 'Frames:' count: generate names it on stderr, once, though
// two bodies wear it; a clean clip gives no warning.
TEST(GenerateCliTest, PrintsEachClipsWarningsOnce) {
  const fs::path dir =
      fs::temp_directory_path() / ("posecast_genwarn_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  std::string bvh = ReadAll(DataPath("mocap/cmu-iclone/002_01.bvh"));
  const size_t at = bvh.find("Frames:");
  ASSERT_NE(at, std::string::npos);
  const size_t end = bvh.find_first_of("\r\n", at);
  const int frames = std::stoi(bvh.substr(at + 7, end - at - 7));
  bvh.replace(at, end - at, "Frames: " + std::to_string(frames - 2));  // two rows beyond
  { std::ofstream(dir / "long.bvh", std::ios::binary) << bvh; }
  const std::string yaml = R"(schema_version: 1
name: cli-warn
seed: 3
frames: 1
bodies:
  - {name: female, file: bodies/quaternius-human-female.glb}
  - {name: male, file: bodies/quaternius-human-male.glb}
clips:
  - {file: long.bvh, action: walk}
  - {file: mocap/cmu-iclone/002_01.bvh, action: walk}
sensors:
  - name: cam
    preset: sr4000
    pose: {position: [1.0, -2.8, 1.1], look_at: [0.0, 0.0, 0.9]}
outputs: {itop_h5: false}
)";
  { std::ofstream(dir / "s.yaml") << yaml; }
  const std::string cmd = std::string(POSECAST_CLI) + " generate " + (dir / "s.yaml").string() +
                          " --out " + (dir / "out").string() + " --plugin " + POSECAST_PLUGIN_FILE +
                          " > " + (dir / "out.txt").string() + " 2> " + (dir / "err.txt").string();
  ASSERT_EQ(std::system(cmd.c_str()), 0) << ReadAll(dir / "err.txt");
  const std::string err = ReadAll(dir / "err.txt");
  const std::string want = "warning: clip " + (dir / "long.bvh").string() + ": ";
  const size_t first = err.find(want);
  ASSERT_NE(first, std::string::npos) << err;
  EXPECT_EQ(err.find(want, first + 1), std::string::npos) << "printed twice:\n" << err;
  EXPECT_NE(err.find("2 motion rows after the " + std::to_string(frames - 2)), std::string::npos)
      << err;
  EXPECT_EQ(err.find("002_01.bvh: "), std::string::npos) << "the clean clip warned:\n" << err;
  EXPECT_EQ(ReadAll(dir / "out.txt").find("warning"), std::string::npos);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace posecast
