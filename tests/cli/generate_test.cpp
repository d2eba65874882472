// `posecast generate` renders through the plug-in ABI; its files must equal the library's own.
#include <gtest/gtest.h>

#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "posecast/datasets/generator.h"
#include "posecast/scenarios/scenario.h"

namespace posecast {
namespace {

namespace fs = std::filesystem;

std::string ReadAll(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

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

}  // namespace
}  // namespace posecast
