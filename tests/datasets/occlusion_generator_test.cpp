// The occlusion outputs of `posecast generate`: occlusion_summary.json over every frame of the
// run, resumed ones included, on hand-built frames with known answers; the switch that turns
// the outputs on; and on rendered frames, one definition of visibility in joints.csv, the ITOP
// pair and the simulation, and masks that agree with the occluded fraction.
#include <unistd.h>

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "posecast/datasets/dataset.h"
#include "posecast/datasets/generator.h"
#include "posecast/datasets/itop_reader.h"
#include "posecast/renderer/png_io.h"

namespace posecast {
namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;

std::string ReadAll(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

constexpr const char* kBoxYaml = R"(schema_version: 1
name: occl-test
seed: 3
bodies:
  - {name: male, file: bodies/quaternius-human-male.glb}
clips:
  - {file: mocap/cmu-3dsmax/131_01.bvh, action: walk}
sensors:
  - name: cam
    preset: sr4000
    pose: {position: [0.0, -3.0, 1.0], look_at: [0.0, 0.0, 0.95]}
noise: {enabled: false}
occluders:
  - {type: box, position: [0.0, -1.6, 0.35], size_m: [0.9, 0.3, 0.7]}
)";

// hand-built 4 x 3 frames of one sequence whose occlusion is a function of the frame index f:
// measured 0.05 f, target 0.05 f (+ 0.01 on odd frames), "box" on even frames and "wall" on odd
// ones, the torso (10 pixels) 0.3 f hidden, the head joint in state f % 4
class HandBuiltSource final : public FrameSource {
 public:
  HandBuiltSource(const std::string& yaml, std::string extra = "") {
    scenario_ = std::move(ParseScenario(yaml + extra, "occl.yaml")).value();
    SequenceSpec s;
    s.name = "hand_built";
    s.action = "walk";
    s.fps = 25;
    s.frame_count = 4;
    sequences_ = {s};
    preset_.name = "tiny";
    preset_.intrinsics = CameraIntrinsics::FromFov(4, 3, 60, 45);
  }
  const Scenario& scenario() const override { return scenario_; }
  uint64_t seed() const override { return scenario_.seed; }
  const std::vector<SequenceSpec>& sequences() const override { return sequences_; }
  const SensorPreset& preset(int) const override { return preset_; }
  StatusOr<SimulatedFrame> Render(int sequence, int f) override {
    ++renders;
    SimulatedFrame out;
    out.sequence = sequence;
    out.frame = f;
    out.time_s = f / 25.0;
    out.camera = {preset_.intrinsics, CameraPose::LookAt({0, -2.5, 1}, {0, 0, 1})};
    out.depth.Resize(4, 3);
    for (size_t i = 0; i < 12; ++i) {
      out.depth.depth_m[i] = 2.0f;
      out.depth.valid[i] = 1;
      out.depth.body_part[i] = 1;
    }
    for (int j = 0; j < kJointCount; ++j) out.joints_world[j] = Eigen::Vector3d(0, 0, 0.1 * j);
    out.occluded_fraction = 0.05 * f;
    out.occlusion_target = 0.05 * f + (f % 2 ? 0.01 : 0.0);
    out.occluder_kind = f % 2 ? "wall" : "box";
    out.occlusion_mask.assign(12, kMaskVisible);
    out.occlusion_mask[0] = static_cast<uint8_t>(kMaskOccluderBase + f);
    out.amodal_part.assign(12, 1);
    out.joint_occlusion[0] = static_cast<uint8_t>(f % 4);
    out.part_pixels[1] = 10;
    out.part_occluded[1] = 0.3f * f;
    return out;
  }
  int renders = 0;

 private:
  Scenario scenario_;
  std::vector<SequenceSpec> sequences_;
  SensorPreset preset_;
};

class OcclusionGeneratorTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("posecast_occl_gen_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

TEST_F(OcclusionGeneratorTest, TheSummaryCoversResumedFramesToo) {
  for (const char* itop : {"false", "true"}) {
    SCOPED_TRACE(itop);
    const std::string outputs = std::string("outputs: {itop_h5: ") + itop + "}\n";
    GenerateOptions o;
    o.fsync = false;
    // an interrupted run of 2 frames, then the whole sequence: 2 frames resumed, 2 new
    o.out_dir = (dir_ / "resumed").string();
    o.frames = 2;
    HandBuiltSource first(kBoxYaml, outputs);
    ASSERT_TRUE(Generate(first, o).ok());
    o.frames = 4;
    HandBuiltSource second(kBoxYaml, outputs);
    auto resumed = Generate(second, o);
    ASSERT_TRUE(resumed.ok()) << resumed.status().ToString();
    EXPECT_EQ(resumed->frames_resumed, 2);
    // without the ITOP pair the resumed frames are not rendered again
    EXPECT_EQ(second.renders, std::string(itop) == "true" ? 4 : 2);
    EXPECT_EQ(resumed->occlusion_summary, (dir_ / "resumed" / kOcclusionSummaryFile).string());
    // the same bytes as one uninterrupted run
    o.out_dir = (dir_ / "whole").string();
    HandBuiltSource whole(kBoxYaml, outputs);
    ASSERT_TRUE(Generate(whole, o).ok());
    const std::string text = ReadAll(dir_ / "resumed" / kOcclusionSummaryFile);
    EXPECT_EQ(text, ReadAll(dir_ / "whole" / kOcclusionSummaryFile));

    const json j = json::parse(text);
    EXPECT_EQ(j["frames"], 4);
    EXPECT_EQ(j["frames_with_ground_truth"], 4);
    std::vector<int> one_each(20, 0);
    for (int b = 0; b < 4; ++b) one_each[b] = 1;  // 0, 0.05, 0.1, 0.15
    EXPECT_EQ(j["occluded_fraction"]["counts"].get<std::vector<int>>(), one_each);
    // errors 0, 0.01, 0, 0.01
    const json& e = j["target"]["abs_error"];
    EXPECT_DOUBLE_EQ(e["within_0_01"].get<double>(), 1.0);
    EXPECT_DOUBLE_EQ(e["median"].get<double>(), 0.005);
    EXPECT_DOUBLE_EQ(e["p90"].get<double>(), 0.01);
    // the torso: 0, 0.3, 0.6, 0.9 hidden
    EXPECT_DOUBLE_EQ(j["parts"]["torso"]["mean_occluded"].get<double>(), 0.45);
    EXPECT_DOUBLE_EQ(j["parts"]["torso"]["more_than_half_hidden"].get<double>(), 0.5);
    EXPECT_EQ(j["parts"]["head"]["frames"], 0);
    for (const char* state : {"visible", "occluder", "self", "out_of_view"})
      EXPECT_DOUBLE_EQ(j["joints"]["head"][state].get<double>(), 0.25) << state;
    EXPECT_EQ(j["occluder_kinds"], json({{"box", 2}, {"wall", 2}}));
    // the masks of the resumed and of the new frames are on disk
    for (const char* f :
         {"occlusion/000001.png", "occlusion/000003.png", "amodal_labels/000003.png"})
      EXPECT_TRUE(fs::exists(dir_ / "resumed" / "hand_built" / f)) << f;
    fs::remove_all(dir_);
  }
}

TEST_F(OcclusionGeneratorTest, TheOutputsFollowTheScenarioSwitch) {
  const std::string no_occluders =
      std::string(kBoxYaml).substr(0, std::string(kBoxYaml).find("occluders:"));
  GenerateOptions o;
  o.fsync = false;
  o.frames = 1;
  struct Case {
    std::string yaml;
    bool on;
  } cases[] = {{kBoxYaml, true},
               {no_occluders, false},
               {no_occluders + "outputs: {occlusion_png: true}\n", true},
               {std::string(kBoxYaml) + "outputs: {occlusion_png: false}\n", false}};
  int k = 0;
  for (const Case& c : cases) {
    HandBuiltSource source(c.yaml);
    EXPECT_EQ(OcclusionOutputsOn(source.scenario()), c.on) << k;
    o.out_dir = (dir_ / std::to_string(k++)).string();
    auto r = Generate(source, o);
    ASSERT_TRUE(r.ok()) << r.status().ToString();
    EXPECT_EQ(!r->occlusion_summary.empty(), c.on);
    EXPECT_EQ(fs::exists(fs::path(o.out_dir) / kOcclusionSummaryFile), c.on);
    EXPECT_EQ(fs::exists(fs::path(o.out_dir) / "hand_built" / "occlusion" / "000000.png"), c.on);
    EXPECT_EQ(fs::exists(fs::path(o.out_dir) / "hand_built" / "amodal_labels"), c.on);
  }
}

// rendered frames: a box hides the legs of a person 3 m away
TEST_F(OcclusionGeneratorTest, RenderedFramesHaveOneVisibilityAndMasksThatAddUp) {
  auto scenario = ParseScenario(std::string(kBoxYaml) + "frames: 3\n", "box.yaml");
  ASSERT_TRUE(scenario.ok()) << scenario.status().ToString();
  auto sim = Simulation::Create(*scenario);
  ASSERT_TRUE(sim.ok()) << sim.status().ToString();
  // the Simulation's joint_visible is joint_occlusion == kVisible
  for (int f = 0; f < 3; ++f) {
    auto frame = (*sim)->RenderFrame(0, f);
    ASSERT_TRUE(frame.ok()) << frame.status().ToString();
    for (int j = 0; j < kJointCount; ++j)
      EXPECT_EQ(frame->joint_visible[j],
                frame->joint_occlusion[j] == static_cast<uint8_t>(JointOcclusion::kVisible))
          << "frame " << f << " joint " << kJointNames[j] << ": occlusion "
          << JointOcclusionName(static_cast<JointOcclusion>(frame->joint_occlusion[j]));
  }
  GenerateOptions o;
  o.fsync = false;
  o.out_dir = dir_.string();
  auto r = Generate(**sim, o);
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  auto dataset = Dataset::Open(dir_.string());
  ASSERT_TRUE(dataset.ok()) << dataset.status().ToString();
  const DatasetSequence& s = dataset->sequences()[0];
  auto pair = ReadItopPair((dir_ / "itop" / "occl-test_depth_map.h5").string(),
                           (dir_ / "itop" / "occl-test_labels.h5").string());
  ASSERT_TRUE(pair.ok()) << pair.status().ToString();
  std::ifstream csv(dir_ / s.name / "joints.csv");
  std::string line;
  std::getline(csv, line);
  int hidden_by_box = 0;
  for (int f = 0; f < 3; ++f) {
    for (int j = 0; j < kJointCount; ++j) {
      ASSERT_TRUE(std::getline(csv, line));
      const bool visible = s.joint_occlusion[f][j] == 0;
      EXPECT_EQ(pair->visible_joints[15 * f + j], visible ? 1 : 0) << f << " " << j;
      EXPECT_NE(line.find(visible ? ",1,visible," : ",0,"), std::string::npos) << line;
      hidden_by_box += s.joint_occlusion[f][j] == 1;
    }
    // the mask: of the pixels with body on their ray, the share an occluder hides is the
    // occluded fraction meta.json reports
    char name[32];
    std::snprintf(name, sizeof name, "%06d.png", f);
    auto mask = ReadPngGray8((dir_ / s.name / "occlusion" / name).string());
    ASSERT_TRUE(mask.ok()) << mask.status().ToString();
    int body = 0, hidden = 0;
    for (uint8_t m : mask->pixels) {
      body += m != kMaskNone;
      hidden += m >= kMaskOccluderBase;
    }
    ASSERT_GT(body, 100) << f;
    EXPECT_NEAR(static_cast<double>(hidden) / body, s.occluded_fraction[f], 1e-9) << f;
    EXPECT_GT(s.occluded_fraction[f], 0.05) << f;
  }
  EXPECT_GT(hidden_by_box, 0);  // the knees and ankles behind the box
  const json summary = json::parse(ReadAll(dir_ / kOcclusionSummaryFile));
  EXPECT_EQ(summary["frames"], 3);
  EXPECT_TRUE(summary["target"].is_null());  // a static box has no target
}

}  // namespace
}  // namespace posecast
