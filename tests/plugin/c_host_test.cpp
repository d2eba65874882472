// The plain-C example host: its 100 depth frames (16-bit PGM millimetres, written from what it
// got through the ABI) are byte-identical to the Simulation's frames rendered directly, and their
// pixels equal the depth PNGs `posecast generate` writes for the same scenario and seed. With
// --model it prints each frame's mean joint error of the model's estimate.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "posecast/datasets/generator.h"
#include "posecast/estimators/feature.h"
#include "posecast/estimators/model_file.h"
#include "posecast/estimators/pose_model.h"
#include "posecast/experiments/extraction.h"
#include "posecast/renderer/png_io.h"
#include "posecast/scenarios/scenario.h"
#include "posecast/scenarios/simulation.h"

namespace posecast {
namespace {

namespace fs = std::filesystem;

// the example host with its plug-in (and, in sanitizer builds, the environment of
// tests/plugin/CMakeLists.txt)
std::string HostCommand() {
  const std::string env = C_HOST_ENV;
  return (env.empty() ? std::string() : "env " + env + " ") + C_HOST + " --plugin " +
         POSECAST_PLUGIN_FILE;
}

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

std::string ReadFile(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// the PGM c_host writes, built from a frame rendered in C++
std::string ExpectedPgm(const SimulatedFrame& f) {
  auto mm = DepthToMillimetres(f.depth.width, f.depth.height, f.depth.depth_m);
  EXPECT_TRUE(mm.ok());
  std::string pgm =
      "P5\n" + std::to_string(f.depth.width) + " " + std::to_string(f.depth.height) + "\n65535\n";
  for (uint16_t v : mm->pixels) {
    pgm.push_back(static_cast<char>(v >> 8));
    pgm.push_back(static_cast<char>(v & 0xff));
  }
  return pgm;
}

TEST(CHost, HundredFramesMatchTheSimulationAndGenerate) {
  // per process: two build trees running the suite at once must not share the folder
  const fs::path out =
      fs::path(::testing::TempDir()) / ("posecast_c_host_test_" + std::to_string(::getpid()));
  fs::remove_all(out);
  fs::create_directories(out / "host");
  int code = -1;
  const std::string host = HostCommand();
  const std::string yaml = RunAndCapture(host + " --print-scenario", &code);
  ASSERT_EQ(code, 0);
  const std::string log =
      RunAndCapture(host + " --frames 100 --out " + (out / "host").string(), &code);
  ASSERT_EQ(code, 0) << log;
  EXPECT_NE(log.find("loaded "), std::string::npos) << log;
  EXPECT_NE(log.find("frame  99"), std::string::npos) << log;

  auto scenario = ParseScenario(yaml, "c_host.yaml");
  ASSERT_TRUE(scenario.ok()) << scenario.status().ToString();
  auto sim = Simulation::Create(*scenario);
  ASSERT_TRUE(sim.ok()) << sim.status().ToString();
  ASSERT_GE((*sim)->sequences()[0].frame_count, 100);
  double occluded = 0;
  for (int f = 0; f < 100; ++f) {
    auto frame = (*sim)->RenderFrame(0, f);
    ASSERT_TRUE(frame.ok()) << frame.status().ToString();
    char name[32];
    std::snprintf(name, sizeof(name), "depth_%06d.pgm", f);
    const std::string got = ReadFile(out / "host" / name);
    ASSERT_EQ(got.size(), ExpectedPgm(*frame).size()) << name;
    EXPECT_TRUE(got == ExpectedPgm(*frame)) << name << " differs from the Simulation's frame";
    occluded += frame->occluded_fraction;
  }
  // the orbit passes behind the crate: some frames are partly occluded
  EXPECT_GT(occluded / 100, 0.01);

  // posecast generate's depth PNGs hold the same millimetres
  GenerateOptions options;
  options.out_dir = (out / "generated").string();
  options.frames = 100;
  auto report = Generate(**sim, options);
  ASSERT_TRUE(report.ok()) << report.status().ToString();
  const fs::path depth_dir = out / "generated" / (*sim)->sequences()[0].name / "depth";
  for (int f = 0; f < 100; f += 9) {
    char png[32], pgm[32];
    std::snprintf(png, sizeof(png), "%06d.png", f);
    std::snprintf(pgm, sizeof(pgm), "depth_%06d.pgm", f);
    auto image = ReadPngGray16((depth_dir / png).string());
    ASSERT_TRUE(image.ok()) << image.status().ToString();
    const std::string host_pgm = ReadFile(out / "host" / pgm);
    const size_t header = host_pgm.size() - 2 * image->pixel_count();
    for (size_t i = 0; i < image->pixel_count(); ++i) {
      const uint16_t v =
          static_cast<uint16_t>((static_cast<uint8_t>(host_pgm[header + 2 * i]) << 8) |
                                static_cast<uint8_t>(host_pgm[header + 2 * i + 1]));
      ASSERT_EQ(v, image->pixels[i]) << png << " pixel " << i;
    }
  }
  fs::remove_all(out);
}

TEST(CHost, PrintsTheJointErrorsOfALoadedModel) {
  const fs::path out =
      fs::path(::testing::TempDir()) / ("posecast_c_host_model_test_" + std::to_string(::getpid()));
  fs::remove_all(out);
  fs::create_directories(out);
  int code = -1;
  const std::string host = HostCommand();
  const std::string yaml = RunAndCapture(host + " --print-scenario", &code);
  ASSERT_EQ(code, 0);
  // a 1-NN VISH model of the host's first 3 frames: on those frames its error is 0
  auto scenario = ParseScenario(yaml, "c_host.yaml");
  ASSERT_TRUE(scenario.ok()) << scenario.status().ToString();
  auto sim = Simulation::Create(*scenario);
  ASSERT_TRUE(sim.ok()) << sim.status().ToString();
  auto spec = ModelSpec::Parse("VISH:knn", 1);
  ASSERT_TRUE(spec.ok());
  auto extractor = MakeFeatureExtractor(spec->feature);
  ASSERT_TRUE(extractor.ok());
  ExtractionOptions eo;
  eo.selection.max_per_sequence = 3;
  auto sets = ExtractScenarioFeatures(**sim, {(*extractor)->feature_spec()}, eo);
  ASSERT_TRUE(sets.ok()) << sets.status().ToString();
  auto model = TrainPoseModel((*sets)[0], *spec, (*extractor)->feature_spec());
  ASSERT_TRUE(model.ok()) << model.status().ToString();
  const std::string model_file = (out / "vish.model").string();
  ASSERT_TRUE(SaveModel(model_file, *model).ok());

  const std::string log =
      RunAndCapture(host + " --frames 6 --out " + out.string() + " --model " + model_file, &code);
  ASSERT_EQ(code, 0) << log;
  std::istringstream lines(log);
  std::string line;
  int frames = 0;
  double later = 0;
  while (std::getline(lines, line)) {
    const size_t at = line.find("mean joint error ");
    if (line.rfind("frame ", 0) != 0) continue;
    ASSERT_NE(at, std::string::npos) << line;
    const double error_m = std::stod(line.substr(at + 17));
    if (frames < 3) {
      EXPECT_LT(error_m, 1e-6) << line;  // a training frame is its own neighbour
    } else {
      later += error_m;
    }
    ++frames;
  }
  EXPECT_EQ(frames, 6) << log;
  // frames the model never saw: a real, small error (the person walks on between frames)
  EXPECT_GT(later / 3, 1e-4) << log;
  EXPECT_LT(later / 3, 0.5) << log;

  // a missing model file is an error naming it
  RunAndCapture(host + " --frames 1 --out " + out.string() + " --model no/such.model 2>&1", &code);
  EXPECT_NE(code, 0);
  fs::remove_all(out);
}

}  // namespace
}  // namespace posecast
