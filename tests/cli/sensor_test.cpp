// `posecast sensor`: the SR4000 preset's wall noise against distance as a user sees it, its
// integration-time range enforced with the key and the range named, and bad arguments refused.
#include <gtest/gtest.h>

#include <unistd.h>

#include <filesystem>
#include <regex>
#include <string>

#include "posecast/testing/cli_files.h"

namespace {

namespace fs = std::filesystem;
using posecast::testing::RunLogged;

class SensorCliTest : public ::testing::Test {
 protected:
  void SetUp() override {
    log_ = fs::temp_directory_path() / ("posecast_sensor_" + std::to_string(::getpid()) + ".log");
  }
  void TearDown() override { fs::remove(log_); }
  int Run(const std::string& args, std::string* out) {
    return RunLogged(std::string(POSECAST_CLI) + " sensor " + args, log_, out);
  }
  fs::path log_;
};

// the value of `column` (0-based, after the distance) in the table row of `distance`
std::string Cell(const std::string& out, const std::string& distance, int column) {
  std::smatch m;
  const std::regex row("\\n +" + distance + " +([^ \\n]+) +([^ \\n]+) +([^ \\n]+) +([^ \\n]+)");
  if (!std::regex_search(out, m, row)) return "";
  return m[column + 1];
}

TEST_F(SensorCliTest, PrintsTheAnchorAndTheSimulatedWall) {
  std::string out;
  ASSERT_EQ(Run("sr4000 --distances 0.5,1.3,3 --frames 40", &out), 0) << out;
  EXPECT_NE(out.find("integration:  8.5 ms (the sensor allows 0.3 to 25.8 ms)"), std::string::npos)
      << out;
  EXPECT_NE(out.find("anchored at 4.00 mm at 1.30 m and 8.5 ms"), std::string::npos) << out;
  // the closed form meets the anchor; the simulation is within its sampling error (40 frames)
  EXPECT_EQ(Cell(out, "1.30", 0), "4.00") << out;
  EXPECT_NEAR(std::stod(Cell(out, "1.30", 1)), 4.0, 0.4) << out;
  EXPECT_EQ(Cell(out, "1.30", 3), "100%") << out;
  // farther is noisier, and a white wall at 0.5 m saturates every pixel
  EXPECT_GT(std::stod(Cell(out, "3.00", 0)), 2.3 * 4.0) << out;
  EXPECT_EQ(Cell(out, "0.50", 3), "0%") << out;
}

TEST_F(SensorCliTest, IntegrationTimeOutsideTheSensorsRangeIsRefused) {
  std::string out;
  EXPECT_EQ(Run("sr4000 --frames 0 --set integration_time_s=0.04", &out), 1);
  EXPECT_NE(out.find("'integration_time_s' is 0.04 s, outside the sensor's range [0.0003, 0.0258]"),
            std::string::npos)
      << out;
  // a longer time in the range lowers the noise as 1 / sqrt(t)
  ASSERT_EQ(Run("sr4000 --frames 0 --distances 1.3 --set integration_time_s=0.0255", &out), 0);
  EXPECT_EQ(Cell(out, "1.30", 0), "2.31") << out;  // 4.0 * sqrt(8.5 / 25.5)
}

TEST_F(SensorCliTest, BadDistancesAndUnknownPresetsAreRefused) {
  std::string out;
  EXPECT_EQ(Run("sr4000 --distances 1,x", &out), 1);
  EXPECT_NE(out.find("--distances: 'x' is not a distance in (0, 100] m"), std::string::npos) << out;
  EXPECT_EQ(Run("no-such-camera", &out), 1);
  EXPECT_NE(out.find("unknown sensor preset 'no-such-camera'"), std::string::npos) << out;
}

}  // namespace
