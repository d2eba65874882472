// posecast viewpoint evaluate's library call on a short real simulation: every policy's rows,
// the reductions against fixed-front, results.json, the figures, and the same bytes twice.
#include "posecast/experiments/viewpoint_eval.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "posecast/estimators/pose_model.h"
#include "posecast/experiments/extraction.h"
#include "posecast/renderer/png_io.h"

namespace posecast {
namespace {

namespace fs = std::filesystem;

// a walk and a jump seen from two sides, 10 frames each
const char* kYaml = R"(schema_version: 1
name: test-viewpoint-eval
seed: 4
frames: 10
bodies:
  - {name: male, file: bodies/quaternius-human-male.glb}
clips:
  - {file: mocap/cmu-3dsmax/131_01.bvh, action: walk}
  - {file: mocap/cmu-iclone/002_04.bvh, action: jump}
sensors:
  - {name: s, preset: sr4000, follow: true, pose: {position: [0.0, -3.0, 1.0], look_at: [0.0, 0.0, 0.95]}}
  - {name: n, preset: sr4000, follow: true, pose: {position: [0.0, 3.0, 1.0], look_at: [0.0, 0.0, 0.95]}}
noise:
  enabled: true
)";

std::string Read(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

TEST(ViewpointEvalTest, EveryPolicyHasRowsFiguresAndTheSameResultsTwice) {
  auto scenario = ParseScenario(kYaml, "test.yaml");
  ASSERT_TRUE(scenario.ok()) << scenario.status().ToString();
  auto sim = Simulation::Create(*scenario);
  ASSERT_TRUE(sim.ok()) << sim.status().ToString();
  auto spec = ModelSpec::Parse("VISH:knn", 1);
  auto sets = ExtractScenarioFeatures(**sim, {spec->feature}, {});
  ASSERT_TRUE(sets.ok()) << sets.status().ToString();
  auto model = TrainPoseModel((*sets)[0], *spec, spec->feature);
  ASSERT_TRUE(model.ok());
  auto scorer = ViewpointScorer::Create(**sim, *model, 2);
  ASSERT_TRUE(scorer.ok());
  ViewTrainOptions to;
  to.grid.azimuths = 6;
  to.grid.distances_m = {3.0};
  to.grid.heights_m = {1.0};
  to.every = 5;
  to.horizon_s = 0.2;
  MappingValidation validation;
  auto vm = TrainViewModel(**scorer, *model, to, &validation);
  ASSERT_TRUE(vm.ok()) << vm.status().ToString();
  EXPECT_LE(validation.oracle_m, validation.best_fixed_m);
  EXPECT_LE(validation.best_fixed_m, validation.front_m + 1e-12);

  const fs::path dir = fs::path(testing::TempDir()) / "viewpoint_eval";
  fs::remove_all(dir);
  ViewpointEvalOptions o;
  o.out_dir = (dir / "a").string();
  o.truth_every = 5;
  auto a = EvaluateViewpoints(**sim, *vm, o);
  ASSERT_TRUE(a.ok()) << a.status().ToString();
  // 7 policies x (2 actions + all)
  ASSERT_EQ(a->rows.size(), 21u);
  for (const ViewpointRow& r : a->rows) {
    EXPECT_GT(r.frames, 0) << r.policy << " " << r.action;
    EXPECT_GT(r.zeta1_m, 0);
    EXPECT_LT(r.zeta1_m, 0.6);
    EXPECT_GE(r.zeta2_at_0_2, 0);
    EXPECT_LE(r.zeta2_at_0_2, 1);
    if (r.policy == "fixed-front") {
      EXPECT_EQ(r.mean_reduction_pct, 0);
      EXPECT_EQ(r.std_reduction_pct, 0);
    }
    if (r.policy == "oracle") {
      EXPECT_EQ(r.oracle_gap_m, 0);
    }
  }
  // the reductions are against fixed-front's row of the same action
  for (const ViewpointRow& r : a->rows)
    for (const ViewpointRow& f : a->rows)
      if (f.policy == "fixed-front" && f.action == r.action) {
        EXPECT_NEAR(r.mean_reduction_pct, 100 * (1 - r.zeta1_m / f.zeta1_m), 1e-9);
        EXPECT_NEAR(r.std_reduction_pct, 100 * (1 - r.std_m / f.std_m), 1e-9);
      }
  const ViewpointRow& all = a->rows[2];
  EXPECT_EQ(all.action, "all");
  EXPECT_EQ(all.frames, 40);  // 4 sequences x 10 frames, failures included
  EXPECT_NE(a->table.find("continuous-best"), std::string::npos);
  // results.json names each row's policy and zeta1_m
  auto doc = nlohmann::json::parse(Read(o.out_dir + "/results.json"));
  EXPECT_EQ(doc["format"], "posecast-viewpoint");
  ASSERT_EQ(doc["rows"].size(), 21u);
  EXPECT_EQ(doc["rows"][20]["policy"], "oracle");
  EXPECT_DOUBLE_EQ(doc["rows"][20]["zeta1_m"].get<double>(), a->rows[20].zeta1_m);
  EXPECT_EQ(doc["azimuth_error_m"]["walk"].size(), 6u);
  // the figures: the polar plot and per sequence a path and an error-over-time plot
  EXPECT_EQ(a->files.size(), 1u + 1u + 2u * 4u);
  for (const std::string& f : a->files) {
    if (f.size() < 4 || f.substr(f.size() - 4) != ".png") continue;
    auto image = ReadPngRgb8(f);
    ASSERT_TRUE(image.ok()) << f << ": " << image.status().ToString();
    EXPECT_GT(image->width, 400);
  }
  // the same seed: the same bytes
  o.out_dir = (dir / "b").string();
  auto b = EvaluateViewpoints(**sim, *vm, o);
  ASSERT_TRUE(b.ok());
  EXPECT_EQ(Read((dir / "a" / "results.json").string()),
            Read((dir / "b" / "results.json").string()));
  // bad options are refused before anything runs
  ViewpointEvalOptions bad = o;
  bad.out_dir.clear();
  EXPECT_FALSE(EvaluateViewpoints(**sim, *vm, bad).ok());
  bad = o;
  bad.policies.clear();
  EXPECT_FALSE(EvaluateViewpoints(**sim, *vm, bad).ok());
  bad = o;
  bad.loop.limits.max_speed_mps = -1;
  EXPECT_FALSE(EvaluateViewpoints(**sim, *vm, bad).ok());
}

}  // namespace
}  // namespace posecast
