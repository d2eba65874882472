// The occlusion robustness study (experiments/src/occlusion_study.cpp) on a tiny scenario: its
// rows for every training set and test set, the measured occluded fraction of each test set,
// the hidden and visible joints' errors, results.json, and the same bytes twice.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include <nlohmann/json.hpp>

#include "posecast/experiments/experiment.h"
#include "posecast/experiments/extraction.h"
#include "posecast/experiments/feature_cache.h"
#include "posecast/scenarios/scenario.h"
#include "posecast/scenarios/simulation.h"

namespace posecast {
namespace {

namespace fs = std::filesystem;

// two walking clips on the male body, 6 frames each at 5 fps: held-out clips tests one walk
// and trains on the other
constexpr const char* kTinyYaml = R"(schema_version: 1
name: test-occlusion-study
seed: 13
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
outputs: {itop_h5: false, labels_png: false}
)";

std::string TempDir(const std::string& name) {
  const fs::path p = fs::temp_directory_path() / ("posecast_occlusion_study_test_" + name);
  fs::remove_all(p);
  fs::create_directories(p);
  return p.string();
}

std::string ReadAll(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

std::unique_ptr<Simulation> TinySimulation() {
  auto scenario = ParseScenario(kTinyYaml, "tiny.yaml");
  EXPECT_TRUE(scenario.ok()) << scenario.status().ToString();
  if (!scenario.ok()) return nullptr;
  auto sim = Simulation::Create(*scenario);
  EXPECT_TRUE(sim.ok()) << sim.status().ToString();
  return sim.ok() ? std::move(sim).value() : nullptr;
}

ExperimentOptions TinyOptions(const std::string& dir) {
  ExperimentOptions o;
  o.experiment = "occlusion";
  o.out_dir = dir;
  o.features = {{FeatureKind::kVish, ""}};
  o.occlusion_levels = {0.3, 0};
  o.occlusion_parts = {"legs"};
  o.occlusion_models = {"knn"};
  return o;
}

const ExperimentRow* Row(const ProtocolResult& p, const std::string& training) {
  for (const ExperimentRow& r : p.rows)
    if (r.variant == training) return &r;
  return nullptr;
}

TEST(OcclusionStudyTest, RowsForEveryTrainingAndTestSetAtTheMeasuredFractions) {
  auto sim = TinySimulation();
  ASSERT_TRUE(sim);
  const std::string dir = TempDir("run");
  const ExperimentOptions o = TinyOptions(dir);
  auto r = RunExperiment(*sim, o);
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  EXPECT_EQ(r->experiment, "occlusion");
  EXPECT_EQ(r->frames, 12);
  // the levels sorted, then the part groups
  std::vector<std::string> names;
  for (const ProtocolResult& p : r->protocols) names.push_back(p.name);
  EXPECT_EQ(names, (std::vector<std::string>{"level-0.00", "level-0.30", "part-legs-0.30"}));
  for (const ProtocolResult& p : r->protocols) {
    // one clip held out, the other trains: 6 frames each
    EXPECT_EQ(p.train_frames, 6) << p.name;
    EXPECT_EQ(p.test_frames, 6) << p.name;
    ASSERT_TRUE(p.occlusion) << p.name;
    // k-NN x {clean, occluded, mix} and the clean model on reconstructed VISH
    ASSERT_EQ(p.rows.size(), 4u) << p.name;
    for (const char* t : {"clean", "occluded", "mix", "clean+reconstructed"}) {
      const ExperimentRow* row = Row(p, t);
      ASSERT_TRUE(row) << p.name << " " << t;
      EXPECT_EQ(row->feature, "VISH");
      EXPECT_EQ(row->model, "knn");
      EXPECT_EQ(row->k, 3);
      EXPECT_EQ(row->report.overall.frames, 6);
      EXPECT_GT(row->report.overall.zeta1_m, 0.0) << p.name << " " << t;
      EXPECT_LT(row->report.overall.zeta1_m, 1.0) << p.name << " " << t;
      ASSERT_TRUE(row->visibility);
      const HiddenVisibleErrors& v = *row->visibility;
      EXPECT_LE(v.hidden_joints + v.visible_joints, 6L * kJointCount);
      // a joint visible in every test frame: its visible error is its error
      for (int j = 0; j < kJointCount; ++j) {
        EXPECT_LE(v.hidden_frames[j] + v.visible_frames[j], 6);
        if (v.visible_frames[j] == 6) {
          EXPECT_NEAR(v.visible_m[j], row->report.overall.joint_error_m[j], 1e-12) << j;
        }
      }
    }
  }
  // level 0 is the clean frames: nothing hides the body and no joint is hidden by an occluder
  const OcclusionTestSet& clean = *r->protocols[0].occlusion;
  EXPECT_EQ(clean.target, 0.0);
  EXPECT_EQ(clean.measured_max, 0.0);
  EXPECT_EQ(clean.within_tolerance, 6);
  EXPECT_EQ(Row(r->protocols[0], "clean")->visibility->hidden_joints, 0);
  // the occluded test sets hide the fraction they aimed at
  for (size_t p = 1; p < r->protocols.size(); ++p) {
    const OcclusionTestSet& t = *r->protocols[p].occlusion;
    EXPECT_EQ(t.target, 0.3);
    EXPECT_NEAR(t.measured_mean, 0.3, 0.02) << r->protocols[p].name;
    EXPECT_GE(t.within_tolerance, 5) << r->protocols[p].name;
    EXPECT_GT(t.measured_min, 0.2) << r->protocols[p].name;
    EXPECT_LT(t.measured_max, 0.4) << r->protocols[p].name;
    EXPECT_EQ(t.tolerance, 0.02);
  }
  EXPECT_EQ(r->protocols[2].occlusion->parts, "legs");
  EXPECT_GT(Row(r->protocols[1], "clean")->visibility->hidden_joints, 0);
  // the occluded training set reached the models: its rows differ from the clean ones
  EXPECT_NE(Row(r->protocols[1], "clean")->report.overall.zeta1_m,
            Row(r->protocols[1], "occluded")->report.overall.zeta1_m);
  for (const char* part :
       {"Occlusion study", "held-out clips", "cut at 0.30", "part-legs-0.30", "hidden"})
    EXPECT_NE(r->text.find(part), std::string::npos) << part << "\n" << r->text;

  // results.json: a row per training set and test set, with the hidden and visible errors
  const auto j = nlohmann::json::parse(ReadAll(dir + "/results.json"));
  ASSERT_EQ(j.at("protocols").size(), 3u);
  for (const auto& p : j.at("protocols")) {
    std::set<std::string> trainings;
    for (const auto& row : p.at("rows")) {
      trainings.insert(row.at("variant").get<std::string>());
      EXPECT_TRUE(row.at("visibility").contains("joint_hidden_m"));
      EXPECT_EQ(row.at("visibility").at("joint_visible_m").size(), 15u);
    }
    EXPECT_EQ(trainings,
              (std::set<std::string>{"clean", "occluded", "mix", "clean+reconstructed"}));
    EXPECT_TRUE(p.contains("occlusion"));
  }
  EXPECT_EQ(j.at("protocols")[1].at("occlusion").at("target"), 0.3);
  for (const char* png : {"occlusion_error_vs_fraction.png", "occlusion_joint_errors.png"})
    EXPECT_TRUE(fs::exists(dir + "/" + png)) << png;

  // one seed, the same bytes: a second run from scratch in another folder
  const std::string dir2 = TempDir("again");
  auto again = RunExperiment(*sim, TinyOptions(dir2));
  ASSERT_TRUE(again.ok()) << again.status().ToString();
  for (const char* file :
       {"results.json", "occlusion_error_vs_fraction.png", "occlusion_joint_errors.png"})
    EXPECT_EQ(ReadAll(dir + "/" + file), ReadAll(dir2 + "/" + file)) << file;
  EXPECT_EQ(r->text, again->text);
  fs::remove_all(dir);
  fs::remove_all(dir2);
}

// Each row's meta carries the frame's occlusion ground truth as the simulation rendered it, and
// the feature cache keeps it (format version 2; a version-1 file is recomputed).
TEST(OcclusionStudyTest, RowMetaCarriesTheOcclusionGroundTruthThroughTheCache) {
  std::string yaml = kTinyYaml;
  yaml.replace(yaml.find("noise:"), 0, "occlusion: {target: 0.3, kinds: [box]}\n");
  auto scenario = ParseScenario(yaml, "tiny-occluded.yaml");
  ASSERT_TRUE(scenario.ok()) << scenario.status().ToString();
  auto sim = Simulation::Create(*scenario);
  ASSERT_TRUE(sim.ok()) << sim.status().ToString();
  const std::string dir = TempDir("meta");
  ExtractionOptions eo;
  eo.selection.every = 2;
  eo.cache_dir = dir;
  ExtractionReport fresh_report, cached_report;
  auto fresh = ExtractScenarioFeatures(**sim, {{FeatureKind::kAgex, ""}}, eo, &fresh_report);
  ASSERT_TRUE(fresh.ok()) << fresh.status().ToString();
  const TrainingSet& set = (*fresh)[0];
  ASSERT_EQ(set.size(), 6u);
  for (size_t r = 0; r < set.size(); ++r) {
    const FrameMetadata& m = set.meta[r];
    auto frame = (*sim)->RenderFrame(m.sequence == (*sim)->sequences()[0].name ? 0 : 1, m.frame);
    ASSERT_TRUE(frame.ok()) << frame.status().ToString();
    EXPECT_EQ(m.occluded_fraction, frame->occluded_fraction) << r;
    EXPECT_EQ(m.occlusion_target, 0.3) << r;
    EXPECT_EQ(m.joint_occlusion, frame->joint_occlusion) << r;
    for (uint8_t j : m.joint_occlusion) EXPECT_LE(j, 3) << r;
  }
  auto cached = ExtractScenarioFeatures(**sim, {{FeatureKind::kAgex, ""}}, eo, &cached_report);
  ASSERT_TRUE(cached.ok());
  ASSERT_TRUE(cached_report.from_cache[0]);
  for (size_t r = 0; r < set.size(); ++r) {
    EXPECT_EQ((*cached)[0].meta[r].occluded_fraction, set.meta[r].occluded_fraction);
    EXPECT_EQ((*cached)[0].meta[r].occlusion_target, set.meta[r].occlusion_target);
    EXPECT_EQ((*cached)[0].meta[r].joint_occlusion, set.meta[r].joint_occlusion);
  }
  // a file of the first version (without the occlusion fields) is not read
  const std::string path = fresh_report.cache_files[0];
  {
    std::fstream f(path, std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(12);
    f.put(static_cast<char>(1));
  }
  const std::string key = FeatureCacheKey((*sim)->scenario(), (*sim)->seed(), eo.selection,
                                          (*MakeFeatureExtractor("AGEX"))->spec());
  auto old = ReadFeatureCache(path, key);
  ASSERT_FALSE(old.ok());
  EXPECT_NE(old.status().message().find("cache version 1, expected 2"), std::string::npos)
      << old.status().message();
  // a generated dataset's rows do not know their occlusion
  const FrameMetadata unknown;
  EXPECT_TRUE(std::isnan(unknown.occluded_fraction));
  EXPECT_EQ(unknown.joint_occlusion[0], kJointOcclusionUnknown);
  fs::remove_all(dir);
}

TEST(OcclusionStudyTest, BadOptionsAreRefusedNamingThem) {
  auto sim = TinySimulation();
  ASSERT_TRUE(sim);
  const std::string dir = TempDir("bad");
  auto fails_with = [&](ExperimentOptions o, const std::string& what) {
    auto r = RunExperiment(*sim, o);
    ASSERT_FALSE(r.ok()) << what;
    EXPECT_NE(r.status().message().find(what), std::string::npos) << r.status().message();
  };
  ExperimentOptions o = TinyOptions(dir);
  o.occlusion_levels = {0, 1.5};
  fails_with(o, "[0, 0.95]");
  o = TinyOptions(dir);
  o.occlusion_levels = {0.3, 0.30};
  fails_with(o, "given twice");
  o = TinyOptions(dir);
  o.occlusion_parts = {"tail"};
  fails_with(o, "'tail' is not a body part or part group");
  o = TinyOptions(dir);
  o.occlusion_models = {"knn", "hmm"};
  fails_with(o, "model 'hmm'");
  o = TinyOptions(dir);
  o.occlusion_levels = {};
  fails_with(o, "'occlusion_levels' is empty");
  fs::remove_all(dir);
}

}  // namespace
}  // namespace posecast
