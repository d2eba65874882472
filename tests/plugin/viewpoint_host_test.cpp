// The plain-C example host of ABI 1.4 on a tiny viewpoint model: its per-frame and summary lines
// parse, its errors are finite and small, both runs see frame 0 from the same pose, the adaptive
// sensor moves within the robot's speed, the same run prints the same bytes, and a missing
// viewpoint model is an error naming the file.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include "tiny_view_model.h"

namespace posecast {
namespace {

namespace fs = std::filesystem;

std::string RunAndCapture(const std::string& command, int* exit_code) {
  std::string out;
  FILE* pipe = popen(command.c_str(), "r");
  if (!pipe) return out;
  char buffer[4096];
  size_t n;
  while ((n = fread(buffer, 1, sizeof(buffer), pipe)) > 0) out.append(buffer, n);
  *exit_code = pclose(pipe);
  return out;
}

// the example host with its plug-in (and, in sanitizer builds, the environment of
// tests/plugin/CMakeLists.txt)
std::string HostCommand(const std::string& scenario, const std::string& view_model,
                        const std::string& rest) {
  const std::string env = C_HOST_ENV;
  return (env.empty() ? std::string() : "env " + env + " ") + VIEWPOINT_HOST + " " +
         POSECAST_PLUGIN_FILE + " " + scenario + " " + view_model + " " + rest;
}

struct FrameLine {
  int frame = 0;
  double adaptive = 0, fixed = 0;
  bool adaptive_failure = false, fixed_failure = false;
  double sensor[3] = {0, 0, 0};
};

TEST(ViewpointHost, ComparesTheMovingSensorWithTheFixedOne) {
  const fs::path dir = fs::path(::testing::TempDir()) /
                       ("posecast_viewpoint_host_test_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string scenario = (dir / "tiny.yaml").string();
  const std::string view_model = (dir / "tiny.pvm").string();
  {
    std::ofstream out(scenario);
    out << testing::kTinyViewYaml;
  }
  auto trained = testing::TrainTinyViewModel(testing::kTinyViewYaml, view_model);
  ASSERT_TRUE(trained.ok()) << trained.status().ToString();

  int code = -1;
  const std::string log = RunAndCapture(HostCommand(scenario, view_model, "10"), &code);
  ASSERT_EQ(code, 0) << log;
  EXPECT_NE(log.find("loaded "), std::string::npos) << log;
  EXPECT_NE(log.find("viewpoint model " + view_model), std::string::npos) << log;
  EXPECT_NE(log.find("mode continuous, predictor motion-matching, the scenario's occluders as "
                     "obstacles, start in front"),
            std::string::npos)
      << log;

  const std::regex frame_re(
      R"(frame +(\d+)  t ([0-9.]+) s  adaptive ([0-9.naife+-]+) m( \(failure\))?  fixed )"
      R"(([0-9.naife+-]+) m( \(failure\))?  sensor (-?[0-9.]+) (-?[0-9.]+) (-?[0-9.]+))");
  const std::regex summary_re(
      R"((adaptive|fixed) +mean joint error ([0-9.]+) m over (\d+) frames, (\d+) failures, )"
      R"(travelled ([0-9.]+) m)");
  const std::regex change_re(R"(relative change ([+-][0-9.]+) % .*)");
  std::vector<FrameLine> frames;
  double mean[2] = {NAN, NAN};
  int summaries = 0, failures = 0;
  bool change = false;
  double relative = NAN;
  std::istringstream lines(log);
  std::string line;
  while (std::getline(lines, line)) {
    std::smatch m;
    if (std::regex_match(line, m, frame_re)) {
      FrameLine f;
      f.frame = std::stoi(m[1]);
      f.adaptive = std::stod(m[3]);
      f.adaptive_failure = m[4].matched;
      f.fixed = std::stod(m[5]);
      f.fixed_failure = m[6].matched;
      for (int a = 0; a < 3; ++a) f.sensor[a] = std::stod(m[7 + a]);
      frames.push_back(f);
    } else if (std::regex_match(line, m, summary_re)) {
      const int which = m[1] == "adaptive" ? 0 : 1;
      mean[which] = std::stod(m[2]);
      EXPECT_EQ(std::stoi(m[3]), 10) << line;
      failures += std::stoi(m[4]);
      ++summaries;
    } else if (std::regex_match(line, m, change_re)) {
      change = true;
      relative = std::stod(m[1]);
    } else {
      EXPECT_TRUE(line.rfind("loaded ", 0) == 0 || line.rfind("viewpoint model ", 0) == 0 ||
                  line.rfind("sequence ", 0) == 0)
          << "an unexpected line: " << line;
    }
  }
  ASSERT_EQ(frames.size(), 10u) << log;
  EXPECT_EQ(summaries, 2) << log;
  EXPECT_TRUE(change) << log;
  EXPECT_EQ(failures, 0) << log;  // the walk is in view from both
  double sum[2] = {0, 0};
  double moved = 0;
  for (size_t i = 0; i < frames.size(); ++i) {
    const FrameLine& f = frames[i];
    EXPECT_EQ(f.frame, static_cast<int>(i));
    EXPECT_FALSE(f.adaptive_failure || f.fixed_failure) << f.frame;
    ASSERT_TRUE(std::isfinite(f.adaptive) && std::isfinite(f.fixed)) << f.frame;
    EXPECT_GE(f.adaptive, 0);
    EXPECT_LT(f.adaptive, 0.6);
    EXPECT_LT(f.fixed, 0.6);
    sum[0] += f.adaptive;
    sum[1] += f.fixed;
    if (i > 0) {
      // the default robot's speed at 25 fps, sensor positions printed to the millimetre
      double step = 0;
      for (int a = 0; a < 3; ++a) step += std::pow(f.sensor[a] - frames[i - 1].sensor[a], 2);
      step = std::sqrt(step);
      EXPECT_LE(step, RobotLimits{}.max_speed_mps / 25 + 0.002) << f.frame;
      moved += step;
    }
  }
  EXPECT_GT(moved, 0.02) << "the adaptive sensor moves";
  // frames 1, 2, 4, .. are not the pose model's training frames: a real error
  EXPECT_GT(mean[0], 1e-3);
  EXPECT_GT(mean[1], 1e-3);
  EXPECT_NEAR(mean[0], sum[0] / 10, 1e-6);
  EXPECT_NEAR(mean[1], sum[1] / 10, 1e-6);
  // the printed means are rounded to the micrometre
  const double expected = 100 * (mean[0] - mean[1]) / mean[1];
  EXPECT_NEAR(relative, expected, 0.01 + 1e-3 * std::abs(expected));

  // the same run prints the same bytes
  EXPECT_EQ(RunAndCapture(HostCommand(scenario, view_model, "10"), &code), log);
  // another mode and predictor, from the scenario's sensor: frame 0 is the fixed run's view
  const std::string other = RunAndCapture(
      HostCommand(
          scenario, view_model,
          "3 --mode discrete --predictor constant-velocity --start scenario --no-obstacles"),
      &code);
  ASSERT_EQ(code, 0) << other;
  EXPECT_NE(other.find("mode discrete, predictor constant-velocity, no obstacles, start at the "
                       "scenario's sensor"),
            std::string::npos)
      << other;
  std::smatch first;
  const std::string line0 = other.substr(other.find("frame   0"));
  ASSERT_TRUE(std::regex_search(line0, first, frame_re)) << other;
  EXPECT_EQ(first[3], first[5]) << "the same view, the same error: " << first[0];
  EXPECT_EQ(std::stod(first[8]), -3.0) << first[0];  // sensor s, 3 m along -y

  // errors: a missing viewpoint model names the file; bad arguments print the usage
  const std::string missing =
      RunAndCapture(HostCommand(scenario, (dir / "none.pvm").string(), "3 2>&1"), &code);
  EXPECT_NE(code, 0);
  EXPECT_NE(missing.find("none.pvm"), std::string::npos) << missing;
  EXPECT_NE(missing.find("not found"), std::string::npos) << missing;
  const std::string usage =
      RunAndCapture(HostCommand(scenario, view_model, "0 --mode sideways 2>&1"), &code);
  EXPECT_NE(code, 0);
  EXPECT_NE(usage.find("usage: "), std::string::npos) << usage;
  fs::remove_all(dir);
}

}  // namespace
}  // namespace posecast
