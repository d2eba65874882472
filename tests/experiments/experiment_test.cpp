#include "posecast/experiments/experiment.h"
#include "posecast/experiments/protocol_runner.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <Eigen/Geometry>
#include <nlohmann/json.hpp>

#include "posecast/bodies/body.h"
#include "posecast/bodies/skinning.h"
#include "posecast/core/data_paths.h"
#include "posecast/datasets/dataset.h"
#include "posecast/datasets/generator.h"
#include "posecast/estimators/knn.h"
#include "posecast/estimators/model_file.h"
#include "posecast/estimators/pose_model.h"
#include "posecast/experiments/extraction.h"
#include "posecast/experiments/feature_cache.h"
#include "posecast/experiments/results.h"
#include "posecast/experiments/score.h"
#include "posecast/renderer/renderer.h"
#include "posecast/renderer/sensor_preset.h"
#include "posecast/renderer/tof_noise.h"

namespace posecast {
namespace {

namespace fs = std::filesystem;

// two walking clips on the male body, 6 frames each at 5 fps, noise on
constexpr const char* kTinyYaml = R"(schema_version: 1
name: test-experiment
seed: 11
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
  const fs::path p = fs::temp_directory_path() / ("posecast_experiment_test_" + name);
  fs::remove_all(p);
  fs::create_directories(p);
  return p.string();
}

// the tiny scenario with `frames` frames per clip
std::unique_ptr<Simulation> TinySimulation(int frames = 6) {
  std::string yaml = kTinyYaml;
  yaml.replace(yaml.find("frames: 6"), 9, "frames: " + std::to_string(frames));
  auto scenario = ParseScenario(yaml, "tiny.yaml");
  EXPECT_TRUE(scenario.ok()) << scenario.status().ToString();
  if (!scenario.ok()) return nullptr;
  auto sim = Simulation::Create(*scenario);
  EXPECT_TRUE(sim.ok()) << sim.status().ToString();
  return sim.ok() ? std::move(sim).value() : nullptr;
}

double MaxJointDistance(const Pose15& a, const Pose15& b) {
  double m = 0;
  for (int j = 0; j < kJointCount; ++j) m = std::max(m, (a[j] - b[j]).norm());
  return m;
}

// ---------------------------------------------------------------------------------------------

TEST(ExperimentTest, FeatureListsTakeLabelsAndNameWhatIsWrong) {
  ExperimentOptions o;
  ASSERT_TRUE(
      ParseFeatureList("VISH,vfh,VISH-fast=VISH:outlier_search=window;frame_normals=1", &o).ok());
  ASSERT_EQ(o.features.size(), 3u);
  EXPECT_EQ(o.features[1].kind, FeatureKind::kVfh);
  EXPECT_EQ(o.features[2].params, "outlier_search=window;frame_normals=1");
  EXPECT_EQ(o.FeatureLabel(0), "VISH");
  EXPECT_EQ(o.FeatureLabel(1), "VFH");
  EXPECT_EQ(o.FeatureLabel(2), "VISH-fast");
  ExperimentOptions untouched;
  EXPECT_EQ(untouched.FeatureLabel(2), "AGEX");
  auto twice = ParseFeatureList("VISH,VISH:outlier_k=10", &untouched);
  ASSERT_FALSE(twice.ok());
  EXPECT_NE(twice.message().find("the label 'VISH' names two features"), std::string::npos)
      << twice.message();
  EXPECT_FALSE(ParseFeatureList("VISH,,VFH", &untouched).ok());
  // a region's commas stay inside its spec
  ExperimentOptions region;
  ASSERT_TRUE(
      ParseFeatureList("AGEX:region=-1,-1,0,1,1,2,C=VISH:region=-1,-1,0,1,1,2;outlier_k=9", &region)
          .ok());
  ASSERT_EQ(region.features.size(), 2u);
  EXPECT_EQ(region.features[0].params, "region=-1,-1,0,1,1,2");
  EXPECT_EQ(region.FeatureLabel(1), "C");
  EXPECT_EQ(region.features[1].params, "region=-1,-1,0,1,1,2;outlier_k=9");
  // two features under one label are refused by the experiment too
  ExperimentOptions same;
  same.out_dir = TempDir("labels");
  same.features = {{FeatureKind::kVish, ""}, {FeatureKind::kVish, "outlier_k=10"}};
  EXPECT_FALSE(PrepareExperiment(same).ok());
  EXPECT_FALSE(ParseFeatureList("HOG", &untouched).ok());
  auto hog = ParseFeatureList("VISH,HOG", &untouched);
  ASSERT_FALSE(hog.ok());
  EXPECT_NE(hog.message().find("unknown feature 'HOG'"), std::string::npos) << hog.message();
  EXPECT_FALSE(ParseFeatureList("X=VISH:colour=red", &untouched).ok());
  EXPECT_EQ(untouched.features.size(), 3u);  // a failed parse changes nothing
}

// Generate -> train from the dataset folder -> save -> load -> estimate from depth PNG and
// camera.json. With k = 1 the estimate of a training frame is that frame's own pose (the PNG
// features are the training features), so it equals the ground truth of joints.csv.
TEST(ExperimentTest, TrainSaveLoadEstimateGivesTheSameEstimatesAndRecoversTrainingFrames) {
  auto sim = TinySimulation();
  ASSERT_TRUE(sim);
  const std::string dir = TempDir("dataset");
  GenerateOptions go;
  go.out_dir = dir;
  go.frames = 4;
  auto gen = Generate(*sim, go);
  ASSERT_TRUE(gen.ok()) << gen.status().ToString();

  ExtractionOptions eo;
  auto dataset = Dataset::Open(dir);
  ASSERT_TRUE(dataset.ok()) << dataset.status().ToString();
  auto set = ExtractDatasetFeatures(*dataset, {FeatureKind::kVish, ""}, eo);
  ASSERT_TRUE(set.ok()) << set.status().ToString();
  ASSERT_EQ(set->size(), 8u);
  auto spec = ModelSpec::Parse("VISH:knn", 1);
  ASSERT_TRUE(spec.ok());
  auto extractor = MakeFeatureExtractor("VISH");
  ASSERT_TRUE(extractor.ok());
  auto model = TrainPoseModel(*set, *spec, (*extractor)->feature_spec());
  ASSERT_TRUE(model.ok()) << model.status().ToString();
  const std::string path = dir + "/vish_knn.model";
  ASSERT_TRUE(SaveModel(path, *model).ok());
  auto loaded = LoadModel(path);
  ASSERT_TRUE(loaded.ok()) << loaded.status().ToString();
  auto loaded_extractor = ModelFeatureExtractor(*loaded);
  ASSERT_TRUE(loaded_extractor.ok()) << loaded_extractor.status().ToString();
  EXPECT_EQ((*loaded_extractor)->spec(), (*extractor)->spec());

  const std::string seq = dir + "/" + sim->sequences()[1].name;
  auto truth = Dataset::Open(seq);
  ASSERT_TRUE(truth.ok()) << truth.status().ToString();
  ASSERT_EQ(truth->sequences().size(), 1u);
  EXPECT_EQ(truth->sequences()[0].action, "walk");
  for (int frame : {0, 3}) {
    auto camera = LoadSequenceCamera(seq + "/camera.json", frame);
    ASSERT_TRUE(camera.ok()) << camera.status().ToString();
    char name[32];
    std::snprintf(name, sizeof name, "/depth/%06d.png", frame);
    auto input = LoadDepthImage(seq + name, *camera);
    ASSERT_TRUE(input.ok()) << input.status().ToString();
    auto before = EstimateWorldPose(*model, **extractor, *input);
    auto after = EstimateWorldPose(*loaded, **loaded_extractor, *input);
    ASSERT_TRUE(before.ok() && after.ok());
    EXPECT_EQ(MaxJointDistance(*before, *after), 0.0);
    // joints.csv has the world truth to 6 decimals
    EXPECT_LT(MaxJointDistance(*after, truth->sequences()[0].world[frame]), 2e-6)
        << "frame " << frame;
    // the Dataset reads the same frame as the single-file readers
    auto same = truth->ReadFrame(0, frame);
    ASSERT_TRUE(same.ok()) << same.status().ToString();
    EXPECT_EQ(same->depth_m, input->depth_m);
    EXPECT_EQ(same->camera.pose.R, input->camera.pose.R);
    // the scenario writes no label images: asking for them names the missing file
    auto no_labels = truth->ReadFrame(0, frame, /*labels=*/true);
    ASSERT_FALSE(no_labels.ok());
    EXPECT_NE(no_labels.status().message().find("labels/"), std::string::npos)
        << no_labels.status().message();
  }
  // bad inputs are errors naming the file
  EXPECT_FALSE(LoadSequenceCamera(seq + "/camera.json", 999).ok());
  EXPECT_FALSE(LoadSequenceCamera(seq + "/joints.csv", 0).ok());
  Camera wrong = *LoadSequenceCamera(seq + "/camera.json", 0);
  wrong.intrinsics.width = 100;
  auto mismatch = LoadDepthImage(seq + "/depth/000000.png", wrong);
  ASSERT_FALSE(mismatch.ok());
  EXPECT_NE(mismatch.status().message().find("000000.png"), std::string::npos);
  fs::remove_all(dir);
}

// k-NN returns a training frame itself as its nearest neighbour, with zero error; the SVM model
// survives a save / load round trip with identical estimates.
TEST(ExperimentTest, KnnFindsTrainingFramesThemselvesAndModelsRoundTrip) {
  auto sim = TinySimulation();
  ASSERT_TRUE(sim);
  ExtractionOptions eo;
  eo.selection.every = 2;  // frames 0, 2, 4 of each clip
  ExtractionReport report;
  auto sets = ExtractScenarioFeatures(*sim, {{FeatureKind::kVfh, ""}, {FeatureKind::kAgex, ""}}, eo,
                                      &report);
  ASSERT_TRUE(sets.ok()) << sets.status().ToString();
  ASSERT_EQ(sets->size(), 2u);
  EXPECT_EQ(report.frames, 6);
  EXPECT_EQ(report.frames_rendered, 6);
  const TrainingSet& vfh = (*sets)[0];
  ASSERT_EQ(vfh.size(), 6u);
  EXPECT_EQ(vfh.dimension(), 308);
  EXPECT_EQ((*sets)[1].dimension(), 20);
  EXPECT_EQ(vfh.meta[3].sequence, sim->sequences()[1].name);
  EXPECT_EQ(vfh.meta[3].frame, 0);
  EXPECT_EQ(vfh.meta[3].clip, "131_02");
  EXPECT_EQ(vfh.meta[3].body, "male");
  // camera-frame poses: the person stands about 3 m in front of the sensor
  EXPECT_NEAR(vfh.poses[0][static_cast<int>(Joint::kHipCentre)].z(), 3.0, 0.4);

  auto knn = KnnPoseEstimator::Train(vfh.features, vfh.poses, 1);
  ASSERT_TRUE(knn.ok());
  auto nb = knn->Neighbours(vfh.features);
  ASSERT_TRUE(nb.ok());
  for (int i = 0; i < 6; ++i) {
    EXPECT_EQ((*nb)[i][0].index, i);
    EXPECT_EQ((*nb)[i][0].distance_sq, 0.0);
  }
  auto est = knn->Estimate(vfh.features);
  ASSERT_TRUE(est.ok());
  for (int i = 0; i < 6; ++i) EXPECT_EQ(MaxJointDistance((*est)[i], vfh.poses[i]), 0.0);

  ModelSpec svm_spec;
  svm_spec.feature = {FeatureKind::kAgex, ""};
  svm_spec.kind = ModelKind::kSvm;
  auto svm = TrainPoseModel((*sets)[1], svm_spec, svm_spec.feature);
  ASSERT_TRUE(svm.ok()) << svm.status().ToString();
  auto bytes = SerializeModel(*svm);
  ASSERT_TRUE(bytes.ok());
  auto back = ParseModel(*bytes, "svm.model");
  ASSERT_TRUE(back.ok()) << back.status().ToString();
  auto e1 = svm->Estimate((*sets)[1].features);
  auto e2 = back->Estimate((*sets)[1].features);
  ASSERT_TRUE(e1.ok() && e2.ok());
  for (int i = 0; i < 6; ++i) EXPECT_EQ(MaxJointDistance((*e1)[i], (*e2)[i]), 0.0);
}

// The cache is read on a second run (nothing rendered), ignored when its key differs, and
// recomputed when a byte of it is flipped.
TEST(ExperimentTest, FeatureCacheIsReusedAndRecomputedWhenCorrupt) {
  auto sim = TinySimulation();
  ASSERT_TRUE(sim);
  const std::string dir = TempDir("cache");
  ExtractionOptions eo;
  eo.selection.every = 3;
  eo.cache_dir = dir;
  ExtractionReport r1, r2, r3;
  auto first = ExtractScenarioFeatures(*sim, {{FeatureKind::kAgex, ""}}, eo, &r1);
  ASSERT_TRUE(first.ok()) << first.status().ToString();
  EXPECT_FALSE(r1.from_cache[0]);
  EXPECT_EQ(r1.frames_rendered, 4);
  ASSERT_TRUE(fs::exists(r1.cache_files[0]));

  auto second = ExtractScenarioFeatures(*sim, {{FeatureKind::kAgex, ""}}, eo, &r2);
  ASSERT_TRUE(second.ok());
  EXPECT_TRUE(r2.from_cache[0]);
  EXPECT_EQ(r2.frames_rendered, 0);
  EXPECT_EQ(r2.cache_files[0], r1.cache_files[0]);
  EXPECT_TRUE((*second)[0].features == (*first)[0].features);
  EXPECT_EQ((*second)[0].meta[1].frame, 3);

  // another frame selection is another key, another file
  ExtractionOptions other = eo;
  other.selection.max_per_sequence = 1;
  ExtractionReport r4;
  ASSERT_TRUE(ExtractScenarioFeatures(*sim, {{FeatureKind::kAgex, ""}}, other, &r4).ok());
  EXPECT_FALSE(r4.from_cache[0]);
  EXPECT_NE(r4.cache_files[0], r1.cache_files[0]);
  const std::string key = FeatureCacheKey(sim->scenario(), sim->seed(), eo.selection,
                                          (*MakeFeatureExtractor("AGEX"))->spec());
  EXPECT_TRUE(ReadFeatureCache(r1.cache_files[0], key).ok());
  EXPECT_FALSE(ReadFeatureCache(r1.cache_files[0], key + "x").ok());

  // flip one byte of the features
  {
    std::fstream f(r1.cache_files[0], std::ios::in | std::ios::out | std::ios::binary);
    f.seekg(0, std::ios::end);
    const auto size = static_cast<long>(f.tellg());
    f.seekp(size / 2);
    char c = 0;
    f.seekg(size / 2);
    f.get(c);
    f.seekp(size / 2);
    f.put(static_cast<char>(c ^ 0x5A));
  }
  auto corrupt = ReadFeatureCache(r1.cache_files[0], key);
  ASSERT_FALSE(corrupt.ok());
  EXPECT_NE(corrupt.status().message().find("checksum"), std::string::npos);
  auto third = ExtractScenarioFeatures(*sim, {{FeatureKind::kAgex, ""}}, eo, &r3);
  ASSERT_TRUE(third.ok());
  EXPECT_FALSE(r3.from_cache[0]);
  EXPECT_EQ(r3.frames_rendered, 4);
  ASSERT_EQ(r3.notes.size(), 1u);
  EXPECT_TRUE((*third)[0].features == (*first)[0].features);
  EXPECT_TRUE(ReadFeatureCache(r1.cache_files[0], key).ok());  // rewritten intact
  // a truncated file is refused too
  fs::resize_file(r1.cache_files[0], 20);
  EXPECT_FALSE(ReadFeatureCache(r1.cache_files[0], key).ok());
  fs::remove_all(dir);
}

// The whole experiment on the tiny scenario: results.json has the rows of every protocol, the
// PNGs are written, and a second run takes the features from the cache.
TEST(ExperimentTest, RunExperimentWritesResultsJsonRowsAndFigures) {
  auto sim = TinySimulation();
  ASSERT_TRUE(sim);
  const std::string dir = TempDir("run");
  ExperimentOptions o;
  o.out_dir = dir;
  o.features = {{FeatureKind::kVfh, ""}, {FeatureKind::kAgex, ""}};
  o.k_sweep = {1, 2};
  auto r = RunExperiment(*sim, o);
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  EXPECT_EQ(r->frames, 12);
  std::ifstream f(dir + "/results.json");
  const auto j = nlohmann::json::parse(f);
  std::vector<std::string> names;
  for (const auto& p : j.at("protocols")) names.push_back(p.at("name"));
  // one body: no cross-body split
  EXPECT_EQ(names, (std::vector<std::string>{"random-80-20", "cv5", "held-out-clips"}));
  for (const auto& p : j.at("protocols")) {
    // per feature: k-NN at k = 3, 1, 2 and SVM
    ASSERT_EQ(p.at("rows").size(), 8u) << p.at("name");
    const auto& row = p.at("rows")[0];
    EXPECT_EQ(row.at("feature"), "VFH");
    EXPECT_EQ(row.at("model"), "knn");
    EXPECT_EQ(row.at("k"), 3);
    const double zeta1 = row.at("zeta1_m"), sd = row.at("std_m"), z2 = row.at("zeta2_at_0_2");
    EXPECT_GT(zeta1, 0.0);
    EXPECT_LT(zeta1, 0.5);
    EXPECT_GT(sd, 0.0);
    EXPECT_GE(z2, 0.0);
    EXPECT_LE(z2, 1.0);
    EXPECT_EQ(p.at("rows")[3].at("model"), "svm");
    EXPECT_EQ(p.at("rows")[3].at("k"), 0);
  }
  // cv5 tests every frame once
  EXPECT_EQ(j.at("protocols")[1].at("test_frames"), 12);
  for (const char* png : {"fig2_11_knn_random-80-20.png", "fig2_13_svm_cv5.png",
                          "fig2_12_k_sweep_held-out-clips.png", "zeta2_random-80-20.png"}) {
    auto im = ReadPngRgb8(dir + "/" + png);
    ASSERT_TRUE(im.ok()) << png << ": " << im.status().ToString();
    EXPECT_GT(im->width, 100);
  }
  const std::string tables = FormatProtocolTables(r->protocols[0], 3);
  EXPECT_NE(tables.find("Table 2.2"), std::string::npos);
  EXPECT_NE(tables.find("Table 2.3"), std::string::npos);
  EXPECT_NE(tables.find("Overall"), std::string::npos);

  auto again = RunExperiment(*sim, o);
  ASSERT_TRUE(again.ok());
  EXPECT_EQ(again->extraction.frames_rendered, 0);
  EXPECT_EQ(again->protocols[0].rows[0].report.overall.zeta1_m,
            r->protocols[0].rows[0].report.overall.zeta1_m);
  fs::remove_all(dir);
}

TEST(ExperimentTest, Chapter4RunsTablesFiguresAndVariantsTheSameTwice) {
  // 25 frames per clip: 50 frames, the fewest chapter 4 takes is 40
  const auto sim = TinySimulation(25);
  ASSERT_TRUE(sim);
  const std::string dir = TempDir("chapter4");
  ExperimentOptions o;
  o.experiment = "chapter4";
  o.out_dir = dir;
  o.trials = 1;
  auto r = RunExperiment(*sim, o);
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  EXPECT_EQ(r->frames, 50);
  std::vector<std::string> names;
  for (const ProtocolResult& p : r->protocols) names.push_back(p.name);
  EXPECT_EQ(names, (std::vector<std::string>{"dissertation-trial-1", "dissertation-overall",
                                             "held-out-clips", "occlusion-cuboid",
                                             "occlusion-real-0.30"}));
  for (const ProtocolResult& p : r->protocols) {
    const bool occlusion = p.name.rfind("occlusion", 0) == 0;
    ASSERT_EQ(p.rows.size(), occlusion ? 9u : 3u) << p.name;
    for (const ExperimentRow& row : p.rows) {
      EXPECT_GT(row.report.overall.zeta1_m, 0.0) << p.name << " " << row.model;
      EXPECT_FALSE(row.variant.empty());
    }
  }
  // the occluded rows differ from the non-occluded ones: the variant reached the models
  const ProtocolResult& cuboid = r->protocols[3];
  EXPECT_NE(cuboid.rows[0].report.overall.zeta1_m, cuboid.rows[3].report.overall.zeta1_m);
  for (const char* part : {"Table 4.2", "Table 4.3", "Table 4.4", "Fig. 4.20", "0.0235",
                           "prototypes", "inference per frame"})
    EXPECT_NE(r->text.find(part), std::string::npos) << part;
  for (const char* file : {"fig4_19_zeta2.png", "fig4_20_key_poses.png",
                           "fig4_22_threshold_error.png", "fig4_23_zeta2_thresholds.png",
                           "fig4_24_occlusion-cuboid.png", "fig4_24_occlusion-real-0.30.png"})
    EXPECT_TRUE(fs::exists(dir + "/" + file)) << file;
  std::ifstream f(dir + "/results.json");
  const auto j = nlohmann::json::parse(f);
  EXPECT_EQ(j.at("protocols")[3].at("rows")[4].at("model"), "nn-amm");
  EXPECT_EQ(j.at("protocols")[3].at("rows")[4].at("variant"), "occluded");
  // one seed, the same tables (the second run reads the features from the cache)
  auto again = RunExperiment(*sim, o);
  ASSERT_TRUE(again.ok());
  ASSERT_EQ(again->protocols.size(), r->protocols.size());
  for (size_t p = 0; p < r->protocols.size(); ++p)
    for (size_t k = 0; k < r->protocols[p].rows.size(); ++k)
      EXPECT_EQ(again->protocols[p].rows[k].report.overall.zeta1_m,
                r->protocols[p].rows[k].report.overall.zeta1_m)
          << r->protocols[p].name << " row " << k;
  o.chapter4_real_fractions = {1.5};
  auto bad = RunExperiment(*sim, o);
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.status().message().find("(0, 1)"), std::string::npos);
}

TEST(ExperimentTest, Chapter3RunsItsProtocolsAndOneActionMakesTheAmmANearestNeighbour) {
  // the tiny scenario with 15 frames per clip: 30 frames, one action (walk)
  const auto sim = TinySimulation(15);
  ASSERT_TRUE(sim);
  const std::string dir = TempDir("chapter3");
  ExperimentOptions o;
  o.experiment = "chapter3";
  o.out_dir = dir;
  o.trials = 1;
  auto r = RunExperiment(*sim, o);
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  EXPECT_EQ(r->frames, 30);
  std::vector<std::string> names;
  for (const ProtocolResult& p : r->protocols) names.push_back(p.name);
  // one body: no cross-body split
  EXPECT_EQ(names, (std::vector<std::string>{"dissertation-trial-1", "dissertation-overall",
                                             "held-out-clips"}));
  for (const ProtocolResult& p : r->protocols) {
    const ExperimentRow* nn = FindRow(p, "VISH", "knn", 1);
    const ExperimentRow* amm = FindRow(p, "VISH", "amm", 0);
    const ExperimentRow* full = FindRow(p, "VISH", "amm+kinematic", 0);
    ASSERT_TRUE(nn && amm && full) << p.name;
    // one action: the AMM's posterior is the inverse-distance weights, its arg max the nearest
    // key pose, so its error is nearest neighbour's exactly
    EXPECT_EQ(amm->report.overall.zeta1_m, nn->report.overall.zeta1_m) << p.name;
    EXPECT_GT(full->report.overall.zeta1_m, 0.0);
  }
  // 5-fold CV tests every frame once per trial
  EXPECT_EQ(r->protocols[1].rows[0].report.overall.frames, 30);
  EXPECT_NE(r->text.find("Table 3.2"), std::string::npos);
  EXPECT_NE(r->text.find("dissertation-overall"), std::string::npos);
  for (const char* part : {"Table 3.3", "Fig. 3.11", "classifier right", "0.0618"})
    EXPECT_NE(r->text.find(part), std::string::npos) << part;
  EXPECT_TRUE(fs::exists(dir + "/fig3_confusion.png"));
  // one action: Fig. 3.11 has one point, so no line chart
  EXPECT_FALSE(fs::exists(dir + "/fig3_11_actions_sweep.png"));
  std::ifstream f(dir + "/results.json");
  const auto j = nlohmann::json::parse(f);
  EXPECT_EQ(j.at("protocols")[1].at("rows")[1].at("model"), "amm");
  // every clip its own action (the dissertation's sequences): two actions, a sweep of two
  o.chapter3_actions = "clip";
  auto clips = RunExperiment(*sim, o);
  ASSERT_TRUE(clips.ok()) << clips.status().ToString();
  EXPECT_NE(clips->text.find("Actions (2, from the clips)"), std::string::npos) << clips->text;
  EXPECT_TRUE(fs::exists(dir + "/fig3_11_actions_sweep.png"));
  o.chapter3_actions = "sequence";
  auto bad = RunExperiment(*sim, o);
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.status().message().find("label or clip"), std::string::npos);
  o.chapter3_actions = "label";
  o.trials = 0;
  EXPECT_FALSE(RunExperiment(*sim, o).ok());
  fs::remove_all(dir);
}

TEST(ExperimentTest, VishInvestigationReportsTheTailBlocksAndTheVariants) {
  const auto sim = TinySimulation(30);
  ASSERT_TRUE(sim);
  const std::string dir = TempDir("vish");
  ExperimentOptions o;
  o.experiment = "vish";
  o.out_dir = dir;
  auto r = RunExperiment(*sim, o);
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  EXPECT_EQ(r->frames, 60);
  for (const char* part :
       {"1. The tail", "node 6 shape", "3. Feature change", "best on validation"})
    EXPECT_NE(r->text.find(part), std::string::npos) << part;
  ASSERT_EQ(r->protocols.size(), 1u);
  // plain and weighted, for absolute and relative shape windows
  ASSERT_EQ(r->protocols[0].rows.size(), 4u);
  EXPECT_EQ(r->protocols[0].rows[0].feature, "VISH");
  EXPECT_EQ(r->protocols[0].rows[2].feature, "VISH-relative");
  for (const ExperimentRow& row : r->protocols[0].rows) {
    EXPECT_GT(row.report.overall.zeta1_m, 0.0) << row.feature;
    EXPECT_LT(row.report.overall.zeta1_m, 1.0) << row.feature;
  }
  EXPECT_NE(r->protocols[0].rows[1].feature.find("VISH-blocks-a"), std::string::npos);
  EXPECT_TRUE(fs::exists(dir + "/results.json"));
  fs::remove_all(dir);
}

// ---------------------------------------------------------------------------------------------
// Figs. 2.9 / 2.10: symmetric poses. The male body with the left arm raised sideways and,
// mirrored, the right arm raised, seen by a noise-free SR4000 3 m in front.

class SymmetricPoseTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    auto body = LoadBody(DataPath("bodies/quaternius-human-male.glb"));
    ASSERT_TRUE(body.ok()) << body.status().ToString();
    body_ = new Body(std::move(body).value());
    auto preset = LoadSensorPreset("sr4000");
    ASSERT_TRUE(preset.ok());
    camera_.intrinsics = preset->intrinsics;
    camera_.pose = CameraPose::LookAt({0, -3, 1.0}, {0, 0, 0.95});
  }
  static void TearDownTestSuite() {
    delete body_;
    body_ = nullptr;
  }

  // the rest pose with one upper arm turned by angle_deg about the world Y (front-back) axis
  static SkeletonPose ArmPose(bool left, double angle_deg) {
    const Skeleton& sk = body_->mesh.skeleton;
    SkeletonPose pose = sk.RestPose();
    const int joint = body_->canonical[static_cast<int>(left ? CanonicalJoint::kLeftUpperArm
                                                             : CanonicalJoint::kRightUpperArm)];
    const int parent = sk.parents[joint];
    const Eigen::Quaterniond parent_rot(sk.GlobalTransforms(pose)[parent].rotation());
    // a world rotation at the joint: local' = parent^-1 * world * parent * local
    const double a = angle_deg * M_PI / 180 * (left ? 1 : -1) * sign_;
    const Eigen::Quaterniond world(Eigen::AngleAxisd(a, Eigen::Vector3d::UnitY()));
    pose.rotation[joint] =
        (parent_rot.inverse() * world * parent_rot * pose.rotation[joint]).normalized();
    return pose;
  }

  static DepthImage Render(const SkeletonPose& pose) {
    LinearBlendSkinner skinner(body_->mesh);
    TriangleMesh mesh;
    skinner.Skin(pose, &mesh);
    mesh.vertex_part = body_->vertex_part;
    auto renderer = CreateRenderer(RendererBackend::kEmbree);
    EXPECT_TRUE(renderer.ok());
    EXPECT_TRUE((*renderer)->SetBody(mesh).ok());
    auto g = (*renderer)->Render(camera_);
    EXPECT_TRUE(g.ok());
    const DepthFrame d = IdealDepthFrame(*g);
    DepthImage in;
    in.width = d.width;
    in.height = d.height;
    in.depth_m = d.depth_m;
    in.camera = camera_;
    return in;
  }

  static Eigen::VectorXf Feature(const std::string& spec, const DepthImage& in) {
    auto e = MakeFeatureExtractor(spec);
    EXPECT_TRUE(e.ok());
    auto f = (*e)->Extract(in);
    EXPECT_TRUE(f.ok()) << f.status().ToString();
    return f.ok() ? *f : Eigen::VectorXf();
  }

  static Body* body_;
  static Camera camera_;
  static double sign_;
};

Body* SymmetricPoseTest::body_ = nullptr;
Camera SymmetricPoseTest::camera_;
double SymmetricPoseTest::sign_ = 1;

TEST_F(SymmetricPoseTest, VfhBarelySeparatesMirroredArmsWhereVishTellsThemApart) {
  ASSERT_TRUE(body_);
  const int lhand = static_cast<int>(Joint::kLeftWrist),
            rhand = static_cast<int>(Joint::kRightWrist);
  // choose the rotation sense that raises the hands
  const double rest_z = body_->GroundTruth(body_->mesh.skeleton.RestPose())[lhand].z();
  sign_ = 1;
  if (body_->GroundTruth(ArmPose(true, 60))[lhand].z() < rest_z) sign_ = -1;
  ASSERT_GT(body_->GroundTruth(ArmPose(true, 60))[lhand].z(), rest_z + 0.2);
  ASSERT_GT(body_->GroundTruth(ArmPose(false, 60))[rhand].z(), rest_z + 0.2);
  // the two poses are mirror images: left hand x = -(right hand x)
  EXPECT_NEAR(body_->GroundTruth(ArmPose(true, 60))[lhand].x(),
              -body_->GroundTruth(ArmPose(false, 60))[rhand].x(), 0.05);

  // training: each side at 40, 43, 77, 80 degrees (two poses with small perturbations);
  // queries: 60 degrees on each side, held out
  const std::vector<double> train_angles = {40, 43, 77, 80};
  double vfh_ratio = 0;
  for (const std::string spec : {"VFH", "VISH"}) {
    FeatureMatrix train(8, spec == "VFH" ? 308 : 4179);
    std::vector<Pose15> poses;
    std::vector<int> side;
    for (int s = 0; s < 2; ++s)
      for (double a : train_angles) {
        const SkeletonPose p = ArmPose(s == 0, a);
        train.row(static_cast<int>(poses.size())) = Feature(spec, Render(p)).transpose();
        poses.push_back(body_->GroundTruth(p));
        side.push_back(s);
      }
    const Eigen::VectorXf ql = Feature(spec, Render(ArmPose(true, 60)));
    const Eigen::VectorXf qr = Feature(spec, Render(ArmPose(false, 60)));
    // mirrored distance against the distance to the nearest same-side training frame
    const double cross = (ql - qr).norm();
    double within = 1e30;
    for (int r = 0; r < 4; ++r)
      within = std::min<double>(within, (ql - train.row(r).transpose()).norm());
    FeatureMatrix q(2, train.cols());
    q.row(0) = ql.transpose();
    q.row(1) = qr.transpose();
    auto knn = KnnPoseEstimator::Train(train, poses, 1);
    ASSERT_TRUE(knn.ok());
    auto nb = knn->Neighbours(q);
    ASSERT_TRUE(nb.ok());
    const int left_side = side[(*nb)[0][0].index], right_side = side[(*nb)[1][0].index];
    std::printf(
        "%s: |left(60) - right(60)| = %.3f, to the nearest left training frame %.3f, "
        "ratio %.2f; nearest "
        "neighbour of the left query is a %s frame, of the right query a %s frame\n",
        spec.c_str(), cross, within, cross / within, left_side == 0 ? "left" : "right",
        right_side == 0 ? "left" : "right");
    if (spec == "VISH") {
      // the mirrored pose is far, relative to the pose change, only for VISH
      EXPECT_GT(cross / within, 3 * vfh_ratio);
      EXPECT_EQ(left_side, 0);
      EXPECT_EQ(right_side, 1);
    } else {
      vfh_ratio = cross / within;
      // VFH: the mirrored pose is nearer than the same side 17 degrees away
      // (measured 0.91; its 1-NN still picked the right side here: 2.94 to the mirror vs 3.22)
      EXPECT_LT(vfh_ratio, 1.0);
    }
  }
}

}  // namespace
}  // namespace posecast
