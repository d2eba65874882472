// ABI 1.4's suggest_viewpoint(): a host closing the loop with it moves its sensor exactly as
// RunViewpointLoop's discrete-best and continuous-best policies do; one step is the viewpoint
// API's decision within the limits and obstacles (the host's and, on request, the scenario's);
// the constant-velocity predictor extrapolates the instance's estimates.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "viewpoint_abi_fixture.h"

namespace posecast::testing {
namespace {

TEST_F(Viewpoint14, AHostClosingTheLoopMovesAsRunViewpointLoop) {
  EXPECT_TRUE(api_->capabilities & POSECAST_CAP_VIEWPOINT);
  EXPECT_GE(POSECAST_ABI_MINOR_OF(api_->abi_version), 4u);  // 1.4 added the viewpoint step
  auto scenario = ParseScenario(testing::kTinyViewYaml, "tiny.yaml");
  ASSERT_TRUE(scenario.ok());
  auto sim = Simulation::Create(*scenario);
  ASSERT_TRUE(sim.ok());
  auto pose_model = view_->LoadPoseModel();
  ASSERT_TRUE(pose_model.ok()) << pose_model.status().ToString();
  auto scorer = ViewpointScorer::Create(**sim, *pose_model, 2);
  ASSERT_TRUE(scorer.ok()) << scorer.status().ToString();
  (*scorer)->set_anchor(view_->anchor_offset);  // as posecast viewpoint evaluate
  const int frames = (*sim)->sequences()[0].frame_count;
  const double dt = 1.0 / (*sim)->sequences()[0].fps;
  ASSERT_EQ(dt, 1.0 / fps_);
  LoopOptions o;  // the default limits, no obstacles in the scenario
  auto first = (*sim)->JointsAt(0, 0.0);
  ASSERT_TRUE(first.ok());
  const PersonFrame person0 = PersonFrameOf(*first);
  const SensorState start =
      SensorState::Looking(ViewpointPosition(person0, o.start), person0.aim_point());
  for (uint32_t mode : {POSECAST_VIEWPOINT_CONTINUOUS, POSECAST_VIEWPOINT_DISCRETE}) {
    for (uint32_t predictor : {POSECAST_PREDICT_NONE, POSECAST_PREDICT_CONSTANT_VELOCITY,
                               POSECAST_PREDICT_MOTION_MATCHING}) {
      const std::string what =
          "mode " + std::to_string(mode) + " predictor " + std::to_string(predictor);
      o.predictor = static_cast<PredictorKind>(predictor);
      const ViewpointPolicy policy = mode == POSECAST_VIEWPOINT_DISCRETE
                                         ? ViewpointPolicy::kDiscreteBest
                                         : ViewpointPolicy::kContinuousBest;
      auto loop = RunViewpointLoop(**scorer, *view_, 0, policy, o);
      ASSERT_TRUE(loop.ok()) << loop.status().ToString();
      ASSERT_EQ(static_cast<int>(loop->size()), frames);

      // the host: the loop's start, then each frame render, estimate, suggest
      ASSERT_EQ(api_->set_sequence(sim_, 0), POSECAST_OK);  // a fresh history
      posecast_pose current = Abi(start.pose());
      Pose15 known{};
      bool have_known = false;
      double moved = 0;
      for (int f = 0; f < frames; ++f) {
        const LoopFrame& lf = (*loop)[f];
        EXPECT_NEAR(
            (Eigen::Vector3d(current.centre[0], current.centre[1], current.centre[2]) - lf.sensor)
                .norm(),
            0, kTolerance)
            << what << " frame " << f;
        const bool ok = RenderEstimate(f * dt, &current, &known);
        EXPECT_EQ(!ok, lf.failure) << what << " frame " << f;
        have_known = have_known || ok;
        ASSERT_TRUE(have_known) << "the tiny walk's first frame is seen";
        EXPECT_NEAR(MeanJointError(known, frame_.joints_world_m), lf.error_m, kTolerance)
            << what << " frame " << f;
        posecast_viewpoint_constraints c = Constraints(FromAbi(current));
        c.mode = mode;
        c.predictor = predictor;
        posecast_pose next{};
        next.struct_size = sizeof(next);
        const std::vector<double> flat = Flat(known);
        ASSERT_EQ(api_->suggest_viewpoint(sim_, flat.data(), &c, &next), POSECAST_OK) << Error();
        const double step = std::sqrt(std::pow(next.centre[0] - current.centre[0], 2) +
                                      std::pow(next.centre[1] - current.centre[1], 2) +
                                      std::pow(next.centre[2] - current.centre[2], 2));
        EXPECT_LE(step, o.limits.max_speed_mps * dt + 1e-12) << what << " frame " << f;
        moved += step;
        current = next;
      }
      EXPECT_GT(moved, 0.01) << what << ": the sensor moves";
    }
  }
}

TEST_F(Viewpoint14, OneStepIsTheViewpointApisDecisionWithinTheLimits) {
  const Pose15 known = EstimateOf(5);
  // a sensor off to the side, looking away: far from where it should go and how it should look
  SensorState s0;
  s0.position = Eigen::Vector3d(1.0, -2.5, 1.1);
  s0.yaw_rad = 0.3;
  s0.pitch_rad = -0.1;
  RobotLimits limits;
  limits.max_speed_mps = 0.5;
  limits.max_turn_dps = 45;
  limits.min_distance_m = 1.0;
  limits.min_height_m = 0.5;
  limits.max_height_m = 1.8;
  limits.clearance_m = 0.2;
  const double dt = 1.0 / fps_;
  const std::vector<double> flat = Flat(known);
  for (uint32_t mode : {POSECAST_VIEWPOINT_CONTINUOUS, POSECAST_VIEWPOINT_DISCRETE}) {
    for (uint32_t predictor : {POSECAST_PREDICT_NONE, POSECAST_PREDICT_MOTION_MATCHING}) {
      const std::string what =
          "mode " + std::to_string(mode) + " predictor " + std::to_string(predictor);
      const Pose15 predicted =
          predictor == POSECAST_PREDICT_NONE ? known : view_->PredictByMatching(known);
      const bool discrete = mode == POSECAST_VIEWPOINT_DISCRETE;
      posecast_viewpoint_constraints c = Constraints(s0.pose());
      c.mode = mode;
      c.predictor = predictor;
      c.max_speed_mps = limits.max_speed_mps;
      c.max_turn_dps = limits.max_turn_dps;
      c.min_distance_m = limits.min_distance_m;
      c.min_height_m = limits.min_height_m;
      c.max_height_m = limits.max_height_m;
      c.clearance_m = limits.clearance_m;
      posecast_pose out{};
      out.struct_size = sizeof(out);
      ASSERT_EQ(api_->suggest_viewpoint(sim_, flat.data(), &c, &out), POSECAST_OK) << Error();
      const CameraPose want = Decide(*view_, known, predicted, s0, limits, dt, {}, discrete);
      ExpectPose(out, want, what);
      // a full step at the speed limit, and turns no faster than the turn limit
      const Eigen::Vector3d centre(out.centre[0], out.centre[1], out.centre[2]);
      EXPECT_NEAR((centre - s0.position).norm(), limits.max_speed_mps * dt, 1e-9) << what;
      const Eigen::Vector3d axis(out.R[6], out.R[7], out.R[8]);
      const double turn = limits.max_turn_dps * M_PI / 180 * dt;
      const double yaw = std::atan2(axis.y(), axis.x());
      const double pitch = std::atan2(axis.z(), std::hypot(axis.x(), axis.y()));
      EXPECT_NEAR(std::abs(yaw - s0.yaw_rad), turn, 1e-9) << what << ": it was looking away";
      EXPECT_LE(std::abs(pitch - s0.pitch_rad), turn + 1e-12) << what;

      // the default limits are RobotLimits'
      posecast_viewpoint_constraints d = Constraints(s0.pose());
      d.mode = mode;
      d.predictor = predictor;
      ASSERT_EQ(api_->suggest_viewpoint(sim_, flat.data(), &d, &out), POSECAST_OK) << Error();
      ExpectPose(out, Decide(*view_, known, predicted, s0, RobotLimits{}, dt, {}, discrete), what);

      // a box just ahead of the sensor, across its straight step: the host's obstacle turns
      // the step, as it turns the API's
      const CameraPose straight =
          Decide(*view_, known, predicted, s0, RobotLimits{}, dt, {}, discrete);
      const Obstacle o = BoxAhead(s0.position, straight.centre, RobotLimits{}.clearance_m, 0.2);
      const double box[4] = {o.lo.x(), o.lo.y(), o.hi.x(), o.hi.y()};
      d.obstacles_xy = box;
      d.obstacle_count = 1;
      ASSERT_EQ(api_->suggest_viewpoint(sim_, flat.data(), &d, &out), POSECAST_OK) << Error();
      const CameraPose blocked =
          Decide(*view_, known, predicted, s0, RobotLimits{}, dt, {o}, discrete);
      ExpectPose(out, blocked, what + " with an obstacle");
      EXPECT_GT((blocked.centre - straight.centre).norm(), 1e-3)
          << what << ": the obstacle changes the step";
    }
  }
}

TEST_F(Viewpoint14, TheScenariosOccludersAreObstaclesOnRequest) {
  const Pose15 known = EstimateOf(3);
  const std::vector<double> flat = Flat(known);
  SensorState s0 = SensorState::Looking(Eigen::Vector3d(0.3, -2.4, 1.0), Eigen::Vector3d(0, 0, 1));
  // a crate just ahead of the sensor, across its straight step
  const CameraPose free =
      Decide(*view_, known, known, s0, RobotLimits{}, 1.0 / fps_, {}, /*discrete=*/false);
  const Obstacle ahead = BoxAhead(s0.position, free.centre, RobotLimits{}.clearance_m, 0.3);
  const Eigen::Vector2d at = 0.5 * (ahead.lo + ahead.hi);
  std::string yaml = testing::kTinyViewYaml;
  yaml += "occluders:\n  - {type: box, name: crate, position: [" + std::to_string(at.x()) + ", " +
          std::to_string(at.y()) + ", 0.3], size_m: [0.3, 0.3, 0.6]}\n";
  auto scenario = ParseScenario(yaml, "crate.yaml");
  ASSERT_TRUE(scenario.ok()) << scenario.status().ToString();
  auto sim = Simulation::Create(*scenario);
  ASSERT_TRUE(sim.ok()) << sim.status().ToString();
  const std::vector<Obstacle> crate = ObstaclesOf((*sim)->occluders(0));
  ASSERT_EQ(crate.size(), 1u);
  other_ = Create(yaml);
  ASSERT_NE(other_, nullptr);
  ASSERT_EQ(api_->load_viewmodel(other_, path_->c_str()), POSECAST_OK) << api_->last_error(other_);
  posecast_viewpoint_constraints c = Constraints(s0.pose());
  posecast_pose out{};
  out.struct_size = sizeof(out);
  ASSERT_EQ(api_->suggest_viewpoint(other_, flat.data(), &c, &out), POSECAST_OK);
  ExpectPose(out, free, "without the scenario's obstacles");
  c.scenario_obstacles = 1;
  ASSERT_EQ(api_->suggest_viewpoint(other_, flat.data(), &c, &out), POSECAST_OK);
  const CameraPose around =
      Decide(*view_, known, known, s0, RobotLimits{}, 1.0 / fps_, crate, /*discrete=*/false);
  ExpectPose(out, around, "with them");
  EXPECT_GT((around.centre - free.centre).norm(), 1e-3) << "the crate is in the way";
}

TEST_F(Viewpoint14, ConstantVelocityExtrapolatesTheInstancesEstimates) {
  const Pose15 base = EstimateOf(0);
  const SensorState s0 = SensorState::Looking(Eigen::Vector3d(0, -3, 1), Eigen::Vector3d(0, 0, 1));
  const double h = view_->horizon_s, dt = 1.0 / fps_;
  auto moved = [&](const Eigen::Vector3d& by) {
    Pose15 p = base;
    for (auto& j : p) j += by;
    return p;
  };
  auto suggest = [&](double t, const Pose15& estimate, uint32_t predictor) {
    EXPECT_EQ(api_->set_time(sim_, t), POSECAST_OK);
    posecast_viewpoint_constraints c = Constraints(s0.pose());
    c.predictor = predictor;
    posecast_pose out{};
    out.struct_size = sizeof(out);
    EXPECT_EQ(api_->suggest_viewpoint(sim_, Flat(estimate).data(), &c, &out), POSECAST_OK)
        << Error();
    return out;
  };
  auto decide = [&](const Pose15& known, const Pose15& predicted) {
    return Decide(*view_, known, predicted, s0, RobotLimits{}, dt, {}, false);
  };
  // two estimates at 1.2 m/s along x, then five at 1 m/s along -y: the fit sees the last five
  const Eigen::Vector3d v1(1.2, 0, 0), v2(0, -1.0, 0);
  Eigen::Vector3d at = Eigen::Vector3d::Zero();
  ASSERT_EQ(api_->set_sequence(sim_, 0), POSECAST_OK);
  for (int k = 0; k < 7; ++k) {
    if (k > 0) at += (k < 2 ? v1 : v2) * dt;
    suggest(k * dt, moved(at), POSECAST_PREDICT_CONSTANT_VELOCITY);
  }
  const Pose15 last = moved(at);
  const Pose15 ahead = moved(at + v2 * h);
  // the same estimate again later (a failed frame): not recorded, the same forecast
  ExpectPose(suggest(7 * dt, last, POSECAST_PREDICT_CONSTANT_VELOCITY), decide(last, ahead),
             "a repeated estimate");
  ExpectPose(suggest(8 * dt, last, POSECAST_PREDICT_CONSTANT_VELOCITY), decide(last, ahead),
             "the forecast of the last five");
  // the forecast differs from no forecast: the test can fail
  EXPECT_GT((decide(last, ahead).centre - decide(last, last).centre).norm() +
                (decide(last, ahead).R - decide(last, last).R).norm(),
            1e-6);
  // set_sequence and a time before the last record start afresh: one estimate, no velocity
  ASSERT_EQ(api_->set_sequence(sim_, 0), POSECAST_OK);
  ExpectPose(suggest(9 * dt, last, POSECAST_PREDICT_CONSTANT_VELOCITY), decide(last, last),
             "after set_sequence");
  suggest(10 * dt, moved(at + v2 * dt), POSECAST_PREDICT_CONSTANT_VELOCITY);
  ExpectPose(suggest(2 * dt, last, POSECAST_PREDICT_CONSTANT_VELOCITY), decide(last, last),
             "back in time");
  // load_viewmodel clears it too
  suggest(3 * dt, moved(at + v2 * dt), POSECAST_PREDICT_CONSTANT_VELOCITY);
  ASSERT_EQ(api_->load_viewmodel(sim_, path_->c_str()), POSECAST_OK);
  ExpectPose(suggest(4 * dt, last, POSECAST_PREDICT_CONSTANT_VELOCITY), decide(last, last),
             "after load_viewmodel");
}

}  // namespace
}  // namespace posecast::testing
