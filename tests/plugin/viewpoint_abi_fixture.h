// The fixture of the ABI 1.4 tests (viewpoint_abi_test.cpp, viewpoint_abi_errors_test.cpp): the
// plug-in loaded with an instance of the tiny walk and its viewpoint model, trained once per
// process, and the viewpoint API's own decision to compare suggest_viewpoint() with.
#pragma once

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstring>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "posecast/plugin/loader.h"
#include "posecast/plugin/posecast_plugin.h"
#include "tiny_view_model.h"

namespace posecast::testing {

inline constexpr double kTolerance = 1e-9;

inline posecast_pose Abi(const CameraPose& pose) {
  posecast_pose p{};
  p.struct_size = sizeof(p);
  for (int r = 0; r < 3; ++r) {
    p.centre[r] = pose.centre[r];
    for (int c = 0; c < 3; ++c) p.R[3 * r + c] = pose.R(r, c);
  }
  return p;
}

inline CameraPose FromAbi(const posecast_pose& p) {
  CameraPose pose;
  for (int r = 0; r < 3; ++r) {
    pose.centre[r] = p.centre[r];
    for (int c = 0; c < 3; ++c) pose.R(r, c) = p.R[3 * r + c];
  }
  return pose;
}

inline void ExpectPose(const posecast_pose& got, const CameraPose& want, const std::string& what) {
  for (int r = 0; r < 3; ++r) {
    EXPECT_NEAR(got.centre[r], want.centre[r], kTolerance) << what;
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(got.R[3 * r + c], want.R(r, c), kTolerance) << what;
  }
}

inline double MeanJointError(const Pose15& a, const double* truth) {
  double s = 0;
  for (int j = 0; j < kJointCount; ++j)
    s += (a[j] - Eigen::Vector3d(truth[3 * j], truth[3 * j + 1], truth[3 * j + 2])).norm();
  return s / kJointCount;
}

inline std::vector<double> Flat(const Pose15& p) {
  std::vector<double> v(3 * kJointCount);
  for (int j = 0; j < kJointCount; ++j)
    for (int a = 0; a < 3; ++a) v[3 * j + a] = p[j][a];
  return v;
}

// the decision RunViewpointLoop makes for its discrete-best and continuous-best policies, from
// the public viewpoint API
inline CameraPose Decide(const ViewModel& vm, const Pose15& known, const Pose15& predicted,
                         const SensorState& s, const RobotLimits& limits, double dt,
                         const std::vector<Obstacle>& obstacles, bool discrete,
                         double travel_cost = LoopOptions{}.travel_cost) {
  const PersonFrame next = PersonFrameOf(predicted), here = PersonFrameOf(known);
  auto allowed = [&](const Viewpoint& v) {
    return PositionAllowed(ViewpointPosition(next, v), next.origin, limits, obstacles);
  };
  auto travel = [&](const Viewpoint& v) {
    return travel_cost * (ViewpointPosition(next, v) - s.position).norm();
  };
  Eigen::Vector3d target = s.position;
  if (discrete) {
    const int c =
        BestCandidate(vm.grid, vm.DiscreteErrors(PoseDescriptor(predicted, next)), allowed, travel);
    if (c >= 0) target = ViewpointPosition(next, vm.grid.candidate(c));
  } else {
    Viewpoint best;
    if (BestContinuous(vm.grid, vm.mapping, vm.ContinuousErrors(PoseDescriptor(predicted, next)),
                       allowed, &best, travel))
      target = ViewpointPosition(next, best);
  }
  return StepSensor(s, target, next.aim_point(), here.origin, dt, limits, obstacles).pose();
}

// a `size` square box whose clearance zone begins 5 mm ahead of `from` on its way to `to`, along
// the way's main axis, centred on `from` across it: `from` is free, the straight step is not
inline Obstacle BoxAhead(const Eigen::Vector3d& from, const Eigen::Vector3d& to, double clearance,
                         double size) {
  const Eigen::Vector3d dir = to - from;
  const int a = std::abs(dir.x()) >= std::abs(dir.y()) ? 0 : 1, b = 1 - a;
  const double sign = dir[a] > 0 ? 1 : -1;
  const double near = from[a] + sign * (0.005 + clearance), far = near + sign * size;
  Obstacle o;
  o.lo[a] = std::min(near, far);
  o.hi[a] = std::max(near, far);
  o.lo[b] = from[b] - size / 2;
  o.hi[b] = from[b] + size / 2;
  return o;
}

inline std::string ReadBytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

inline void WriteBytes(const std::string& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary);
  out << bytes;
}

class Viewpoint14 : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    // one file per process: ctest runs each test of the suite as its own process, in parallel
    path_ = new std::string(::testing::TempDir() + "/viewpoint_abi_test_" +
                            std::to_string(::getpid()) + ".pvm");
    auto trained = testing::TrainTinyViewModel(testing::kTinyViewYaml, *path_);
    ASSERT_TRUE(trained.ok()) << trained.status().ToString();
    auto view = LoadViewModel(*path_);
    ASSERT_TRUE(view.ok()) << view.status().ToString();
    view_ = new ViewModel(std::move(view).value());
  }
  static void TearDownTestSuite() {
    if (path_) std::remove(path_->c_str());
    delete path_;
    delete view_;
    path_ = nullptr;
    view_ = nullptr;
  }

  void SetUp() override {
    ASSERT_NE(view_, nullptr);
    char message[4096];
    ASSERT_EQ(posecast_plugin_load(POSECAST_PLUGIN_FILE, nullptr, POSECAST_PLUGIN_ABI_VERSION,
                                   &loaded_, message, sizeof(message)),
              POSECAST_OK)
        << message;
    api_ = loaded_.api;
    ASSERT_TRUE(POSECAST_HAS_FIELD(api_, posecast_plugin, suggest_viewpoint));
    sim_ = Create(testing::kTinyViewYaml);
    ASSERT_NE(sim_, nullptr);
    ASSERT_EQ(api_->load_viewmodel(sim_, path_->c_str()), POSECAST_OK) << Error();
    EXPECT_EQ(Error(), "");
  }
  void TearDown() override {
    if (api_) {
      api_->destroy(sim_);
      api_->destroy(other_);
    }
    posecast_plugin_unload(&loaded_);
  }

  posecast_instance* Create(const std::string& yaml) {
    char message[4096];
    posecast_kv config[] = {{"scenario_yaml", yaml.c_str()}, {"threads", "2"}};
    posecast_instance* sim = nullptr;
    EXPECT_EQ(api_->create(config, 2, &sim, message, sizeof(message)), POSECAST_OK) << message;
    posecast_instance_info info{};
    info.struct_size = sizeof(info);
    if (sim) {
      EXPECT_EQ(api_->get_info(sim, &info), POSECAST_OK);
    }
    pixels_ = static_cast<size_t>(info.width) * info.height;
    fps_ = info.fps;
    depth_.assign(pixels_, 0.f);
    valid_.assign(pixels_, 0);
    labels_.assign(pixels_, 0);
    return sim;
  }

  // renders at time `t` (noise stream round(t fps)) from `pose` (NULL = the trajectory) and
  // estimates when the view shows 200 body pixels; false = a failure (*known untouched)
  bool RenderEstimate(double t, const posecast_pose* pose, Pose15* known) {
    std::memset(&frame_, 0, sizeof(frame_));
    frame_.struct_size = sizeof(frame_);
    frame_.pixel_capacity = pixels_;
    frame_.depth_m = depth_.data();
    frame_.valid = valid_.data();
    frame_.body_part = labels_.data();
    EXPECT_EQ(api_->set_time(sim_, t), POSECAST_OK) << Error();
    EXPECT_EQ(api_->set_sensor_pose(sim_, pose), POSECAST_OK) << Error();
    EXPECT_EQ(api_->render(sim_, &frame_), POSECAST_OK) << Error();
    int body = 0;
    for (size_t i = 0; i < pixels_; ++i) body += valid_[i] && labels_[i] != 0;
    double joints[3 * POSECAST_JOINT_COUNT];
    if (body < 200 || api_->estimate(sim_, depth_.data(), pixels_, nullptr, joints) != POSECAST_OK)
      return false;
    for (int j = 0; j < kJointCount; ++j)
      (*known)[j] = Eigen::Vector3d(joints[3 * j], joints[3 * j + 1], joints[3 * j + 2]);
    return true;
  }

  posecast_viewpoint_constraints Constraints(const CameraPose& current) const {
    posecast_viewpoint_constraints c;
    std::memset(&c, 0, sizeof(c));
    c.struct_size = sizeof(c);
    c.current = Abi(current);
    c.dt_s = 1.0 / fps_;
    return c;
  }

  // the estimate of frame `f` seen from the scenario's sensor
  Pose15 EstimateOf(int f) {
    Pose15 known{};
    EXPECT_TRUE(RenderEstimate(f / fps_, nullptr, &known)) << "frame " << f;
    return known;
  }

  std::string Error() const { return api_->last_error(sim_); }

  static inline std::string* path_ = nullptr;
  static inline ViewModel* view_ = nullptr;
  posecast_loaded_plugin loaded_{};
  const posecast_plugin* api_ = nullptr;
  posecast_instance* sim_ = nullptr;
  posecast_instance* other_ = nullptr;
  size_t pixels_ = 0;
  double fps_ = 0;
  std::vector<float> depth_;
  std::vector<uint8_t> valid_, labels_;
  posecast_frame frame_;
};

}  // namespace posecast::testing
