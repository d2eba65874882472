// The plain-C example host: its 100 depth frames (16-bit PGM millimetres, written from what it
// got through the ABI) are byte-identical to the Simulation's frames rendered directly, and their
// pixels equal the depth PNGs `posecast generate` writes for the same scenario and seed.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "posecast/renderer/png_io.h"
#include "posecast/scenarios/generator.h"
#include "posecast/scenarios/scenario.h"
#include "posecast/scenarios/simulation.h"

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
  const fs::path out = fs::path(::testing::TempDir()) / "posecast_c_host_test";
  fs::remove_all(out);
  fs::create_directories(out / "host");
  int code = -1;
  const std::string host = std::string(C_HOST) + " --plugin " + POSECAST_PLUGIN_FILE;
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

}  // namespace
}  // namespace posecast
