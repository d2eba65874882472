#include "posecast/experiments/feature_shards.h"

#include <unistd.h>

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "posecast/scenarios/scenario.h"

namespace posecast {
namespace {

namespace fs = std::filesystem;

// two walking clips on the male body, 6 frames each at 5 fps (the occlusion study's
// held-out-clips split tests one walk and trains on the other)
constexpr const char* kYaml = R"(schema_version: 1
name: test-feature-shards
seed: 17
fps: 5
frames: 6
bodies:
  - {name: male, file: bodies/quaternius-human-male.glb}
clips:
  - {file: mocap/cmu-3dsmax/131_01.bvh, action: walk}
  - {file: mocap/cmu-3dsmax/131_02.bvh, action: walk}
sensors:
  - name: cam
    preset: sr4000
    follow: true
    pose: {position: [0.0, -3.0, 1.0], look_at: [0.0, 0.0, 0.95]}
noise:
  enabled: true
)";

std::unique_ptr<Simulation> Make(uint64_t seed = 17) {
  auto scenario = ParseScenario(kYaml, "feature-shards.yaml");
  EXPECT_TRUE(scenario.ok()) << scenario.status().ToString();
  if (!scenario.ok()) return nullptr;
  SimulationOptions so;
  so.seed = seed;
  auto sim = Simulation::Create(*scenario, so);
  EXPECT_TRUE(sim.ok()) << sim.status().ToString();
  return sim.ok() ? std::move(sim).value() : nullptr;
}

std::map<std::string, std::string> CacheFiles(const fs::path& dir) {
  std::map<std::string, std::string> files;
  for (const auto& e : fs::directory_iterator(dir / "cache")) {
    std::ifstream in(e.path(), std::ios::binary);
    std::stringstream s;
    s << in.rdbuf();
    files[e.path().filename().string()] = s.str();
  }
  return files;
}

class FeatureShardsTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("posecast_feature_shards_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  ExperimentOptions Options(const std::string& experiment, const std::string& out) const {
    ExperimentOptions o;
    o.experiment = experiment;
    o.out_dir = (dir_ / out).string();
    o.features = {{FeatureKind::kAgex, ""}, {FeatureKind::kVish, ""}};
    o.occlusion_levels = {0, 0.3};
    o.occlusion_parts = {"legs"};
    o.occlusion_models = {"knn"};
    o.occlusion_reconstruction = false;
    return o;
  }

  // every shard of `count` into dir_/<stem>I, in reverse order
  std::vector<std::string> Shards(Simulation& sim, const std::string& experiment,
                                  const std::string& stem, int count) {
    std::vector<std::string> parts;
    for (int i = count - 1; i >= 0; --i) {
      const ExperimentOptions o = Options(experiment, stem + std::to_string(i));
      auto r = ExtractExperimentShard(sim, o, {i, count});
      EXPECT_TRUE(r.ok()) << r.status().ToString();
      parts.insert(parts.begin(), o.out_dir);
    }
    return parts;
  }

  fs::path dir_;
};

// chapter2's plan is its features over the scenario: the merged cache files are the ones a
// single extraction writes, byte for byte, for 1, 2 and 5 shards and for more shards than frames
TEST_F(FeatureShardsTest, MergedCacheFilesAreTheSingleRunsBytes) {
  auto sim = Make();
  ASSERT_TRUE(sim);
  const ExperimentOptions single = Options("chapter2", "single");
  auto full = ExtractScenarioFeatures(*sim, single.features, single.Extraction());
  ASSERT_TRUE(full.ok()) << full.status().ToString();
  const auto want = CacheFiles(dir_ / "single");
  ASSERT_EQ(want.size(), 2u);
  for (int count : {1, 2, 5, 16}) {
    SCOPED_TRACE(count);
    const std::string stem = "p" + std::to_string(count) + "_";
    const std::vector<std::string> parts = Shards(*sim, "chapter2", stem, count);
    const fs::path out = dir_ / ("merged" + std::to_string(count));
    auto merged = MergeFeatureShards(parts, out.string());
    ASSERT_TRUE(merged.ok()) << merged.status().ToString();
    EXPECT_EQ(merged->files, 2);
    EXPECT_EQ(merged->frames, 24);
    const auto got = CacheFiles(out);
    ASSERT_EQ(got.size(), want.size());
    for (const auto& [name, bytes] : want) {
      ASSERT_TRUE(got.count(name)) << name;
      EXPECT_TRUE(got.at(name) == bytes) << name << " differs";
    }
  }
  // the merged folder serves the extraction without rendering
  ExperimentOptions from_merged = Options("chapter2", "merged2");
  ExtractionReport report;
  ASSERT_TRUE(
      ExtractScenarioFeatures(*sim, from_merged.features, from_merged.Extraction(), &report).ok());
  EXPECT_EQ(report.frames_rendered, 0);
  // and a shard rerun alone reuses its part files
  auto rerun = ExtractExperimentShard(*sim, Options("chapter2", "p2_1"), {1, 2});
  ASSERT_TRUE(rerun.ok()) << rerun.status().ToString();
  EXPECT_EQ(rerun->frames_rendered, 0);
  EXPECT_EQ(rerun->frames, 6);
}

// the occlusion study's plan lists every set it extracts: after the merge the study renders
// nothing
TEST_F(FeatureShardsTest, TheOcclusionStudysPlanCoversEveryExtraction) {
  auto sim = Make();
  ASSERT_TRUE(sim);
  const std::vector<std::string> parts = Shards(*sim, "occlusion", "occ", 2);
  auto merged = MergeFeatureShards(parts, (dir_ / "study").string());
  ASSERT_TRUE(merged.ok()) << merged.status().ToString();
  // clean training, clean test, occluded training, level 0.3, legs: 5 sets x 2 features
  EXPECT_EQ(merged->files, 10);
  auto r = RunExperiment(*sim, Options("occlusion", "study"));
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  EXPECT_EQ(r->extraction.frames_rendered, 0);
  EXPECT_GT(r->extraction.frames, 0);
}

TEST_F(FeatureShardsTest, MissingDuplicateAndForeignPartsAreNamed) {
  auto sim = Make();
  ASSERT_TRUE(sim);
  const std::vector<std::string> parts = Shards(*sim, "chapter2", "p", 3);
  const std::string out = (dir_ / "out").string();
  auto expect_error = [&](const std::vector<std::string>& given, const std::string& words) {
    auto r = MergeFeatureShards(given, out);
    ASSERT_FALSE(r.ok()) << words;
    EXPECT_NE(r.status().message().find(words), std::string::npos) << r.status().ToString();
    EXPECT_FALSE(fs::exists(out));
  };
  expect_error({parts[0], parts[2]}, "missing: 1/3");
  expect_error({parts[0], parts[1], parts[2], parts[0]}, "shard 0/3 is given twice");
  // another seed is another extraction
  auto other = Make(18);
  ASSERT_TRUE(other);
  ASSERT_TRUE(ExtractExperimentShard(*other, Options("chapter2", "q"), {1, 3}).ok());
  expect_error({parts[0], (dir_ / "q").string(), parts[2]}, "another extraction");
  // a generate part is not a feature part
  fs::create_directories(dir_ / "g");
  std::ofstream(dir_ / "g" / kShardManifestFile) << R"({"format": "posecast-shard"})";
  expect_error({(dir_ / "g").string()}, "not a sharded extraction's");
  auto format = ShardPartFormat((dir_ / "g").string());
  ASSERT_TRUE(format.ok());
  EXPECT_EQ(*format, "posecast-shard");
  // an incomplete part has no manifest
  fs::remove(fs::path(parts[1]) / kShardManifestFile);
  expect_error(parts, "missing, so the part is not complete");
  // an experiment without a plan cannot be sharded; the viewpoint experiments are not
  // registered here, so a made-up name fails as unknown
  auto unknown = ExtractExperimentShard(*sim, Options("nope", "n"), {0, 2});
  ASSERT_FALSE(unknown.ok());
}

}  // namespace
}  // namespace posecast
