// A scenario whose sensors cannot run in the machine's memory is refused before any frame,
// with the estimate and the limit, instead of dying in std::bad_alloc.
#include <unistd.h>

#include <filesystem>
#include <string>

#include <gtest/gtest.h>

#include "posecast/scenarios/simulation.h"

namespace posecast {
namespace {

Scenario OneSensor(const char* name) {
  Scenario s;
  s.source = "big.yaml";
  ScenarioSensor sensor;
  sensor.name = name;
  s.sensors.push_back(sensor);
  return s;
}

SensorPreset Preset(int width, int height) {
  SensorPreset p;
  p.intrinsics.width = width;
  p.intrinsics.height = height;
  return p;
}

TEST(FrameMemory, LargestSensorIsRefusedWithTheFigureAndTheLimit) {
  // 16384 x 16384 x 64 bytes x 1 sub-frame x (2 threads + 2) = 68.7 GB, against 16 GB
  const Status s =
      CheckFrameMemory(OneSensor("huge"), {Preset(16384, 16384)}, {1}, 2, uint64_t{16000000000});
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.message(),
            "big.yaml: sensor 'huge' (16384 x 16384 pixels) needs about 68.7 GB of frame buffers "
            "(64 bytes a pixel x 1 sub-frames x 4 frames in flight), more than the 16.0 GB this "
            "machine has available (MemAvailable); use a smaller sensor or fewer threads");
}

TEST(FrameMemory, UsualSensorPasses) {
  // 640 x 480 x 64 x 8 sub-frames x 4 = 629 MB
  EXPECT_TRUE(
      CheckFrameMemory(OneSensor("cam"), {Preset(640, 480)}, {8}, 2, uint64_t{1000000000}).ok());
  // unknown memory: nothing is refused
  EXPECT_TRUE(CheckFrameMemory(OneSensor("huge"), {Preset(16384, 16384)}, {1}, 2, 0).ok());
}

TEST(FrameMemory, ScenarioThatIsDevZeroIsRefusedByName) {
  const std::string path = (std::filesystem::temp_directory_path() /
                            ("posecast_zero_" + std::to_string(::getpid()) + ".yaml"))
                               .string();
  std::filesystem::remove(path);
  std::filesystem::create_symlink("/dev/zero", path);
  auto scenario = LoadScenario(path);
  std::filesystem::remove(path);
  ASSERT_FALSE(scenario.ok());
  EXPECT_EQ(scenario.status().message(),
            path + ": is a character device, expected a regular scenario file");
}

}  // namespace
}  // namespace posecast
