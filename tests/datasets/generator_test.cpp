#include "posecast/datasets/generator.h"

#include <unistd.h>

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "posecast/datasets/dataset.h"
#include "posecast/datasets/itop_reader.h"

namespace posecast {
namespace {

namespace fs = std::filesystem;

// a walk on the male body seen by an SR4000 3 m away; `extra` is appended to the YAML
std::string WalkYaml(const std::string& extra, bool noise = true) {
  return std::string(R"(schema_version: 1
name: test-walk
seed: 7
frames: 6
bodies:
  - {name: male, file: bodies/quaternius-human-male.glb}
clips:
  - {file: mocap/cmu-3dsmax/131_01.bvh, action: walk}
sensors:
  - name: cam
    preset: sr4000
    follow: true
    pose: {position: [0.0, -3.0, 1.0], look_at: [0.0, 0.0, 0.95]}
noise:
  enabled: )") +
         (noise ? "true" : "false") + "\n" + extra;
}

std::unique_ptr<Simulation> Make(const std::string& yaml, std::optional<uint64_t> seed = {}) {
  auto scenario = ParseScenario(yaml, "test.yaml");
  EXPECT_TRUE(scenario.ok()) << scenario.status().ToString();
  if (!scenario.ok()) return nullptr;
  SimulationOptions o;
  o.seed = seed;
  auto sim = Simulation::Create(*scenario, o);
  EXPECT_TRUE(sim.ok()) << sim.status().ToString();
  return sim.ok() ? std::move(sim).value() : nullptr;
}

std::string ReadAll(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

TEST(GeneratorTest, WritesDatasetsResumesAndRepeatsBytes) {
  const fs::path dir = fs::temp_directory_path() / ("posecast_gen_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  auto sim = Make(WalkYaml(R"(outputs: {previews: true}
)"));
  ASSERT_TRUE(sim);
  GenerateOptions o;
  o.out_dir = (dir / "a").string();
  o.frames = 4;
  o.preview_every = 2;
  auto r = Generate(*sim, o);
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  EXPECT_EQ(r->frames_written, 4);
  EXPECT_EQ(r->previews, 2);
  const fs::path seq = dir / "a" / "male_131_01_cam";
  for (const char* f : {"depth/000000.png", "depth/000003.png", "labels/000003.png", "joints.csv",
                        "camera.json", "meta.json", "previews/000002.png"})
    EXPECT_TRUE(fs::exists(seq / f)) << f;
  EXPECT_TRUE(fs::exists(dir / "a" / "itop" / "test-walk_depth_map.h5"));
  EXPECT_TRUE(fs::exists(dir / "a" / "itop" / "test-walk_labels.h5"));
  for (const auto& e : fs::recursive_directory_iterator(dir))
    EXPECT_EQ(e.path().string().find(".tmp-"), std::string::npos) << e.path();

  // a second run into the same folder finds everything done and changes no byte
  const std::string depth3 = ReadAll(seq / "depth/000003.png");
  auto again = Generate(*sim, o);
  ASSERT_TRUE(again.ok()) << again.status().ToString();
  EXPECT_EQ(again->frames_written, 0);
  EXPECT_EQ(again->frames_resumed, 4);
  EXPECT_EQ(ReadAll(seq / "depth/000003.png"), depth3);

  // a fresh simulation with the same seed writes the same bytes elsewhere; another seed differs
  auto same = Make(WalkYaml(R"(outputs: {previews: true}
)"));
  o.out_dir = (dir / "b").string();
  ASSERT_TRUE(Generate(*same, o).ok());
  EXPECT_EQ(ReadAll(dir / "b" / "male_131_01_cam" / "depth/000003.png"), depth3);
  // the ITOP pair too, byte for byte (no creation times in the HDF5 object headers)
  EXPECT_EQ(ReadAll(dir / "b" / "itop" / "test-walk_depth_map.h5"),
            ReadAll(dir / "a" / "itop" / "test-walk_depth_map.h5"));
  EXPECT_EQ(ReadAll(dir / "b" / "itop" / "test-walk_labels.h5"),
            ReadAll(dir / "a" / "itop" / "test-walk_labels.h5"));
  auto other = Make(WalkYaml(R"(outputs: {previews: true}
)"),
                    uint64_t{99});
  o.out_dir = (dir / "c").string();
  ASSERT_TRUE(Generate(*other, o).ok());
  EXPECT_NE(ReadAll(dir / "c" / "male_131_01_cam" / "depth/000003.png"), depth3);

  // the ITOP pair holds the frames of the sequence folder, in ITOP's layout
  auto pair = ReadItopPair((dir / "a" / "itop" / "test-walk_depth_map.h5").string(),
                           (dir / "a" / "itop" / "test-walk_labels.h5").string());
  ASSERT_TRUE(pair.ok()) << pair.status().ToString();
  EXPECT_EQ(pair->frames, 4);
  EXPECT_EQ(pair->width, 176);
  EXPECT_EQ(pair->height, 144);
  auto dataset = Dataset::Open((dir / "a").string());
  ASSERT_TRUE(dataset.ok()) << dataset.status().ToString();
  auto frame3 = dataset->ReadFrame(0, 3);
  ASSERT_TRUE(frame3.ok()) << frame3.status().ToString();
  const size_t n = 176 * 144;
  for (size_t i = 0; i < n; ++i)  // the PNG holds millimetres, the HDF5 metres
    ASSERT_NEAR(pair->depth_m[3 * n + i], frame3->depth_m[i], 0.0005 + 1e-6) << i;
  for (int j = 0; j < kJointCount; ++j) {
    // ITOP's y points up, posecast's camera y down
    const Eigen::Vector3d c = dataset->sequences()[0].camera[3][j];
    EXPECT_NEAR(pair->real_world_coordinates[(3 * 15 + j) * 3 + 1], -c.y(), 2e-6) << j;
  }
  fs::remove_all(dir);
}

}  // namespace
}  // namespace posecast
