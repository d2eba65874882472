// ABI 1.4's entry points fed bad arguments and files: every case fails with its status and a
// message and writes nothing; load_viewmodel() estimates with the embedded pose model and keeps
// nothing after a failure; a 1.3-sized table hides the new fields and a 1.3 host still works.
#include <gtest/gtest.h>

#include <dlfcn.h>

#include <cmath>
#include <cstddef>
#include <cstring>
#include <string>
#include <vector>

#include "viewpoint_abi_fixture.h"

namespace posecast::testing {
namespace {

// 1.3's table is a prefix of 1.4's, and the structs a 1.3 host passes keep their layout
static_assert(offsetof(posecast_plugin, load_viewmodel) ==
                  offsetof(posecast_plugin, last_action_votes) + sizeof(void*),
              "load_viewmodel must follow last_action_votes");
static_assert(offsetof(posecast_plugin, suggest_viewpoint) ==
                  offsetof(posecast_plugin, load_viewmodel) + sizeof(void*),
              "suggest_viewpoint must follow load_viewmodel");
static_assert(sizeof(posecast_pose) == 104, "posecast_pose is ABI 1.0's");

TEST_F(Viewpoint14, BadArgumentsFailWithMessagesAndWriteNothing) {
  const Pose15 known = EstimateOf(2);
  std::vector<double> flat = Flat(known);
  const SensorState s0 = SensorState::Looking(Eigen::Vector3d(0, -3, 1), Eigen::Vector3d(0, 0, 1));
  posecast_pose out;
  auto reset = [&] {
    std::memset(&out, 0, sizeof(out));
    out.struct_size = sizeof(out);
    for (double& v : out.R) v = -7;
    for (double& v : out.centre) v = -7;
  };
  auto untouched = [&] {
    for (double v : out.R)
      if (v != -7) return false;
    for (double v : out.centre)
      if (v != -7) return false;
    return true;
  };
  // each case: the status, a piece of the message, and nothing written
  auto expect = [&](const posecast_viewpoint_constraints* c, const double* estimate,
                    posecast_pose* to, posecast_status code, const std::string& message) {
    const posecast_status s = api_->suggest_viewpoint(sim_, estimate, c, to);
    EXPECT_EQ(s, code) << message << ": " << Error();
    EXPECT_NE(Error().find("suggest_viewpoint: "), std::string::npos) << Error();
    EXPECT_NE(Error().find(message), std::string::npos) << Error();
    EXPECT_TRUE(untouched()) << message;
  };
  const posecast_viewpoint_constraints good = Constraints(s0.pose());
  posecast_viewpoint_constraints c = good;
  reset();
  EXPECT_EQ(api_->suggest_viewpoint(nullptr, flat.data(), &c, &out),
            POSECAST_ERROR_INVALID_ARGUMENT);
  EXPECT_TRUE(untouched());
  expect(&c, nullptr, &out, POSECAST_ERROR_INVALID_ARGUMENT, "'estimate_world_m' is NULL");
  expect(nullptr, flat.data(), &out, POSECAST_ERROR_INVALID_ARGUMENT, "'constraints' is NULL");
  EXPECT_EQ(api_->suggest_viewpoint(sim_, flat.data(), &c, nullptr),
            POSECAST_ERROR_INVALID_ARGUMENT);
  EXPECT_NE(Error().find("'pose_out' is NULL"), std::string::npos) << Error();
  // sizes: the constraints of no earlier ABI, a short pose inside, a short pose_out
  c.struct_size = static_cast<uint32_t>(offsetof(posecast_viewpoint_constraints, obstacle_count));
  expect(&c, flat.data(), &out, POSECAST_ERROR_INVALID_ARGUMENT,
         "'posecast_viewpoint_constraints' struct_size is " + std::to_string(c.struct_size) +
             ", expected at least " + std::to_string(sizeof(c)) + " (ABI 1.4)");
  c = good;
  c.current.struct_size = 12;
  expect(&c, flat.data(), &out, POSECAST_ERROR_INVALID_ARGUMENT, "constraints->current: ");
  c = good;
  out.struct_size = 8;
  expect(&c, flat.data(), &out, POSECAST_ERROR_INVALID_ARGUMENT, "pose_out: ");
  reset();
  // the estimate
  for (double bad : {std::nan(""), HUGE_VAL, -HUGE_VAL}) {
    flat[22] = bad;
    expect(&c, flat.data(), &out, POSECAST_ERROR_INVALID_ARGUMENT,
           "estimate_world_m[22] (joint 'left_wrist', y) is not finite");
  }
  flat = Flat(known);
  // the current pose: not orthonormal, a reflection, not finite
  c.current.R[0] = 2;
  expect(&c, flat.data(), &out, POSECAST_ERROR_INVALID_ARGUMENT, "orthonormal");
  c = good;
  for (int k = 0; k < 3; ++k) c.current.R[k] = -c.current.R[k];
  expect(&c, flat.data(), &out, POSECAST_ERROR_INVALID_ARGUMENT, "reflection");
  c = good;
  c.current.centre[1] = std::nan("");
  expect(&c, flat.data(), &out, POSECAST_ERROR_INVALID_ARGUMENT, "centre has a non-finite");
  // time, mode, predictor, flags
  for (double dt : {0.0, -0.04, std::nan(""), HUGE_VAL}) {
    c = good;
    c.dt_s = dt;
    expect(&c, flat.data(), &out, POSECAST_ERROR_INVALID_ARGUMENT,
           "constraints->dt_s must be finite and > 0 s");
  }
  c = good;
  c.mode = 2;
  expect(&c, flat.data(), &out, POSECAST_ERROR_INVALID_ARGUMENT, "constraints->mode must be");
  c = good;
  c.predictor = 3;
  expect(&c, flat.data(), &out, POSECAST_ERROR_INVALID_ARGUMENT, "constraints->predictor must");
  c = good;
  c.scenario_obstacles = 2;
  expect(&c, flat.data(), &out, POSECAST_ERROR_INVALID_ARGUMENT, "scenario_obstacles must be");
  // limits
  c = good;
  c.max_speed_mps = -1;
  expect(&c, flat.data(), &out, POSECAST_ERROR_INVALID_ARGUMENT,
         "constraints->max_speed_mps must be finite and >= 0 (0 = the default 1.5 m/s), got -1");
  c = good;
  c.max_turn_dps = std::nan("");
  expect(&c, flat.data(), &out, POSECAST_ERROR_INVALID_ARGUMENT, "max_turn_dps must be");
  c = good;
  c.clearance_m = HUGE_VAL;
  expect(&c, flat.data(), &out, POSECAST_ERROR_INVALID_ARGUMENT, "clearance_m must be");
  c = good;
  c.travel_cost = -0.5;
  expect(&c, flat.data(), &out, POSECAST_ERROR_INVALID_ARGUMENT,
         "constraints->travel_cost must be finite and >= 0 (0 = the default 0.02 m per m), got "
         "-0.5");
  c = good;
  c.max_height_m = 0.2;  // below the default floor of 0.3 m
  expect(&c, flat.data(), &out, POSECAST_ERROR_INVALID_ARGUMENT, "the height band [0.3, 0.2] m");
  // obstacles
  c = good;
  c.obstacle_count = 2;
  expect(&c, flat.data(), &out, POSECAST_ERROR_INVALID_ARGUMENT,
         "constraints->obstacles_xy is NULL, obstacle_count is 2");
  const double boxes[8] = {0, 0, 1, 1, 2, 2, 1, 3};
  c.obstacles_xy = boxes;
  expect(&c, flat.data(), &out, POSECAST_ERROR_INVALID_ARGUMENT, "box 1 is not (x_lo, y_lo");
  const double nan_box[4] = {0, std::nan(""), 1, 1};
  c.obstacles_xy = nan_box;
  c.obstacle_count = 1;
  expect(&c, flat.data(), &out, POSECAST_ERROR_INVALID_ARGUMENT, "box 0 has a non-finite");

  // a good call after all that clears the message and writes
  c = good;
  ASSERT_EQ(api_->suggest_viewpoint(sim_, flat.data(), &c, &out), POSECAST_OK) << Error();
  EXPECT_EQ(Error(), "");
  EXPECT_FALSE(untouched());
  EXPECT_EQ(out.struct_size, sizeof(posecast_pose));

  // no viewpoint model: a new instance, and after load_model() of a pose model
  other_ = Create(testing::kTinyViewYaml);
  ASSERT_NE(other_, nullptr);
  reset();
  EXPECT_EQ(api_->suggest_viewpoint(other_, flat.data(), &c, &out),
            POSECAST_ERROR_INVALID_ARGUMENT);
  EXPECT_NE(std::string(api_->last_error(other_)).find("no viewpoint model is loaded"),
            std::string::npos)
      << api_->last_error(other_);
  EXPECT_TRUE(untouched());
}

TEST_F(Viewpoint14, LoadViewModelTakesItsPoseModelAndFailsCleanly) {
  // estimate() uses the embedded pose model: EstimateWorldPose's joints exactly, anchored at the
  // view with the model's offset
  auto pose_model = view_->LoadPoseModel();
  ASSERT_TRUE(pose_model.ok());
  auto extractor = ModelFeatureExtractor(*pose_model);
  ASSERT_TRUE(extractor.ok());
  auto scenario = ParseScenario(testing::kTinyViewYaml, "tiny.yaml");
  ASSERT_TRUE(scenario.ok());
  auto sim = Simulation::Create(*scenario);
  ASSERT_TRUE(sim.ok());
  const Pose15 got = EstimateOf(7);
  auto frame = (*sim)->RenderAt(0, 7 / fps_, nullptr, 7);
  ASSERT_TRUE(frame.ok()) << frame.status().ToString();
  auto direct = EstimateWorldPose(*pose_model, **extractor, ToDepthImage(*frame));
  ASSERT_TRUE(direct.ok()) << direct.status().ToString();
  ASSERT_GT(view_->anchor_offset.norm(), 0);
  const Pose15 anchored = AnchorEstimate(*direct, ToDepthImage(*frame), view_->anchor_offset);
  for (int j = 0; j < kJointCount; ++j) EXPECT_EQ(got[j], anchored[j]) << "joint " << j;
  EXPECT_GT((got[0] - (*direct)[0]).norm(), 1e-6) << "the anchoring moves the joints";
  EXPECT_EQ(api_->model_action_count(sim_), 0u);  // a k-NN model

  const std::vector<double> flat = Flat(got);
  posecast_viewpoint_constraints c =
      Constraints(SensorState::Looking(Eigen::Vector3d(0, -3, 1), Eigen::Vector3d(0, 0, 1)).pose());
  posecast_pose out{};
  out.struct_size = sizeof(out);
  double joints[3 * POSECAST_JOINT_COUNT];
  auto holds_nothing = [&](const std::string& what) {
    EXPECT_EQ(api_->suggest_viewpoint(sim_, flat.data(), &c, &out), POSECAST_ERROR_INVALID_ARGUMENT)
        << what;
    EXPECT_NE(Error().find("no viewpoint model"), std::string::npos) << what << ": " << Error();
    EXPECT_EQ(api_->estimate(sim_, depth_.data(), pixels_, &frame_.camera_pose, joints),
              POSECAST_ERROR_INVALID_ARGUMENT)
        << what;
    EXPECT_NE(Error().find("no model is loaded"), std::string::npos) << what << ": " << Error();
  };
  // paths
  EXPECT_EQ(api_->load_viewmodel(nullptr, path_->c_str()), POSECAST_ERROR_INVALID_ARGUMENT);
  EXPECT_EQ(api_->load_viewmodel(sim_, nullptr), POSECAST_ERROR_INVALID_ARGUMENT);
  EXPECT_NE(Error().find("load_viewmodel: 'path' is NULL"), std::string::npos) << Error();
  holds_nothing("after a NULL path");
  ASSERT_EQ(api_->load_viewmodel(sim_, path_->c_str()), POSECAST_OK) << Error();
  EXPECT_EQ(api_->load_viewmodel(sim_, ""), POSECAST_ERROR_INVALID_ARGUMENT);
  EXPECT_EQ(api_->load_viewmodel(sim_, "no/such/file.pvm"), POSECAST_ERROR_NOT_FOUND);
  EXPECT_NE(Error().find("no/such/file.pvm"), std::string::npos) << Error();
  holds_nothing("after a missing file");

  // a damaged file, a truncated one, and a pose model file: errors naming the file, and the
  // instance keeps neither model even after a good load
  const std::string bytes = ReadBytes(*path_);
  const std::string bad_path = *path_ + ".bad";
  std::string damaged = bytes;
  damaged[bytes.size() / 2] ^= 0x5a;
  const std::string pose_bytes = view_->pose_model_bytes;
  for (const std::string& content : {damaged, bytes.substr(0, 30), pose_bytes}) {
    ASSERT_EQ(api_->load_viewmodel(sim_, path_->c_str()), POSECAST_OK) << Error();
    WriteBytes(bad_path, content);
    EXPECT_NE(api_->load_viewmodel(sim_, bad_path.c_str()), POSECAST_OK);
    EXPECT_NE(Error().find("load_viewmodel: " + bad_path), std::string::npos) << Error();
    holds_nothing("after " + Error());
  }
  std::remove(bad_path.c_str());

  // load_model() of a pose model file drops the viewpoint model (it was trained with another)
  const std::string pose_path = *path_ + ".pcm";
  WriteBytes(pose_path, pose_bytes);
  ASSERT_EQ(api_->load_viewmodel(sim_, path_->c_str()), POSECAST_OK) << Error();
  ASSERT_EQ(api_->load_model(sim_, pose_path.c_str()), POSECAST_OK) << Error();
  EXPECT_EQ(api_->suggest_viewpoint(sim_, flat.data(), &c, &out), POSECAST_ERROR_INVALID_ARGUMENT);
  EXPECT_NE(Error().find("no viewpoint model"), std::string::npos) << Error();
  // and with it the anchoring: EstimateWorldPose's joints as they are
  Pose15 plain{};
  ASSERT_TRUE(RenderEstimate(7 / fps_, nullptr, &plain)) << Error();
  for (int j = 0; j < kJointCount; ++j) EXPECT_EQ(plain[j], (*direct)[j]) << "joint " << j;
  std::remove(pose_path.c_str());
}

TEST_F(Viewpoint14, AOneThreeTableHidesTheNewFields) {
  // what a 1.4 host sees of a 1.3 plug-in's table: 1.3's fields, neither 1.4 entry point
  posecast_plugin old_table = *api_;
  old_table.struct_size =
      static_cast<uint32_t>(offsetof(posecast_plugin, last_action_votes) + sizeof(void*));
  EXPECT_TRUE(POSECAST_HAS_FIELD(&old_table, posecast_plugin, last_action_votes));
  EXPECT_TRUE(POSECAST_HAS_FIELD(&old_table, posecast_plugin, estimate));
  EXPECT_FALSE(POSECAST_HAS_FIELD(&old_table, posecast_plugin, load_viewmodel));
  EXPECT_FALSE(POSECAST_HAS_FIELD(&old_table, posecast_plugin, suggest_viewpoint));
  EXPECT_EQ(api_->struct_size, sizeof(posecast_plugin));

  // the loader takes a 1.3 plug-in with a 1.3 table, refuses a 1.4 one with a 1.3 table
  posecast_loaded_plugin p{};
  char message[4096];
  ASSERT_EQ(posecast_plugin_load(FAKE_PLUGIN_DIR "/libfake_v13.so", nullptr,
                                 POSECAST_PLUGIN_ABI_VERSION, &p, message, sizeof(message)),
            POSECAST_OK)
      << message;
  EXPECT_NE(std::string(message).find("ABI 1.3"), std::string::npos) << message;
  EXPECT_FALSE(POSECAST_HAS_FIELD(p.api, posecast_plugin, load_viewmodel));
  posecast_plugin_unload(&p);
  EXPECT_EQ(posecast_plugin_load(FAKE_PLUGIN_DIR "/libfake_v14_short.so", nullptr,
                                 POSECAST_PLUGIN_ABI_VERSION, &p, message, sizeof(message)),
            POSECAST_ERROR_UNSUPPORTED);
  EXPECT_NE(std::string(message).find("shorter than ABI 1.4"), std::string::npos) << message;

  // a 1.3 host that queries the plug-in itself gets the same table and uses 1.3's fields: a
  // render and an estimate with its own 1.3-sized frame and pose
  auto query = reinterpret_cast<posecast_plugin_query_fn>(
      dlsym(loaded_.handle, POSECAST_PLUGIN_QUERY_SYMBOL));
  ASSERT_NE(query, nullptr);
  const posecast_plugin* table = query(1u << 16 | 3u);
  ASSERT_EQ(table, api_);
  EstimateOf(3);  // sets up frame_'s buffers
  ASSERT_EQ(table->set_frame(sim_, 4), POSECAST_OK);
  ASSERT_EQ(table->render(sim_, &frame_), POSECAST_OK) << Error();
  double joints[3 * POSECAST_JOINT_COUNT];
  ASSERT_EQ(table->estimate(sim_, depth_.data(), pixels_, nullptr, joints), POSECAST_OK) << Error();
  // and the loader of a 1.3 host refuses this 1.4 plug-in as newer (the rule of every minor)
  EXPECT_EQ(posecast_plugin_load(POSECAST_PLUGIN_FILE, nullptr, 1u << 16 | 3u, &p, message,
                                 sizeof(message)),
            POSECAST_ERROR_UNSUPPORTED);
  EXPECT_NE(std::string(message).find("newer than the host's 1.3"), std::string::npos) << message;
}

}  // namespace
}  // namespace posecast::testing
