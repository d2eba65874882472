// Training a viewpoint model and the moving-sensor loop on a real (short) simulation.
#include "posecast/viewpoint/viewpoint_loop.h"

#include <gtest/gtest.h>

#include <cmath>

#include "posecast/estimators/pose_model.h"
#include "posecast/experiments/extraction.h"

namespace posecast {
namespace {

// a walk seen by four SR4000s around the person (every 90 degrees), 12 frames
const char* kYaml = R"(schema_version: 1
name: test-viewpoint
seed: 9
frames: 12
bodies:
  - {name: male, file: bodies/quaternius-human-male.glb}
clips:
  - {file: mocap/cmu-3dsmax/131_01.bvh, action: walk}
sensors:
  - {name: s, preset: sr4000, follow: true, pose: {position: [0.0, -3.0, 1.0], look_at: [0.0, 0.0, 0.95]}}
  - {name: e, preset: sr4000, follow: true, pose: {position: [3.0, 0.0, 1.0], look_at: [0.0, 0.0, 0.95]}}
  - {name: n, preset: sr4000, follow: true, pose: {position: [0.0, 3.0, 1.0], look_at: [0.0, 0.0, 0.95]}}
  - {name: w, preset: sr4000, follow: true, pose: {position: [-3.0, 0.0, 1.0], look_at: [0.0, 0.0, 0.95]}}
noise:
  enabled: true
)";

class ViewpointLoopTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    auto scenario = ParseScenario(kYaml, "test.yaml");
    ASSERT_TRUE(scenario.ok()) << scenario.status().ToString();
    auto sim = Simulation::Create(*scenario);
    ASSERT_TRUE(sim.ok()) << sim.status().ToString();
    sim_ = std::move(sim).value().release();
    auto spec = ModelSpec::Parse("VISH:knn", 1);
    ASSERT_TRUE(spec.ok());
    auto sets = ExtractScenarioFeatures(*sim_, {spec->feature}, {});
    ASSERT_TRUE(sets.ok()) << sets.status().ToString();
    auto model = TrainPoseModel((*sets)[0], *spec, spec->feature);
    ASSERT_TRUE(model.ok()) << model.status().ToString();
    model_ = new PoseModel(std::move(model).value());
    auto scorer = ViewpointScorer::Create(*sim_, *model_, 2);
    ASSERT_TRUE(scorer.ok()) << scorer.status().ToString();
    scorer_ = std::move(scorer).value().release();
    ViewTrainOptions o;
    o.grid.azimuths = 8;
    o.grid.distances_m = {3.0};
    o.grid.heights_m = {1.0};
    o.every = 4;
    o.horizon_s = 0.2;
    auto vm = TrainViewModel(*scorer_, *model_, o);
    ASSERT_TRUE(vm.ok()) << vm.status().ToString();
    view_ = new ViewModel(std::move(vm).value());
  }
  static void TearDownTestSuite() {
    delete view_;
    delete scorer_;
    delete model_;
    delete sim_;
  }
  static Simulation* sim_;
  static PoseModel* model_;
  static ViewpointScorer* scorer_;
  static ViewModel* view_;
};
Simulation* ViewpointLoopTest::sim_ = nullptr;
PoseModel* ViewpointLoopTest::model_ = nullptr;
ViewpointScorer* ViewpointLoopTest::scorer_ = nullptr;
ViewModel* ViewpointLoopTest::view_ = nullptr;

TEST_F(ViewpointLoopTest, TrainingScoresEveryPoseFromEveryCandidate) {
  ASSERT_TRUE(view_);
  // 4 sequences x frames 0, 4, 8
  EXPECT_EQ(view_->rows(), 12);
  EXPECT_EQ(view_->errors.cols(), 8);
  EXPECT_EQ(view_->actions, std::vector<std::string>{"walk"});
  int finite = 0;
  for (Eigen::Index i = 0; i < view_->errors.size(); ++i)
    if (std::isfinite(view_->errors.data()[i])) {
      ++finite;
      EXPECT_LT(view_->errors.data()[i], 0.6f);
    }
  EXPECT_EQ(finite, view_->errors.size());
  // the view from the candidate the pose model was trained from (front of sequence s, frame 0)
  // is close to the truth: k = 1 finds the training frame's own pose or its neighbour
  EXPECT_LT(view_->errors.minCoeff(), 0.12f);
  // the successor is the same body 0.2 s later: near, but not identical
  const double moved = (view_->successors.row(0) - view_->descriptors.row(0)).norm();
  EXPECT_GT(moved, 0.01);
  EXPECT_LT(moved, 1.5);
  // byte-identical when trained again
  ViewTrainOptions o;
  o.grid = view_->grid;
  o.every = 4;
  o.horizon_s = 0.2;
  auto again = TrainViewModel(*scorer_, *model_, o);
  ASSERT_TRUE(again.ok());
  EXPECT_EQ(*SerializeViewModel(*again), *SerializeViewModel(*view_));
}

TEST_F(ViewpointLoopTest, EveryPolicyRunsWithinLimitsAndTheSameTwice) {
  ASSERT_TRUE(view_);
  auto truth = ComputeTruthTable(*scorer_, view_->grid, 0, 3);
  ASSERT_TRUE(truth.ok()) << truth.status().ToString();
  EXPECT_EQ(truth->errors.size(), 4u);
  LoopOptions o;
  o.limits.max_speed_mps = 1.0;
  o.limits.max_turn_dps = 90;
  std::vector<Eigen::Vector3d> paths;  // where each policy ends
  for (int p = 0; p < kViewpointPolicyCount; ++p) {
    const auto policy = static_cast<ViewpointPolicy>(p);
    auto a = RunViewpointLoop(*scorer_, *view_, 0, policy, o, &*truth);
    ASSERT_TRUE(a.ok()) << PolicyName(policy) << ": " << a.status().ToString();
    ASSERT_EQ(a->size(), 12u);
    auto b = RunViewpointLoop(*scorer_, *view_, 0, policy, o, &*truth);
    ASSERT_TRUE(b.ok());
    for (size_t f = 0; f < a->size(); ++f) {
      EXPECT_EQ((*a)[f].error_m, (*b)[f].error_m) << PolicyName(policy) << " frame " << f;
      EXPECT_EQ((*a)[f].sensor, (*b)[f].sensor);
      EXPECT_FALSE((*a)[f].failure) << PolicyName(policy) << " frame " << f;
      EXPECT_LT((*a)[f].error_m, 0.6);
      EXPECT_GE((*a)[f].sensor.z(), o.limits.min_height_m - 1e-9);
      EXPECT_LE((*a)[f].sensor.z(), o.limits.max_height_m + 1e-9);
      EXPECT_GE((*a)[f].relative.distance_m, o.limits.min_distance_m - 0.05);
      if (f > 0) {
        const double step = ((*a)[f].sensor - (*a)[f - 1].sensor).norm();
        EXPECT_LE(step, 1.0 / 25 + 1e-9);
        EXPECT_NEAR((*a)[f].travelled_m - (*a)[f - 1].travelled_m, step, 1e-9);
        // the optical axis turns at most max_turn / 25 per frame
        const Eigen::Vector3d z0 = (*a)[f - 1].sensor_pose.R.row(2),
                              z1 = (*a)[f].sensor_pose.R.row(2);
        EXPECT_LE(std::acos(std::min(1.0, z0.dot(z1))), 2 * 90 * M_PI / 180 / 25 + 1e-9);
      }
    }
    paths.push_back((*a).back().sensor);
    if (policy == ViewpointPolicy::kFixedFront) {
      // starts 3 m in front of the person
      EXPECT_NEAR((*a)[0].relative.azimuth_deg, 0, 1e-6);
      EXPECT_NEAR((*a)[0].relative.distance_m, 3, 1e-6);
    }
  }
  // the policies go different ways: fixed-front, fixed-random and orbit end apart
  EXPECT_GT((paths[0] - paths[1]).norm(), 0.05);
  EXPECT_GT((paths[0] - paths[2]).norm(), 0.05);
  EXPECT_FALSE(RunViewpointLoop(*scorer_, *view_, 0, ViewpointPolicy::kOracle, o).ok());
  // bad options and tables are refused, naming what is wrong
  LoopOptions bad = o;
  bad.orbit_dps = std::nan("");
  EXPECT_FALSE(RunViewpointLoop(*scorer_, *view_, 0, ViewpointPolicy::kOrbit, bad).ok());
  bad = o;
  bad.oracle_reach_s = -1;
  EXPECT_FALSE(RunViewpointLoop(*scorer_, *view_, 0, ViewpointPolicy::kOracle, bad, &*truth).ok());
  bad = o;
  bad.start.height_m = 5;  // above the height band
  auto above = RunViewpointLoop(*scorer_, *view_, 0, ViewpointPolicy::kFixedFront, bad);
  ASSERT_FALSE(above.ok());
  EXPECT_NE(above.status().message().find("the start"), std::string::npos);
  TruthTable broken = *truth;
  broken.every = 0;
  EXPECT_FALSE(RunViewpointLoop(*scorer_, *view_, 0, ViewpointPolicy::kOracle, o, &broken).ok());
  broken = *truth;
  broken.errors[1].resize(3);
  EXPECT_FALSE(RunViewpointLoop(*scorer_, *view_, 0, ViewpointPolicy::kOracle, o, &broken).ok());
  EXPECT_FALSE(RunViewpointLoop(*scorer_, *view_, 7, ViewpointPolicy::kOrbit, o).ok());
}

TEST_F(ViewpointLoopTest, AViewWithoutTheBodyIsAFailureThatCounts) {
  ASSERT_TRUE(view_);
  // a scorer that needs more body pixels than the image has: every frame fails, none is
  // skipped, and each counts with the error of the pose the robot last knew
  auto blind = ViewpointScorer::Create(*sim_, *model_, 1, 176 * 144 + 1);
  ASSERT_TRUE(blind.ok());
  auto frames = RunViewpointLoop(**blind, *view_, 0, ViewpointPolicy::kFixedFront, {});
  ASSERT_TRUE(frames.ok()) << frames.status().ToString();
  ASSERT_EQ(frames->size(), 12u);
  for (const LoopFrame& f : *frames) {
    EXPECT_TRUE(f.failure);
    EXPECT_TRUE(std::isfinite(f.error_m));
    EXPECT_GT(f.error_m, 0);
  }
  EXPECT_FALSE(ViewpointScorer::Create(*sim_, *model_, 1, 0).ok());
}

}  // namespace
}  // namespace posecast
