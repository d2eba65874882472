// ABI 1.1's model entry points: a k-NN model trained in-process, loaded through load_model() and
// run through estimate() gives exactly EstimateWorldPose's numbers; bad arguments and damaged
// model files fail with messages; a 1.0-sized table hides the new fields.
#include "posecast/plugin/posecast_plugin.h"

#include <gtest/gtest.h>

#include <random>

#include <unistd.h>

#include <dlfcn.h>

#include <cmath>
#include <cstddef>
#include <cstring>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "posecast/estimators/feature.h"
#include "posecast/estimators/model_file.h"
#include "posecast/estimators/pose_model.h"
#include "posecast/experiments/extraction.h"
#include "posecast/plugin/loader.h"
#include "posecast/scenarios/scenario.h"
#include "posecast/scenarios/simulation.h"

namespace posecast {
namespace {

// the 1.0 fields stay where they were; 1.1 appends right after last_error
static_assert(offsetof(posecast_plugin, load_model) ==
                  offsetof(posecast_plugin, last_error) + sizeof(void*),
              "load_model must follow last_error");
static_assert(offsetof(posecast_plugin, estimate) ==
                  offsetof(posecast_plugin, load_model) + sizeof(void*),
              "estimate must follow load_model");

constexpr const char* kYaml = R"(schema_version: 1
name: estimate-abi-test
seed: 5
frames: 4
bodies:
  - {name: male, file: bodies/quaternius-human-male.glb}
clips:
  - {file: mocap/cmu-3dsmax/131_01.bvh, action: walk}
sensors:
  - name: front
    preset: sr4000
    pose: {position: [0, -2.8, 1.0], look_at: [0, 0, 0.95]}
)";

std::string ReadBytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

void WriteBytes(const std::string& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary);
  out << bytes;
}

class Estimate : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    // a 1-NN VISH model on the scenario's 4 frames, saved to a file
    auto scenario = ParseScenario(kYaml, "estimate_abi_test.yaml");
    ASSERT_TRUE(scenario.ok()) << scenario.status().ToString();
    auto sim = Simulation::Create(*scenario);
    ASSERT_TRUE(sim.ok()) << sim.status().ToString();
    auto spec = ModelSpec::Parse("VISH:knn", 1);
    ASSERT_TRUE(spec.ok()) << spec.status().ToString();
    auto extractor = MakeFeatureExtractor(spec->feature);
    ASSERT_TRUE(extractor.ok()) << extractor.status().ToString();
    ExtractionOptions eo;
    eo.threads = 2;
    auto sets = ExtractScenarioFeatures(**sim, {(*extractor)->feature_spec()}, eo);
    ASSERT_TRUE(sets.ok()) << sets.status().ToString();
    ASSERT_EQ((*sets)[0].size(), 4u);
    auto model = TrainPoseModel((*sets)[0], *spec, (*extractor)->feature_spec());
    ASSERT_TRUE(model.ok()) << model.status().ToString();
    // one file per process: ctest runs each test of this suite as its own process, in parallel,
    // and each removes its file when done
    model_path_ = new std::string(::testing::TempDir() + "/estimate_abi_test_" +
                                  std::to_string(::getpid()) + ".model");
    ASSERT_TRUE(SaveModel(*model_path_, *model).ok());
  }
  static void TearDownTestSuite() {
    if (model_path_) std::remove(model_path_->c_str());
    delete model_path_;
    model_path_ = nullptr;
  }

  void SetUp() override {
    ASSERT_NE(model_path_, nullptr);
    char message[4096];
    ASSERT_EQ(posecast_plugin_load(POSECAST_PLUGIN_FILE, nullptr, POSECAST_PLUGIN_ABI_VERSION,
                                   &loaded_, message, sizeof(message)),
              POSECAST_OK)
        << message;
    api_ = loaded_.api;
    ASSERT_TRUE(POSECAST_HAS_FIELD(api_, posecast_plugin, estimate));
    posecast_kv config[] = {{"scenario_yaml", kYaml}, {"threads", "2"}};
    ASSERT_EQ(api_->create(config, 2, &sim_, message, sizeof(message)), POSECAST_OK) << message;
    posecast_instance_info info;
    std::memset(&info, 0, sizeof(info));
    info.struct_size = sizeof(info);
    ASSERT_EQ(api_->get_info(sim_, &info), POSECAST_OK);
    pixels_ = static_cast<size_t>(info.width) * info.height;
    depth_.assign(pixels_, 0.f);
  }
  void TearDown() override {
    if (api_) api_->destroy(sim_);
    posecast_plugin_unload(&loaded_);
  }

  // renders frame `f` into depth_ and frame_
  void Render(int f) {
    std::memset(&frame_, 0, sizeof(frame_));
    frame_.struct_size = sizeof(frame_);
    frame_.pixel_capacity = pixels_;
    frame_.depth_m = depth_.data();
    ASSERT_EQ(api_->set_frame(sim_, f), POSECAST_OK) << api_->last_error(sim_);
    ASSERT_EQ(api_->render(sim_, &frame_), POSECAST_OK) << api_->last_error(sim_);
  }

  std::string Error() const { return api_->last_error(sim_); }

  static std::string* model_path_;
  posecast_loaded_plugin loaded_{};
  const posecast_plugin* api_ = nullptr;
  posecast_instance* sim_ = nullptr;
  size_t pixels_ = 0;
  std::vector<float> depth_;
  posecast_frame frame_;
};
std::string* Estimate::model_path_ = nullptr;

TEST_F(Estimate, MatchesEstimateWorldPoseExactly) {
  EXPECT_TRUE(api_->capabilities & POSECAST_CAP_ESTIMATE);
  EXPECT_GE(POSECAST_ABI_MINOR_OF(api_->abi_version), 1u);  // 1.1 added the model entry points
  ASSERT_EQ(api_->load_model(sim_, model_path_->c_str()), POSECAST_OK) << Error();
  EXPECT_EQ(Error(), "");

  // directly: the same frame, model file and extractor
  auto scenario = ParseScenario(kYaml, "estimate_abi_test.yaml");
  ASSERT_TRUE(scenario.ok());
  auto sim = Simulation::Create(*scenario);
  ASSERT_TRUE(sim.ok());
  auto model = LoadModel(*model_path_);
  ASSERT_TRUE(model.ok()) << model.status().ToString();
  auto extractor = ModelFeatureExtractor(*model);
  ASSERT_TRUE(extractor.ok());

  for (int f : {1, 3}) {
    Render(f);
    double joints[3 * POSECAST_JOINT_COUNT];
    ASSERT_EQ(api_->estimate(sim_, depth_.data(), pixels_, nullptr, joints), POSECAST_OK)
        << Error();
    auto rendered = (*sim)->RenderFrame(0, f);
    ASSERT_TRUE(rendered.ok());
    auto direct = EstimateWorldPose(*model, **extractor, ToDepthImage(*rendered));
    ASSERT_TRUE(direct.ok()) << direct.status().ToString();
    double error = 0;
    for (int j = 0; j < POSECAST_JOINT_COUNT; ++j) {
      for (int a = 0; a < 3; ++a) EXPECT_EQ(joints[3 * j + a], (*direct)[j][a]) << f << " " << j;
      error += std::sqrt(std::pow(joints[3 * j] - frame_.joints_world_m[3 * j], 2) +
                         std::pow(joints[3 * j + 1] - frame_.joints_world_m[3 * j + 1], 2) +
                         std::pow(joints[3 * j + 2] - frame_.joints_world_m[3 * j + 2], 2));
    }
    // a training frame's nearest neighbour is itself: its own ground truth, to rounding
    EXPECT_LT(error / POSECAST_JOINT_COUNT, 1e-9) << "frame " << f;

    // the explicit pose of the frame gives the same joints
    double with_pose[3 * POSECAST_JOINT_COUNT];
    ASSERT_EQ(api_->estimate(sim_, depth_.data(), pixels_, &frame_.camera_pose, with_pose),
              POSECAST_OK)
        << Error();
    for (int i = 0; i < 3 * POSECAST_JOINT_COUNT; ++i) EXPECT_EQ(with_pose[i], joints[i]);
  }

  // another frame's pose moves the estimate rigidly: a sensor shifted 1 m along world x
  posecast_pose shifted = frame_.camera_pose;
  shifted.centre[0] += 1.0;
  double moved[3 * POSECAST_JOINT_COUNT], joints[3 * POSECAST_JOINT_COUNT];
  ASSERT_EQ(api_->estimate(sim_, depth_.data(), pixels_, nullptr, joints), POSECAST_OK);
  ASSERT_EQ(api_->estimate(sim_, depth_.data(), pixels_, &shifted, moved), POSECAST_OK);
  for (int j = 0; j < POSECAST_JOINT_COUNT; ++j) {
    EXPECT_NEAR(moved[3 * j] - joints[3 * j], 1.0, 1e-12);
    EXPECT_NEAR(moved[3 * j + 2], joints[3 * j + 2], 1e-12);
  }
}

TEST_F(Estimate, BadArgumentsAndFilesFailWithMessages) {
  double joints[3 * POSECAST_JOINT_COUNT];
  for (double& v : joints) v = -7;
  Render(0);
  // no instance, no model
  EXPECT_EQ(api_->load_model(nullptr, model_path_->c_str()), POSECAST_ERROR_INVALID_ARGUMENT);
  EXPECT_EQ(api_->estimate(nullptr, depth_.data(), pixels_, nullptr, joints),
            POSECAST_ERROR_INVALID_ARGUMENT);
  EXPECT_EQ(api_->estimate(sim_, depth_.data(), pixels_, nullptr, joints),
            POSECAST_ERROR_INVALID_ARGUMENT);
  EXPECT_NE(Error().find("no model is loaded"), std::string::npos) << Error();
  // NULL and missing paths
  EXPECT_EQ(api_->load_model(sim_, nullptr), POSECAST_ERROR_INVALID_ARGUMENT);
  EXPECT_NE(Error().find("'path' is NULL"), std::string::npos) << Error();
  EXPECT_EQ(api_->load_model(sim_, "no/such/file.model"), POSECAST_ERROR_NOT_FOUND);
  EXPECT_NE(Error().find("no/such/file.model"), std::string::npos) << Error();

  // a damaged payload and a newer format version
  const std::string bytes = ReadBytes(*model_path_);
  ASSERT_GT(bytes.size(), kModelFileHeaderBytes + 64);
  const std::string corrupt_path =
      ::testing::TempDir() + "/estimate_abi_test_corrupt_" + std::to_string(::getpid()) + ".model";
  std::string corrupt = bytes;
  corrupt[bytes.size() - 20] ^= 0x5a;
  WriteBytes(corrupt_path, corrupt);
  EXPECT_NE(api_->load_model(sim_, corrupt_path.c_str()), POSECAST_OK);
  EXPECT_NE(Error().find(corrupt_path), std::string::npos) << Error();
  EXPECT_NE(Error().find("load_model: "), std::string::npos) << Error();
  std::string newer = bytes;
  newer[12] = 99;  // u32 format version, little-endian
  WriteBytes(corrupt_path, newer);
  EXPECT_EQ(api_->load_model(sim_, corrupt_path.c_str()), POSECAST_ERROR_UNSUPPORTED);
  EXPECT_NE(Error().find("version 99"), std::string::npos) << Error();
  WriteBytes(corrupt_path, bytes.substr(0, 20));
  EXPECT_NE(api_->load_model(sim_, corrupt_path.c_str()), POSECAST_OK);
  EXPECT_GT(Error().size(), corrupt_path.size() + 10) << Error();
  std::remove(corrupt_path.c_str());

  // a failed load leaves no model behind, even after a good one
  ASSERT_EQ(api_->load_model(sim_, model_path_->c_str()), POSECAST_OK) << Error();
  EXPECT_EQ(api_->load_model(sim_, "no/such/file.model"), POSECAST_ERROR_NOT_FOUND);
  EXPECT_EQ(api_->estimate(sim_, depth_.data(), pixels_, nullptr, joints),
            POSECAST_ERROR_INVALID_ARGUMENT);
  EXPECT_NE(Error().find("no model"), std::string::npos) << Error();
  ASSERT_EQ(api_->load_model(sim_, model_path_->c_str()), POSECAST_OK) << Error();

  // buffers
  EXPECT_EQ(api_->estimate(sim_, nullptr, pixels_, nullptr, joints),
            POSECAST_ERROR_INVALID_ARGUMENT);
  EXPECT_NE(Error().find("'depth_m' is NULL"), std::string::npos) << Error();
  EXPECT_EQ(api_->estimate(sim_, depth_.data(), pixels_, nullptr, nullptr),
            POSECAST_ERROR_INVALID_ARGUMENT);
  EXPECT_NE(Error().find("'joints_world_m' is NULL"), std::string::npos) << Error();
  EXPECT_EQ(api_->estimate(sim_, depth_.data(), pixels_ - 1, nullptr, joints),
            POSECAST_ERROR_BUFFER_TOO_SMALL);
  EXPECT_NE(Error().find("176 x 144"), std::string::npos) << Error();
  // poses: too short a struct, not a rotation
  posecast_pose pose = frame_.camera_pose;
  pose.struct_size = 12;
  EXPECT_EQ(api_->estimate(sim_, depth_.data(), pixels_, &pose, joints),
            POSECAST_ERROR_INVALID_ARGUMENT);
  EXPECT_NE(Error().find("struct_size"), std::string::npos) << Error();
  pose = frame_.camera_pose;
  pose.R[0] = 2;
  EXPECT_EQ(api_->estimate(sim_, depth_.data(), pixels_, &pose, joints),
            POSECAST_ERROR_INVALID_ARGUMENT);
  EXPECT_NE(Error().find("orthonormal"), std::string::npos) << Error();
  // NULL pose after the time moved on: no rendered frame to take it from
  ASSERT_EQ(api_->set_frame(sim_, 2), POSECAST_OK);
  EXPECT_EQ(api_->estimate(sim_, depth_.data(), pixels_, nullptr, joints),
            POSECAST_ERROR_INVALID_ARGUMENT);
  EXPECT_NE(Error().find("render() first"), std::string::npos) << Error();
  // an empty frame, a single reading and sensor noise hold no person: their own status, and
  // nothing is written
  ASSERT_EQ(api_->render(sim_, &frame_), POSECAST_OK);
  std::vector<float> empty(pixels_, 0.f), one(pixels_, 0.f), noise(pixels_);
  one[pixels_ / 2 + 88] = 3.f;
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> range(0.5f, 5.f);
  for (float& d : noise) d = range(rng);
  for (const std::vector<float>* frame : {&empty, &one, &noise}) {
    EXPECT_EQ(api_->estimate(sim_, frame->data(), pixels_, nullptr, joints),
              POSECAST_ERROR_NO_PERSON);
    EXPECT_NE(Error().find("no person found"), std::string::npos) << Error();
    for (double v : joints) EXPECT_EQ(v, -7);
  }
  // and a good call clears the message
  ASSERT_EQ(api_->estimate(sim_, depth_.data(), pixels_, nullptr, joints), POSECAST_OK);
  EXPECT_EQ(Error(), "");
}

// ABI 1.3: an action-mixture model (two clips, two actions) reports its actions and the g_a of
// each estimate, equal to EstimateWorldPose's; a k-NN model has none
// the AMM and its networks (chapters 3 and 4) through the same ABI calls
TEST_F(Estimate, ActionModelsReportTheirActionsAndTheirVotes) {
  for (const char* model_text : {"VISH:amm", "VISH:nn-amm", "VISH:nnd-amm"}) {
    SCOPED_TRACE(model_text);
    ASSERT_TRUE(POSECAST_HAS_FIELD(api_, posecast_plugin, last_action_votes));
    std::string yaml = kYaml;
    yaml.replace(yaml.find("clips:\n"), 7,
                 "clips:\n  - {file: mocap/cmu-3dsmax/131_03.bvh, action: hop}\n");
    yaml.replace(yaml.find("frames: 4"), 9, "frames: 9");
    auto scenario = ParseScenario(yaml, "amm_abi.yaml");
    ASSERT_TRUE(scenario.ok()) << scenario.status().ToString();
    auto sim = Simulation::Create(*scenario);
    ASSERT_TRUE(sim.ok());
    auto spec = ModelSpec::Parse(model_text);
    ASSERT_TRUE(spec.ok());
    spec->amm.bagging.trees = 5;
    spec->nn.train.epochs = 10;
    auto extractor = MakeFeatureExtractor(spec->feature);
    ASSERT_TRUE(extractor.ok());
    ExtractionOptions eo;
    eo.threads = 2;
    auto sets = ExtractScenarioFeatures(**sim, {(*extractor)->feature_spec()}, eo);
    ASSERT_TRUE(sets.ok()) << sets.status().ToString();
    auto model = TrainPoseModel((*sets)[0], *spec, (*extractor)->feature_spec());
    ASSERT_TRUE(model.ok()) << model.status().ToString();
    const std::string path = *model_path_ + ".amm";
    ASSERT_TRUE(SaveModel(path, *model).ok());

    // before a model, and with a k-NN model: no actions
    double votes[4] = {-1, -1, -1, -1};
    if (std::string(model_text) == "VISH:amm") {
      EXPECT_EQ(api_->model_action_count(sim_), 0u);
      EXPECT_EQ(api_->model_action_name(sim_, 0), nullptr);
      EXPECT_EQ(api_->last_action_votes(sim_, votes, 4), POSECAST_ERROR_INVALID_ARGUMENT);
      ASSERT_EQ(api_->load_model(sim_, model_path_->c_str()), POSECAST_OK) << Error();
      EXPECT_EQ(api_->model_action_count(sim_), 0u);
      EXPECT_EQ(api_->last_action_votes(sim_, votes, 4), POSECAST_ERROR_INVALID_ARGUMENT);
      EXPECT_NE(Error().find("classifies no actions"), std::string::npos) << Error();
    }
    // a k-NN model in between: its load forgets the last model's votes
    ASSERT_EQ(api_->load_model(sim_, model_path_->c_str()), POSECAST_OK) << Error();
    ASSERT_EQ(api_->load_model(sim_, path.c_str()), POSECAST_OK) << Error();
    ASSERT_EQ(api_->model_action_count(sim_), 2u);
    EXPECT_STREQ(api_->model_action_name(sim_, 0), "hop");
    EXPECT_STREQ(api_->model_action_name(sim_, 1), "walk");
    EXPECT_EQ(api_->model_action_name(sim_, 2), nullptr);
    EXPECT_EQ(api_->last_action_votes(sim_, votes, 4), POSECAST_ERROR_INVALID_ARGUMENT);
    EXPECT_NE(Error().find("no estimate()"), std::string::npos) << Error();
    Render(2);
    double joints[45];
    ASSERT_EQ(api_->estimate(sim_, depth_.data(), pixels_, nullptr, joints), POSECAST_OK)
        << Error();
    EXPECT_EQ(api_->last_action_votes(sim_, votes, 1), POSECAST_ERROR_BUFFER_TOO_SMALL);
    EXPECT_EQ(votes[0], -1);  // nothing written on failure
    ASSERT_EQ(api_->last_action_votes(sim_, votes, 4), POSECAST_OK) << Error();
    EXPECT_NEAR(votes[0] + votes[1], 1.0, 1e-6);  // an NN-AMM's softmax is float
    EXPECT_EQ(votes[2], -1);
    // the same votes and joints as the library's own call on the same frame
    auto loaded = LoadModel(path);
    ASSERT_TRUE(loaded.ok());
    auto ex = ModelFeatureExtractor(*loaded);
    ASSERT_TRUE(ex.ok());
    DepthImage input;
    input.width = frame_.width;
    input.height = frame_.height;
    input.camera.intrinsics = (*sim)->preset(0).intrinsics;
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) input.camera.pose.R(r, c) = frame_.camera_pose.R[3 * r + c];
    input.camera.pose.centre = Eigen::Vector3d(
        frame_.camera_pose.centre[0], frame_.camera_pose.centre[1], frame_.camera_pose.centre[2]);
    input.depth_m = depth_;
    Eigen::VectorXd direct;
    auto pose = EstimateWorldPose(*loaded, **ex, input, &direct);
    ASSERT_TRUE(pose.ok()) << pose.status().ToString();
    ASSERT_EQ(direct.size(), 2);
    EXPECT_EQ(direct(0), votes[0]);
    EXPECT_EQ(direct(1), votes[1]);
    for (int j = 0; j < 15; ++j)
      for (int k = 0; k < 3; ++k) EXPECT_EQ((*pose)[j][k], joints[3 * j + k]);
    std::remove(path.c_str());
  }
}

TEST_F(Estimate, OneZeroSizedTableHidesTheNewFields) {
  // what a 1.1 host sees of a 1.0 plug-in's table: 1.0's fields, neither 1.1 entry point
  posecast_plugin old_table = *api_;
  old_table.struct_size =
      static_cast<uint32_t>(offsetof(posecast_plugin, last_error) + sizeof(void*));
  EXPECT_TRUE(POSECAST_HAS_FIELD(&old_table, posecast_plugin, last_error));
  EXPECT_TRUE(POSECAST_HAS_FIELD(&old_table, posecast_plugin, render));
  EXPECT_FALSE(POSECAST_HAS_FIELD(&old_table, posecast_plugin, load_model));
  EXPECT_FALSE(POSECAST_HAS_FIELD(&old_table, posecast_plugin, estimate));
  EXPECT_TRUE(POSECAST_HAS_FIELD(api_, posecast_plugin, load_model));

  // the loader takes a 1.0 plug-in with a 1.0 table, refuses a 1.1 one with a 1.0 table
  posecast_loaded_plugin p{};
  char message[4096];
  ASSERT_EQ(posecast_plugin_load(FAKE_PLUGIN_DIR "/libfake_v10.so", nullptr,
                                 POSECAST_PLUGIN_ABI_VERSION, &p, message, sizeof(message)),
            POSECAST_OK)
      << message;
  EXPECT_NE(std::string(message).find("ABI 1.0"), std::string::npos) << message;
  EXPECT_FALSE(POSECAST_HAS_FIELD(p.api, posecast_plugin, load_model));
  posecast_plugin_unload(&p);
  EXPECT_EQ(posecast_plugin_load(FAKE_PLUGIN_DIR "/libfake_v11_short.so", nullptr,
                                 POSECAST_PLUGIN_ABI_VERSION, &p, message, sizeof(message)),
            POSECAST_ERROR_UNSUPPORTED);
  EXPECT_NE(std::string(message).find("shorter than ABI 1.1"), std::string::npos) << message;
  // the query serves a host of ABI 1.0 the same table; such a host reads only 1.0's fields
  auto query = reinterpret_cast<posecast_plugin_query_fn>(
      dlsym(loaded_.handle, POSECAST_PLUGIN_QUERY_SYMBOL));
  ASSERT_NE(query, nullptr);
  EXPECT_EQ(query(1u << 16), api_);
}

}  // namespace
}  // namespace posecast
