// Candidates, mappings, the motion model and the viewpoint model file, on known answers.
#include "posecast/viewpoint/viewpoints.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include "posecast/core/byte_io.h"
#include "posecast/core/hash.h"
#include "posecast/core/rng.h"
#include "posecast/renderer/sensor_preset.h"
#include "posecast/viewpoint/motion.h"
#include "posecast/viewpoint/view_model.h"

namespace posecast {
namespace {

// a standing person at `at` facing world yaw `facing` (radians): 1.75 m tall, arms down
Pose15 Standing(const Eigen::Vector3d& at, double facing) {
  // person frame: x forward, y left, z up
  const double p[kJointCount][3] = {
      {0, 0, 1.65},    {0, 0, 1.50},       {0, -0.20, 1.45},  {0, 0.20, 1.45}, {0, -0.25, 1.15},
      {0, 0.25, 1.15}, {0.05, -0.27, 0.9}, {0.05, 0.27, 0.9}, {0, 0, 1.0},     {0, -0.1, 0.95},
      {0, 0.1, 0.95},  {0.02, -0.1, 0.5},  {0.02, 0.1, 0.5},  {0, -0.1, 0.08}, {0, 0.1, 0.08}};
  PersonFrame f;
  f.origin = at;
  f.facing_rad = facing;
  Pose15 out;
  for (int j = 0; j < kJointCount; ++j)
    out[j] = f.ToWorld(Eigen::Vector3d(p[j][0], p[j][1], p[j][2]));
  return out;
}

TEST(ViewpointsTest, PersonFrameRecoversPositionAndFacing) {
  for (double facing : {0.0, 0.7, -2.5, 3.0}) {
    const Pose15 p = Standing(Eigen::Vector3d(1.5, -0.5, 0), facing);
    const PersonFrame f = PersonFrameOf(p);
    EXPECT_NEAR(f.origin.x(), 1.5, 1e-9);
    EXPECT_NEAR(f.origin.y(), -0.5, 1e-9);
    EXPECT_NEAR(f.origin.z(), 0, 1e-12);
    EXPECT_NEAR(std::remainder(f.facing_rad - facing, 2 * M_PI), 0, 1e-9) << facing;
    EXPECT_GT(f.aim_height_m, 0.7);
    EXPECT_LT(f.aim_height_m, 1.0);
    // the descriptor does not depend on where the person stands or faces
    const Eigen::VectorXd d = PoseDescriptor(p, f);
    const Pose15 q = Standing(Eigen::Vector3d::Zero(), 0);
    EXPECT_LT((d - PoseDescriptor(q, PersonFrameOf(q))).norm(), 1e-9);
  }
}

TEST(ViewpointsTest, CandidatesAimAtTheBodyAndKeepItInView) {
  auto preset = LoadSensorPreset("sr4000");
  ASSERT_TRUE(preset.ok()) << preset.status().ToString();
  const CameraIntrinsics& k = preset->intrinsics;
  const ViewpointGrid grid;  // the default 24 x {3, 3.75} x {1, 1.6}
  ASSERT_TRUE(grid.Validate().ok());
  const Pose15 person = Standing(Eigen::Vector3d(0.4, 2.0, 0), 1.1);
  const PersonFrame f = PersonFrameOf(person);
  for (int i = 0; i < grid.size(); ++i) {
    const Viewpoint v = grid.candidate(i);
    const Camera cam{k, ViewpointPose(f, v)};
    // the aim point projects to the image centre
    Eigen::Vector2d uv;
    double z = 0;
    ASSERT_TRUE(cam.ProjectWorld(f.aim_point(), &uv, &z));
    EXPECT_NEAR(uv.x(), k.cx, 1e-6);
    EXPECT_NEAR(uv.y(), k.cy, 1e-6);
    // the sensor is where the viewpoint says, and every joint is in the image
    const Viewpoint back = ViewpointOf(f, cam.pose.centre);
    EXPECT_NEAR(WrapDegrees(back.azimuth_deg - v.azimuth_deg), 0, 1e-9);
    EXPECT_NEAR(back.distance_m, v.distance_m, 1e-9);
    EXPECT_NEAR(back.height_m, v.height_m, 1e-12);
    for (const Eigen::Vector3d& j : person) {
      ASSERT_TRUE(cam.ProjectWorld(j, &uv, &z)) << "candidate " << i;
      EXPECT_GE(uv.x(), 0) << "candidate " << i;
      EXPECT_LE(uv.x(), k.width - 1) << "candidate " << i;
      EXPECT_GE(uv.y(), 0) << "candidate " << i;
      EXPECT_LE(uv.y(), k.height - 1) << "candidate " << i;
    }
  }
  // azimuth 90 is at the person's left
  const Eigen::Vector3d left = ViewpointPosition(f, {90, 3, 1}) - f.origin;
  EXPECT_GT(left.dot(f.ToWorld(Eigen::Vector3d(0, 1, 0)) - f.origin), 2.9);
}

TEST(ViewpointsTest, GridParsesWritesAndRejectsBadText) {
  auto g = ViewpointGrid::Parse("12x2.5,3.5x1");
  ASSERT_TRUE(g.ok()) << g.status().ToString();
  EXPECT_EQ(g->size(), 24);
  EXPECT_EQ(g->ToString(), "12x2.5,3.5x1");
  EXPECT_DOUBLE_EQ(g->candidate(13).azimuth_deg, 30);
  EXPECT_DOUBLE_EQ(g->candidate(13).distance_m, 3.5);
  for (const char* bad : {"", "12", "12x3", "x3x1", "0x3x1", "12x3,2x1", "12x-1x1", "12x3xa",
                          "12x3x1x2", "1.5x3x1"}) {
    auto p = ViewpointGrid::Parse(bad);
    EXPECT_FALSE(p.ok()) << bad;
    if (!p.ok()) {
      EXPECT_NE(p.status().message().find("viewpoint grid"), std::string::npos) << bad;
    }
  }
}

TEST(ViewpointsTest, ContinuousMappingReproducesTheGridAtGridPoints) {
  ViewpointGrid g;
  g.azimuths = 12;
  g.distances_m = {2.5, 3.0, 4.0};
  g.heights_m = {0.8, 1.5};
  Rng rng(3);
  Eigen::VectorXd row(g.size());
  for (int i = 0; i < g.size(); ++i) row[i] = rng.Uniform(0.05, 0.4);
  for (int i = 0; i < g.size(); ++i)
    EXPECT_NEAR(InterpolateError(g, row, g.candidate(i)), row[i], 1e-12) << i;
  // between grid points it stays between nearby values and is continuous in azimuth
  const Viewpoint mid{7.5, 2.75, 1.15};
  const double e = InterpolateError(g, row, mid);
  EXPECT_TRUE(std::isfinite(e));
  EXPECT_NEAR(InterpolateError(g, row, {7.5 + 1e-7, 2.75, 1.15}), e, 1e-6);
  EXPECT_NEAR(InterpolateError(g, row, {359.9999999, 3.0, 0.8}), row[g.index(0, 1, 0)], 1e-6);
  // a NaN candidate is never chosen and does not poison its neighbours' values
  row[g.index(3, 1, 0)] = std::nan("");
  EXPECT_NEAR(InterpolateError(g, row, g.candidate(g.index(4, 1, 0))), row[g.index(4, 1, 0)],
              1e-12);
  EXPECT_TRUE(std::isfinite(InterpolateError(g, row, {40, 3.0, 0.8})));
}

TEST(ViewpointsTest, SelectorsPickTheKnownBestOfASyntheticErrorTable) {
  ViewpointGrid g;
  g.azimuths = 24;
  g.distances_m = {3.0, 3.5, 4.0};
  g.heights_m = {1.0};
  // error smallest at azimuth 100 degrees, 3.4 m: a smooth bowl
  auto truth = [](const Viewpoint& v) {
    const double da = WrapDegrees(v.azimuth_deg - 100) * M_PI / 180;
    return 0.1 + 0.1 * (1 - std::cos(da)) + 0.05 * std::pow(v.distance_m - 3.4, 2);
  };
  Eigen::VectorXd row(g.size());
  for (int i = 0; i < g.size(); ++i) row[i] = truth(g.candidate(i));
  // discrete: the grid point nearest the bowl's bottom (105 degrees at 3.5 m)
  const int best = BestCandidate(g, row);
  EXPECT_DOUBLE_EQ(g.candidate(best).azimuth_deg, 105);
  EXPECT_DOUBLE_EQ(g.candidate(best).distance_m, 3.5);
  // with it forbidden, the next best
  const int second =
      BestCandidate(g, row, [](const Viewpoint& v) { return std::fabs(v.azimuth_deg - 105) > 1; });
  EXPECT_DOUBLE_EQ(g.candidate(second).azimuth_deg, 90);
  EXPECT_EQ(BestCandidate(g, row, [](const Viewpoint&) { return false; }), -1);
  // continuous: between the azimuths, close to the true bottom (linear in distance, so at the
  // nearest grid distance)
  ViewMappingOptions m;
  Viewpoint c;
  ASSERT_TRUE(BestContinuous(g, m, row, {}, &c));
  EXPECT_NEAR(c.azimuth_deg, 100, 2.0);
  EXPECT_NEAR(c.distance_m, 3.5, 1e-9);
  EXPECT_LT(truth(c), truth(g.candidate(best)));

  // the mappings through a model: three training poses, the query nearest the second
  ViewModel vm;
  vm.grid = g;
  vm.mapping.discrete_k = 1;
  vm.mapping.continuous_k = 1;
  vm.actions = {"a"};
  vm.descriptors = Eigen::MatrixXd::Zero(3, 45);
  vm.successors = Eigen::MatrixXd::Zero(3, 45);
  vm.errors = Eigen::MatrixXf::Constant(3, g.size(), 0.5f);
  for (int r = 0; r < 3; ++r) {
    vm.descriptors(r, 0) = r;
    vm.errors(r, g.index(6 * r, 0, 0)) = 0.1f;  // pose r sees best from 90 r degrees, 3 m
  }
  vm.action = {0, 0, 0};
  vm.pose_model_bytes = "x";
  ASSERT_TRUE(vm.Validate().ok()) << vm.Validate().ToString();
  Eigen::VectorXd q = Eigen::VectorXd::Zero(45);
  q[0] = 1.2;
  EXPECT_DOUBLE_EQ(g.candidate(BestCandidate(g, vm.DiscreteErrors(q))).azimuth_deg, 90);
  ASSERT_TRUE(BestContinuous(g, vm.mapping, vm.ContinuousErrors(q), {}, &c));
  EXPECT_NEAR(c.azimuth_deg, 90, 1e-9);
}

TEST(ViewpointsTest, MappingTuningLearnsAPoseDependentBestAndIgnoresNoise) {
  ViewModel vm;
  vm.grid.azimuths = 4;
  vm.grid.distances_m = {3};
  vm.grid.heights_m = {1};
  vm.actions = {"a"};
  vm.pose_model_bytes = "x";
  // four sequences of ten poses: crouching poses (descriptor 0 near 0) see best from the front,
  // upright ones (near 1) from the side; every row also carries noise
  const int n = 40;
  vm.descriptors = Eigen::MatrixXd::Zero(n, 45);
  vm.successors = Eigen::MatrixXd::Zero(n, 45);
  vm.errors.resize(n, 4);
  vm.action.assign(n, 0);
  std::vector<int> group(n);
  Rng rng(5);
  for (int i = 0; i < n; ++i) {
    const bool upright = i % 2 == 1;
    group[i] = i / 10;
    vm.descriptors(i, 0) = (upright ? 1.0 : 0.0) + rng.Uniform(-0.05, 0.05);
    for (int c = 0; c < 4; ++c) vm.errors(i, c) = static_cast<float>(0.2 + rng.Uniform(0, 0.02));
    vm.errors(i, upright ? 1 : 0) = 0.1f;
  }
  auto v = TuneViewMapping(&vm, group);
  ASSERT_TRUE(v.ok()) << v.status().ToString();
  EXPECT_NEAR(v->mapping_m, 0.1, 1e-6);  // always the pose's own best
  EXPECT_NEAR(v->oracle_m, 0.1, 1e-6);
  EXPECT_GT(v->best_fixed_m, 0.14);
  EXPECT_LT(v->shrinkage, 1);
  EXPECT_EQ(vm.mapping.discrete_k, v->k);
  // the same table with the pose dependence gone: nothing to learn from the pose, so the
  // tuning shrinks to the mean row (candidate 2 is best everywhere, by a little)
  for (int i = 0; i < n; ++i) {
    for (int c = 0; c < 4; ++c)
      vm.errors(i, c) = static_cast<float>(0.2 + rng.Uniform(0, 0.05) - (c == 2 ? 0.01 : 0));
  }
  auto w = TuneViewMapping(&vm, group);
  ASSERT_TRUE(w.ok());
  EXPECT_LE(w->mapping_m, w->front_m);
  EXPECT_GE(w->shrinkage, 0.5);
  EXPECT_FALSE(TuneViewMapping(&vm, std::vector<int>(n, 0)).ok());  // one group only
}

TEST(ViewpointsTest, MotionModelNeverExceedsItsLimits) {
  RobotLimits lim;
  lim.max_speed_mps = 0.8;
  lim.max_turn_dps = 60;
  lim.min_distance_m = 1.2;
  lim.min_height_m = 0.5;
  lim.max_height_m = 1.8;
  lim.clearance_m = 0.2;
  const std::vector<Obstacle> obstacles = {{{1.0, 1.0}, {1.6, 1.4}}, {{-2.5, -0.5}, {-2.0, 0.5}}};
  Rng rng(11);
  const double dt = 0.04;
  Eigen::Vector3d person(0, 0, 0);
  SensorState s = SensorState::Looking(Eigen::Vector3d(0, -3, 1), Eigen::Vector3d(0, 0, 1));
  ASSERT_TRUE(PositionAllowed(s.position, person, lim, obstacles));
  Eigen::Vector3d target = s.position;
  for (int step = 0; step < 20000; ++step) {
    if (step % 50 == 0)
      target = Eigen::Vector3d(rng.Uniform(-4, 4), rng.Uniform(-4, 4), rng.Uniform(0, 2.5));
    // the person walks slower than the robot, and never so near an obstacle that the robot
    // could be pinned between the two
    person += Eigen::Vector3d(rng.Uniform(-1, 1), rng.Uniform(-1, 1), 0) * 0.3 * dt;
    person = person.cwiseMax(Eigen::Vector3d(-0.5, -0.5, 0)).cwiseMin(Eigen::Vector3d(0.5, 0.5, 0));
    const Eigen::Vector3d aim = person + Eigen::Vector3d(0, 0, 1);
    const SensorState n = StepSensor(s, target, aim, person, dt, lim, obstacles);
    ASSERT_LE((n.position - s.position).norm(), lim.max_speed_mps * dt + 1e-9) << step;
    ASSERT_LE(std::fabs(std::remainder(n.yaw_rad - s.yaw_rad, 2 * M_PI)),
              lim.max_turn_dps * M_PI / 180 * dt + 1e-9)
        << step;
    ASSERT_LE(std::fabs(n.pitch_rad - s.pitch_rad), lim.max_turn_dps * M_PI / 180 * dt + 1e-9);
    ASSERT_GE(n.position.z(), lim.min_height_m - 1e-9);
    ASSERT_LE(n.position.z(), lim.max_height_m + 1e-9);
    ASSERT_TRUE(PositionAllowed(n.position, person, lim, obstacles))
        << step << ": " << n.position.transpose() << " person " << person.transpose() << " was "
        << s.position.transpose();
    s = n;
  }
  // a target on the same circle around the person: the robot circles at full speed, keeping
  // its distance, and gets there
  SensorState a = SensorState::Looking(Eigen::Vector3d(0, -3, 1), Eigen::Vector3d(0, 0, 1));
  const Eigen::Vector3d goal(3, 0, 1);
  int steps = 0;
  while ((a.position - goal).norm() > 1e-9 && steps < 100) {
    const SensorState b =
        StepSensor(a, goal, Eigen::Vector3d(0, 0, 1), Eigen::Vector3d::Zero(), 0.5, lim, {});
    const double step = (b.position - a.position).norm();
    EXPECT_LE(step, 0.4 + 1e-9);
    if ((b.position - goal).norm() > 1e-9) {
      EXPECT_NEAR(step, 0.4, 1e-6);
    }
    EXPECT_NEAR(b.position.head<2>().norm(), 3, 1e-6) << steps << ": " << b.position.transpose();
    a = b;
    ++steps;
  }
  // a quarter circle of 3 m is 4.71 m: 12 steps of 0.4 m
  EXPECT_EQ(steps, 12);
  RobotLimits still;
  still.max_speed_mps = 0;
  EXPECT_FALSE(still.Validate().ok());
}

TEST(ViewpointsTest, ViewModelFileRoundTripsAndRejectsDamage) {
  ViewModel vm;
  vm.grid.azimuths = 4;
  vm.grid.distances_m = {3};
  vm.grid.heights_m = {1};
  vm.actions = {"walk", "jump"};
  vm.estimator = "vish:knn";
  vm.pose_model_bytes = "model bytes";
  vm.descriptors = Eigen::MatrixXd::Random(2, 45);
  vm.successors = Eigen::MatrixXd::Random(2, 45);
  vm.errors = Eigen::MatrixXf::Constant(2, 4, 0.25f);
  vm.errors(1, 2) = std::nanf("");
  vm.action = {1, 0};
  auto bytes = SerializeViewModel(vm);
  ASSERT_TRUE(bytes.ok()) << bytes.status().ToString();
  auto back = ParseViewModel(*bytes, "v.pvm");
  ASSERT_TRUE(back.ok()) << back.status().ToString();
  EXPECT_EQ(back->descriptors, vm.descriptors);
  EXPECT_EQ(back->successors, vm.successors);
  EXPECT_TRUE(std::isnan(back->errors(1, 2)));
  EXPECT_EQ(back->errors(0, 0), 0.25f);
  EXPECT_EQ(back->action, vm.action);
  EXPECT_EQ(back->actions, vm.actions);
  EXPECT_EQ(back->grid.ToString(), "4x3x1");
  EXPECT_EQ(*SerializeViewModel(*back), *bytes);
  // every truncation, a flipped byte, a bad magic
  for (size_t n = 0; n < bytes->size(); n += 7) {
    auto cut = ParseViewModel(bytes->substr(0, n), "v.pvm");
    ASSERT_FALSE(cut.ok()) << n;
    EXPECT_EQ(cut.status().message().rfind("v.pvm", 0), 0u) << cut.status().ToString();
  }
  std::string flipped = *bytes;
  flipped[flipped.size() / 2] ^= 0x40;
  EXPECT_NE(ParseViewModel(flipped, "v.pvm").status().message().find("checksum"),
            std::string::npos);
  std::string magic = *bytes;
  magic[0] = 'X';
  EXPECT_NE(ParseViewModel(magic, "v.pvm").status().message().find("magic"), std::string::npos);
  // payloads with a valid checksum and a bad field: the azimuth count (first payload field),
  // the continuous sampling's azimuth step, a grid whose candidate count overflows an int
  auto resealed = [](std::string b) {
    const std::string payload = b.substr(28);
    ByteWriter w;
    w.U64(payload.size());
    w.U32(Crc32(payload.data(), payload.size()));
    b.replace(16, 12, w.bytes());
    return b;
  };
  for (uint32_t azimuths : {0u, 5000u, 0x7fffffffu}) {
    std::string b = *bytes;
    ByteWriter w;
    w.U32(azimuths);
    b.replace(28, 4, w.bytes());
    auto bad = ParseViewModel(resealed(b), "v.pvm");
    ASSERT_FALSE(bad.ok()) << azimuths;
    EXPECT_NE(bad.status().message().find("azimuth count"), std::string::npos)
        << bad.status().ToString();
  }
  ViewpointGrid huge;
  huge.azimuths = 2048;
  huge.distances_m.resize(2048);
  huge.heights_m.resize(1024);
  for (size_t i = 0; i < huge.distances_m.size(); ++i) huge.distances_m[i] = 1 + 0.001 * i;
  for (size_t i = 0; i < huge.heights_m.size(); ++i) huge.heights_m[i] = 0.5 + 0.001 * i;
  EXPECT_FALSE(huge.Validate().ok());  // 2^32 candidates, not 0
  ViewModel fine = vm;
  fine.mapping.azimuth_step_deg = 1e-5;
  EXPECT_NE(fine.Validate().message().find("azimuth step"), std::string::npos);
  // a model whose table does not match its grid is refused before writing
  vm.errors.resize(2, 3);
  EXPECT_FALSE(SerializeViewModel(vm).ok());
  EXPECT_FALSE(LoadViewModel("/nonexistent/v.pvm").ok());
}

}  // namespace
}  // namespace posecast
