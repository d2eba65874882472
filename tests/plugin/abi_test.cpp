// The plug-in through its C ABI: the table, every entry point fed bad arguments, frames
// byte-identical to the Simulation's, independent instances on two threads, and the loader's
// version checks against fake plug-ins.
#include "posecast/plugin/posecast_plugin.h"

#include <gtest/gtest.h>

#include <dlfcn.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <string>
#include <thread>
#include <vector>

#include "posecast/plugin/loader.h"
#include "posecast/scenarios/scenario.h"
#include "posecast/scenarios/simulation.h"

namespace posecast {
namespace {

// a small scenario: one body, one clip, a fixed SR4000 and a box in front of the legs
constexpr const char* kYaml = R"(schema_version: 1
name: abi-test
seed: 11
frames: 6
bodies:
  - {name: male, file: bodies/quaternius-human-male.glb}
clips:
  - {file: mocap/cmu-3dsmax/131_01.bvh, action: walk}
sensors:
  - name: front
    preset: sr4000
    pose: {position: [0, -2.5, 1.0], look_at: [0, 0, 0.95]}
  - name: side
    preset: sr4000
    trajectory: {type: orbit, centre: [0, 0, 0.95], radius_m: 3, speed_deg_s: 40}
occluders:
  - {type: box, position: [0, -1.3, 0.4], size_m: [0.8, 0.3, 0.8]}
)";

class Plugin : public ::testing::Test {
 protected:
  void SetUp() override {
    char message[4096];
    ASSERT_EQ(posecast_plugin_load(POSECAST_PLUGIN_FILE, nullptr, POSECAST_PLUGIN_ABI_VERSION,
                                   &loaded_, message, sizeof(message)),
              POSECAST_OK)
        << message;
    EXPECT_NE(std::string(message).find("loaded "), std::string::npos) << message;
    api_ = loaded_.api;
  }
  void TearDown() override { posecast_plugin_unload(&loaded_); }

  posecast_instance* Create(std::vector<posecast_kv> config, posecast_status expect = POSECAST_OK,
                            std::string* error = nullptr) {
    posecast_instance* instance = reinterpret_cast<posecast_instance*>(0x1);
    char message[4096] = "unchanged";
    const posecast_status s = api_->create(config.data(), static_cast<uint32_t>(config.size()),
                                           &instance, message, sizeof(message));
    EXPECT_EQ(s, expect) << message;
    if (s == POSECAST_OK) {
      EXPECT_STREQ(message, "");
    } else {
      EXPECT_EQ(instance, nullptr);
      EXPECT_GT(std::strlen(message), 8u);
    }
    if (error) *error = message;
    return instance;
  }

  posecast_loaded_plugin loaded_{};
  const posecast_plugin* api_ = nullptr;
};

struct Buffers {
  explicit Buffers(size_t n)
      : depth(n),
        range(n),
        amplitude(n),
        ideal(n),
        valid(n),
        parts(n),
        hits(n),
        ideal_hits(n),
        ideal_parts(n) {
    std::memset(&frame, 0, sizeof(frame));
    frame.struct_size = sizeof(frame);
    frame.pixel_capacity = n;
    frame.depth_m = depth.data();
    frame.range_m = range.data();
    frame.amplitude = amplitude.data();
    frame.valid = valid.data();
    frame.body_part = parts.data();
    frame.hit_kind = hits.data();
    frame.ideal_depth_m = ideal.data();
    frame.ideal_hit_kind = ideal_hits.data();
    frame.ideal_body_part = ideal_parts.data();
  }
  std::vector<float> depth, range, amplitude, ideal;
  std::vector<uint8_t> valid, parts, hits, ideal_hits, ideal_parts;
  posecast_frame frame;
  const double* joints_world() const { return frame.joints_world_m; }
};

TEST_F(Plugin, TableDescribesItself) {
  EXPECT_EQ(api_->struct_size, sizeof(posecast_plugin));
  EXPECT_EQ(api_->abi_version, POSECAST_PLUGIN_ABI_VERSION);
  EXPECT_STREQ(api_->name, "posecast");
  EXPECT_TRUE(api_->capabilities & POSECAST_CAP_DEPTH);
  EXPECT_TRUE(api_->capabilities & POSECAST_CAP_GROUND_TRUTH);
  // the query refuses another major and serves any minor of its own major
  auto query = reinterpret_cast<posecast_plugin_query_fn>(
      dlsym(loaded_.handle, POSECAST_PLUGIN_QUERY_SYMBOL));
  ASSERT_NE(query, nullptr);
  EXPECT_EQ(query(2u << 16), nullptr);
  EXPECT_EQ(query(0), nullptr);
  EXPECT_EQ(query((1u << 16) | 7u), api_);
}

TEST_F(Plugin, ConfigKeysCoverEveryPresetKey) {
  const uint32_t n = api_->config_key_count();
  std::vector<std::string> names;
  for (uint32_t i = 0; i < n; ++i) {
    posecast_config_key k{};
    k.struct_size = sizeof(k);
    ASSERT_EQ(api_->config_key(i, &k), POSECAST_OK);
    ASSERT_TRUE(k.name && k.type && k.default_value && k.unit && k.help);
    names.push_back(k.name);
  }
  for (const char* fixed : {"scenario", "scenario_yaml", "sequence", "seed", "noise"})
    EXPECT_NE(std::find(names.begin(), names.end(), fixed), names.end()) << fixed;
  for (const SensorPresetKey& p : SensorPresetKeys())
    EXPECT_NE(std::find(names.begin(), names.end(), "sensor." + p.key), names.end()) << p.key;
  posecast_config_key k{};
  k.struct_size = sizeof(k);
  EXPECT_EQ(api_->config_key(n, &k), POSECAST_ERROR_INVALID_ARGUMENT);
  EXPECT_EQ(api_->config_key(0, nullptr), POSECAST_ERROR_INVALID_ARGUMENT);
  k.struct_size = 8;
  EXPECT_EQ(api_->config_key(0, &k), POSECAST_ERROR_INVALID_ARGUMENT);
}

TEST_F(Plugin, CreateRejectsBadConfiguration) {
  std::string error;
  posecast_instance* out = nullptr;
  char message[256];
  EXPECT_EQ(api_->create(nullptr, 0, nullptr, message, sizeof(message)),
            POSECAST_ERROR_INVALID_ARGUMENT);
  EXPECT_EQ(api_->create(nullptr, 3, &out, message, sizeof(message)),
            POSECAST_ERROR_INVALID_ARGUMENT);
  EXPECT_EQ(out, nullptr);
  // a NULL or zero-size message buffer is allowed
  EXPECT_EQ(api_->create(nullptr, 3, &out, nullptr, 0), POSECAST_ERROR_INVALID_ARGUMENT);
  // a tiny buffer is truncated, still NUL-terminated
  char tiny[5] = "xxxx";
  EXPECT_EQ(api_->create(nullptr, 3, &out, tiny, sizeof(tiny)), POSECAST_ERROR_INVALID_ARGUMENT);
  EXPECT_EQ(std::strlen(tiny), 4u);

  Create({{nullptr, "1"}}, POSECAST_ERROR_INVALID_ARGUMENT);
  Create({{"seed", nullptr}}, POSECAST_ERROR_INVALID_ARGUMENT, &error);
  EXPECT_NE(error.find("'seed'"), std::string::npos) << error;
  Create({{"sede", "1"}}, POSECAST_ERROR_INVALID_ARGUMENT, &error);
  EXPECT_NE(error.find("unknown config key 'sede'"), std::string::npos) << error;
  Create({{"scenario_yaml", kYaml}, {"seed", "1"}, {"seed", "2"}}, POSECAST_ERROR_INVALID_ARGUMENT,
         &error);
  EXPECT_NE(error.find("more than once"), std::string::npos) << error;
  Create({{"scenario_yaml", kYaml}, {"seed", "-3"}}, POSECAST_ERROR_INVALID_ARGUMENT, &error);
  EXPECT_NE(error.find("'seed'"), std::string::npos) << error;
  Create({{"scenario_yaml", kYaml}, {"sequence", "2"}}, POSECAST_ERROR_INVALID_ARGUMENT, &error);
  EXPECT_NE(error.find("'sequence'"), std::string::npos) << error;
  Create({{"scenario_yaml", kYaml}, {"sequence", "x"}}, POSECAST_ERROR_INVALID_ARGUMENT);
  Create({{"scenario_yaml", kYaml}, {"threads", "1000"}}, POSECAST_ERROR_INVALID_ARGUMENT);
  Create({{"scenario_yaml", kYaml}, {"backend", "vulkan"}}, POSECAST_ERROR_INVALID_ARGUMENT);
  Create({{"scenario_yaml", kYaml}, {"noise", "maybe"}}, POSECAST_ERROR_INVALID_ARGUMENT);
  Create({{"scenario_yaml", kYaml}, {"sensor.fov_x_deg", "200"}}, POSECAST_ERROR_INVALID_ARGUMENT,
         &error);
  EXPECT_NE(error.find("'sensor.fov_x_deg'"), std::string::npos) << error;
  Create({{"scenario_yaml", kYaml}, {"sensor.no_such_key", "1"}}, POSECAST_ERROR_INVALID_ARGUMENT,
         &error);
  EXPECT_NE(error.find("sensor.no_such_key"), std::string::npos) << error;
  Create({{"scenario_yaml", "schema_version: 1\nname: x\nbodeis: []\n"}},
         POSECAST_ERROR_INVALID_ARGUMENT, &error);
  EXPECT_NE(error.find("scenario_yaml"), std::string::npos) << error;
  Create({{"scenario", "no/such/scenario.yaml"}}, POSECAST_ERROR_NOT_FOUND, &error);
  Create({{"scenario", "a.yaml"}, {"scenario_yaml", kYaml}}, POSECAST_ERROR_INVALID_ARGUMENT);
}

TEST_F(Plugin, InstanceEntryPointsRejectBadArguments) {
  posecast_instance* sim = Create({{"scenario_yaml", kYaml}});
  ASSERT_NE(sim, nullptr);
  // NULL instance: a status, never a crash
  posecast_instance_info info{};
  info.struct_size = sizeof(info);
  EXPECT_EQ(api_->get_info(nullptr, &info), POSECAST_ERROR_INVALID_ARGUMENT);
  EXPECT_EQ(api_->set_sequence(nullptr, 0), POSECAST_ERROR_INVALID_ARGUMENT);
  EXPECT_EQ(api_->set_frame(nullptr, 0), POSECAST_ERROR_INVALID_ARGUMENT);
  EXPECT_EQ(api_->set_time(nullptr, 0), POSECAST_ERROR_INVALID_ARGUMENT);
  EXPECT_EQ(api_->set_sensor_pose(nullptr, nullptr), POSECAST_ERROR_INVALID_ARGUMENT);
  EXPECT_EQ(api_->render(nullptr, nullptr), POSECAST_ERROR_INVALID_ARGUMENT);
  EXPECT_GT(std::strlen(api_->last_error(nullptr)), 0u);
  api_->destroy(nullptr);

  EXPECT_EQ(api_->get_info(sim, nullptr), POSECAST_ERROR_INVALID_ARGUMENT);
  EXPECT_NE(std::string(api_->last_error(sim)).find("get_info"), std::string::npos);
  info.struct_size = 4;
  EXPECT_EQ(api_->get_info(sim, &info), POSECAST_ERROR_INVALID_ARGUMENT);
  EXPECT_NE(std::string(api_->last_error(sim)).find("struct_size"), std::string::npos);
  info.struct_size = sizeof(info);
  ASSERT_EQ(api_->get_info(sim, &info), POSECAST_OK);
  EXPECT_STREQ(api_->last_error(sim), "");
  EXPECT_EQ(info.width, 176);
  EXPECT_EQ(info.height, 144);
  EXPECT_EQ(info.sequence_count, 2);
  EXPECT_EQ(info.frame_count, 6);
  EXPECT_EQ(info.seed, 11u);

  EXPECT_EQ(api_->set_sequence(sim, 2), POSECAST_ERROR_INVALID_ARGUMENT);
  EXPECT_EQ(api_->set_sequence(sim, -1), POSECAST_ERROR_INVALID_ARGUMENT);
  EXPECT_EQ(api_->set_frame(sim, 6), POSECAST_ERROR_INVALID_ARGUMENT);
  EXPECT_NE(std::string(api_->last_error(sim)).find("frame 6"), std::string::npos);
  EXPECT_EQ(api_->set_frame(sim, -1), POSECAST_ERROR_INVALID_ARGUMENT);
  EXPECT_EQ(api_->set_time(sim, -0.1), POSECAST_ERROR_INVALID_ARGUMENT);
  EXPECT_EQ(api_->set_time(sim, NAN), POSECAST_ERROR_INVALID_ARGUMENT);
  EXPECT_EQ(api_->set_time(sim, INFINITY), POSECAST_ERROR_INVALID_ARGUMENT);
  EXPECT_EQ(api_->set_time(sim, 1e300), POSECAST_ERROR_INVALID_ARGUMENT);

  posecast_pose pose{};
  pose.struct_size = sizeof(pose);
  EXPECT_EQ(api_->set_sensor_pose(sim, &pose), POSECAST_ERROR_INVALID_ARGUMENT);  // R = 0
  const double flip[9] = {1, 0, 0, 0, 1, 0, 0, 0, -1};
  std::memcpy(pose.R, flip, sizeof(flip));
  EXPECT_EQ(api_->set_sensor_pose(sim, &pose), POSECAST_ERROR_INVALID_ARGUMENT);
  EXPECT_NE(std::string(api_->last_error(sim)).find("reflection"), std::string::npos);
  pose.R[8] = 1;
  pose.centre[1] = NAN;
  EXPECT_EQ(api_->set_sensor_pose(sim, &pose), POSECAST_ERROR_INVALID_ARGUMENT);
  pose.centre[1] = 0;
  pose.struct_size = 12;
  EXPECT_EQ(api_->set_sensor_pose(sim, &pose), POSECAST_ERROR_INVALID_ARGUMENT);

  Buffers b(176 * 144);
  // shorter than ABI 1.0's frame (which ends at occluded_fraction)
  b.frame.struct_size = offsetof(posecast_frame, occlusion_mask) - 8;
  EXPECT_EQ(api_->render(sim, &b.frame), POSECAST_ERROR_INVALID_ARGUMENT);
  b.frame.struct_size = sizeof(posecast_frame);
  b.frame.pixel_capacity = 176 * 144 - 1;
  b.depth[176 * 144 - 1] = 42;
  EXPECT_EQ(api_->render(sim, &b.frame), POSECAST_ERROR_BUFFER_TOO_SMALL);
  EXPECT_NE(std::string(api_->last_error(sim)).find("25344"), std::string::npos);
  EXPECT_EQ(b.depth[176 * 144 - 1], 42);  // nothing written
  EXPECT_STREQ(api_->status_name(POSECAST_ERROR_BUFFER_TOO_SMALL), "buffer too small");
  EXPECT_STREQ(api_->status_name(-7), "unknown status");

  // a frame with every buffer NULL and no capacity renders the ground truth alone
  posecast_frame truth_only{};
  truth_only.struct_size = sizeof(truth_only);
  EXPECT_EQ(api_->render(sim, &truth_only), POSECAST_OK) << api_->last_error(sim);
  EXPECT_EQ(truth_only.width, 176);
  EXPECT_GT(truth_only.joints_camera_m[2], 1.5);  // the head is in front of the camera
  api_->destroy(sim);
}

// renders frames of a sequence through the ABI and directly; the bytes must agree
// ABI 1.2 appends each sequence's body, clip and sensor indices and its preset to the info; a
// host of ABI 1.0 / 1.1 passes the shorter struct and nothing is written past it
TEST_F(Plugin, InfoNamesEachSequencesScenarioEntriesAndSparesOlderHostsStructs) {
  posecast_instance* sim = Create({{"scenario_yaml", kYaml}});
  ASSERT_NE(sim, nullptr);
  auto scenario = ParseScenario(kYaml, "scenario_yaml");
  ASSERT_TRUE(scenario.ok());
  auto direct = Simulation::Create(*scenario);
  ASSERT_TRUE(direct.ok()) << direct.status().ToString();
  const auto& sequences = (*direct)->sequences();
  ASSERT_EQ(sequences.size(), 2u);
  for (int q = 0; q < 2; ++q) {
    ASSERT_EQ(api_->set_sequence(sim, q), POSECAST_OK);
    posecast_instance_info info;
    std::memset(&info, 0, sizeof info);
    info.struct_size = sizeof info;
    ASSERT_EQ(api_->get_info(sim, &info), POSECAST_OK) << api_->last_error(sim);
    EXPECT_EQ(info.body_index, sequences[q].body);
    EXPECT_EQ(info.clip_index, sequences[q].clip);
    EXPECT_EQ(info.sensor_index, sequences[q].sensor);
    EXPECT_STREQ(info.sensor_preset, (*direct)->preset(q).name.c_str());
    EXPECT_STREQ(info.sequence_name, sequences[q].name.c_str());
  }
  EXPECT_EQ(sequences[1].sensor, 1);  // one clip seen by two sensors
  // an ABI 1.1 host's struct ends at `action`
  const size_t old_size = offsetof(posecast_instance_info, body_index);
  std::vector<unsigned char> bytes(sizeof(posecast_instance_info) + 16, 0xAB);
  auto* old = reinterpret_cast<posecast_instance_info*>(bytes.data());
  old->struct_size = static_cast<uint32_t>(old_size);
  ASSERT_EQ(api_->get_info(sim, old), POSECAST_OK) << api_->last_error(sim);
  EXPECT_EQ(old->width, 176);
  for (size_t i = old_size; i < bytes.size(); ++i) ASSERT_EQ(bytes[i], 0xAB) << "byte " << i;
  // shorter than ABI 1.0 is refused
  old->struct_size = static_cast<uint32_t>(old_size - 1);
  EXPECT_EQ(api_->get_info(sim, old), POSECAST_ERROR_INVALID_ARGUMENT);
  api_->destroy(sim);
}

TEST_F(Plugin, FramesAreByteIdenticalToTheSimulation) {
  posecast_instance* sim = Create({{"scenario_yaml", kYaml}, {"sequence", "1"}, {"seed", "99"}});
  ASSERT_NE(sim, nullptr);
  auto scenario = ParseScenario(kYaml, "scenario_yaml");
  ASSERT_TRUE(scenario.ok()) << scenario.status().ToString();
  SimulationOptions options;
  options.seed = 99;
  auto direct = Simulation::Create(*scenario, options);
  ASSERT_TRUE(direct.ok()) << direct.status().ToString();
  const size_t n = 176 * 144;
  for (int f : {0, 3, 5}) {
    Buffers b(n);
    ASSERT_EQ(api_->set_frame(sim, f), POSECAST_OK);
    ASSERT_EQ(api_->render(sim, &b.frame), POSECAST_OK) << api_->last_error(sim);
    auto d = (*direct)->RenderFrame(1, f);
    ASSERT_TRUE(d.ok()) << d.status().ToString();
    ASSERT_EQ(d->depth.pixel_count(), n);
    EXPECT_EQ(std::memcmp(b.depth.data(), d->depth.depth_m.data(), n * 4), 0) << f;
    EXPECT_EQ(std::memcmp(b.range.data(), d->depth.range_m.data(), n * 4), 0) << f;
    EXPECT_EQ(std::memcmp(b.amplitude.data(), d->depth.amplitude.data(), n * 4), 0) << f;
    EXPECT_EQ(b.valid, d->depth.valid) << f;
    EXPECT_EQ(b.parts, d->depth.body_part) << f;
    EXPECT_EQ(b.hits, d->depth.hit_kind) << f;
    EXPECT_EQ(std::memcmp(b.ideal.data(), d->ideal.depth_m.data(), n * 4), 0) << f;
    EXPECT_EQ(b.ideal_parts, d->ideal.body_part) << f;
    EXPECT_EQ(b.frame.frame, f);
    EXPECT_DOUBLE_EQ(b.frame.time_s, d->time_s);
    EXPECT_DOUBLE_EQ(b.frame.occluded_fraction, d->occluded_fraction);
    for (int j = 0; j < POSECAST_JOINT_COUNT; ++j) {
      for (int a = 0; a < 3; ++a) {
        EXPECT_EQ(b.frame.joints_world_m[3 * j + a], d->joints_world[j][a]);
        EXPECT_EQ(b.frame.joints_camera_m[3 * j + a], d->joints_camera[j][a]);
      }
      EXPECT_EQ(b.frame.joint_visible[j], d->joint_visible[j] ? 1 : 0);
    }
    for (int r = 0; r < 3; ++r) {
      EXPECT_EQ(b.frame.camera_pose.centre[r], d->camera.pose.centre[r]);
      for (int c = 0; c < 3; ++c)
        EXPECT_EQ(b.frame.camera_pose.R[3 * r + c], d->camera.pose.R(r, c));
    }
    // joints in the camera frame are R (X - C) of the world joints
    const Eigen::Vector3d head = d->camera.pose.WorldToCamera(d->joints_world[0]);
    EXPECT_NEAR(b.frame.joints_camera_m[0], head.x(), 1e-12);
  }

  // an explicit pose renders what RenderAt renders with that pose; NULL gives the trajectory back
  const CameraPose pose = CameraPose::LookAt({1.5, -2.0, 1.2}, {0, 0, 0.9});
  posecast_pose abi_pose{};
  abi_pose.struct_size = sizeof(abi_pose);
  for (int r = 0; r < 3; ++r) {
    abi_pose.centre[r] = pose.centre[r];
    for (int c = 0; c < 3; ++c) abi_pose.R[3 * r + c] = pose.R(r, c);
  }
  ASSERT_EQ(api_->set_sensor_pose(sim, &abi_pose), POSECAST_OK) << api_->last_error(sim);
  ASSERT_EQ(api_->set_time(sim, 0.1), POSECAST_OK);
  Buffers posed(n);
  ASSERT_EQ(api_->render(sim, &posed.frame), POSECAST_OK) << api_->last_error(sim);
  auto d = (*direct)->RenderAt(1, 0.1, &pose, 3);  // noise stream floor(0.1 * 25 + 0.5) = 3
  ASSERT_TRUE(d.ok());
  EXPECT_EQ(std::memcmp(posed.depth.data(), d->depth.depth_m.data(), n * 4), 0);
  EXPECT_EQ(posed.frame.camera_pose.centre[0], 1.5);
  ASSERT_EQ(api_->set_sensor_pose(sim, nullptr), POSECAST_OK);
  ASSERT_EQ(api_->set_frame(sim, 2), POSECAST_OK);
  ASSERT_EQ(api_->render(sim, &posed.frame), POSECAST_OK);
  auto on_path = (*direct)->RenderFrame(1, 2);
  ASSERT_TRUE(on_path.ok());
  EXPECT_EQ(std::memcmp(posed.depth.data(), on_path->depth.depth_m.data(), n * 4), 0);
  api_->destroy(sim);
}

// set_time at both ends: below 0, NaN and infinity are refused with a message and leave the
// time as it was; past the last frame (and the clip's end) the clip holds its last pose while
// the orbiting sensor goes on.
TEST_F(Plugin, SetTimeRejectsTimesBeforeZeroAndClampsTheClipPastItsEnd) {
  posecast_instance* sim = Create({{"scenario_yaml", kYaml}, {"sequence", "1"}});
  ASSERT_NE(sim, nullptr);
  const size_t n = 176 * 144;
  auto render_at = [&](double t, Buffers* b) {
    ASSERT_EQ(api_->set_time(sim, t), POSECAST_OK) << api_->last_error(sim);
    ASSERT_EQ(api_->render(sim, &b->frame), POSECAST_OK) << api_->last_error(sim);
  };
  Buffers at_02(n);
  render_at(0.2, &at_02);
  for (double bad : {-0.1, -1e-9, double(NAN), double(INFINITY), -double(INFINITY), 1e300}) {
    EXPECT_EQ(api_->set_time(sim, bad), POSECAST_ERROR_INVALID_ARGUMENT) << bad;
    const std::string message = api_->last_error(sim);
    EXPECT_NE(message.find("time_s must be finite and in [0, "), std::string::npos) << message;
    EXPECT_NE(message.find("got "), std::string::npos) << message;
  }
  // the refused calls changed nothing: the frame is time 0.2's, byte for byte
  Buffers again(n);
  ASSERT_EQ(api_->render(sim, &again.frame), POSECAST_OK) << api_->last_error(sim);
  EXPECT_EQ(std::memcmp(again.depth.data(), at_02.depth.data(), n * 4), 0);
  // t = 0 is the first frame's time
  Buffers at_0(n);
  render_at(0.0, &at_0);
  EXPECT_NE(std::memcmp(at_0.joints_world(), at_02.joints_world(), 45 * 8), 0);
  // the sequence has 6 frames (0.2 s), the clip some seconds: 500 s and 1000 s are both past
  // the clip's end, so the person stands in its last pose, while the sensor has moved on
  Buffers late(n), later(n);
  render_at(500.0, &late);
  render_at(1000.0, &later);
  for (int i = 0; i < 45; ++i)
    EXPECT_EQ(late.frame.joints_world_m[i], later.frame.joints_world_m[i]) << i;
  EXPECT_NE(std::memcmp(late.joints_world(), at_02.joints_world(), 45 * 8), 0);
  double moved = 0;
  for (int r = 0; r < 3; ++r)
    moved = std::max(
        moved, std::abs(late.frame.camera_pose.centre[r] - later.frame.camera_pose.centre[r]));
  EXPECT_GT(moved, 0.1);
  // the last noise stream INT32_MAX is still a time; one frame past it is refused
  const double last = (static_cast<double>(INT32_MAX) - 0.5) / 25.0;
  EXPECT_EQ(api_->set_time(sim, last), POSECAST_OK) << api_->last_error(sim);
  EXPECT_EQ(api_->set_time(sim, last + 1.0 / 25), POSECAST_ERROR_INVALID_ARGUMENT);
  api_->destroy(sim);
}

TEST_F(Plugin, TwoInstancesOnTwoThreadsMatchOneAfterTheOther) {
  const size_t n = 176 * 144;
  auto run = [&](int sequence, std::vector<float>* out) {
    posecast_instance* sim = Create({{"scenario_yaml", kYaml},
                                     {"sequence", std::to_string(sequence).c_str()},
                                     {"threads", "1"}});
    ASSERT_NE(sim, nullptr);
    for (int f = 0; f < 4; ++f) {
      Buffers b(n);
      ASSERT_EQ(api_->set_frame(sim, f), POSECAST_OK);
      ASSERT_EQ(api_->render(sim, &b.frame), POSECAST_OK) << api_->last_error(sim);
      out->insert(out->end(), b.depth.begin(), b.depth.end());
    }
    api_->destroy(sim);
  };
  std::vector<float> serial0, serial1, threaded0, threaded1;
  run(0, &serial0);
  run(1, &serial1);
  std::thread t0([&] { run(0, &threaded0); });
  std::thread t1([&] { run(1, &threaded1); });
  t0.join();
  t1.join();
  ASSERT_EQ(serial0.size(), 4 * n);
  EXPECT_EQ(std::memcmp(serial0.data(), threaded0.data(), serial0.size() * 4), 0);
  EXPECT_EQ(std::memcmp(serial1.data(), threaded1.data(), serial1.size() * 4), 0);
  EXPECT_NE(std::memcmp(serial0.data(), serial1.data(), serial0.size() * 4), 0);
}

TEST_F(Plugin, ConfigurationChangesTheFrames) {
  // a narrower field of view through sensor.* and noise off through `noise`
  posecast_instance* narrow = Create({{"scenario_yaml", kYaml},
                                      {"sensor.width", "88"},
                                      {"sensor.height", "72"},
                                      {"noise", "false"}});
  ASSERT_NE(narrow, nullptr);
  posecast_instance_info info{};
  info.struct_size = sizeof(info);
  ASSERT_EQ(api_->get_info(narrow, &info), POSECAST_OK);
  EXPECT_EQ(info.width, 88);
  EXPECT_EQ(info.height, 72);
  Buffers b(88 * 72);
  ASSERT_EQ(api_->render(narrow, &b.frame), POSECAST_OK) << api_->last_error(narrow);
  // without noise the reported depth is the ideal depth quantised to 0.3 mm
  int compared = 0;
  for (size_t i = 0; i < b.depth.size(); ++i) {
    if (!b.valid[i] || b.ideal_hits[i] == 0) continue;
    EXPECT_NEAR(b.depth[i], b.ideal[i], 0.0002) << i;
    ++compared;
  }
  EXPECT_GT(compared, 300);
  api_->destroy(narrow);
}

TEST(Loader, SearchesTheEnvironmentThenRefusesMismatchedAbis) {
  posecast_loaded_plugin p{};
  char message[4096];
  // NULL out and a missing explicit file
  EXPECT_EQ(posecast_plugin_load(nullptr, nullptr, POSECAST_PLUGIN_ABI_VERSION, nullptr, message,
                                 sizeof(message)),
            POSECAST_ERROR_INVALID_ARGUMENT);
  EXPECT_EQ(posecast_plugin_load("no/such/libposecast_plugin.so", nullptr,
                                 POSECAST_PLUGIN_ABI_VERSION, &p, message, sizeof(message)),
            POSECAST_ERROR_NOT_FOUND);
  EXPECT_NE(std::string(message).find("no/such"), std::string::npos);
  // a library without the query symbol
  EXPECT_EQ(posecast_plugin_load(FAKE_PLUGIN_DIR "/libfake_no_symbol.so", nullptr,
                                 POSECAST_PLUGIN_ABI_VERSION, &p, message, sizeof(message)),
            POSECAST_ERROR_UNSUPPORTED);
  EXPECT_NE(std::string(message).find("not a posecast plug-in"), std::string::npos) << message;
  // another major, a newer minor, a table too short for its version
  struct Case {
    const char* file;
    const char* expected;
  } cases[] = {{"libfake_major2.so", "another major version"},
               {"libfake_minor9.so", "is newer than the host's 1.5"},
               {"libfake_short.so", "shorter than ABI 1.0"}};
  for (const Case& c : cases) {
    const std::string file = std::string(FAKE_PLUGIN_DIR) + "/" + c.file;
    EXPECT_EQ(posecast_plugin_load(file.c_str(), nullptr, POSECAST_PLUGIN_ABI_VERSION, &p, message,
                                   sizeof(message)),
              POSECAST_ERROR_UNSUPPORTED);
    EXPECT_NE(std::string(message).find(c.expected), std::string::npos) << message;
    EXPECT_EQ(p.api, nullptr);
  }
  // the real plug-in refuses a host of another major
  EXPECT_EQ(
      posecast_plugin_load(POSECAST_PLUGIN_FILE, nullptr, 2u << 16, &p, message, sizeof(message)),
      POSECAST_ERROR_UNSUPPORTED);
  EXPECT_NE(std::string(message).find("refused host ABI 2.0"), std::string::npos) << message;

  // POSECAST_PLUGIN_PATH: a missing folder is skipped, a folder holding the plug-in is used
  const std::string dir = std::string(POSECAST_PLUGIN_FILE)
                              .substr(0, std::string(POSECAST_PLUGIN_FILE).find_last_of('/'));
  setenv("POSECAST_PLUGIN_PATH", ("/nonexistent-posecast-dir:" + dir).c_str(), 1);
  ASSERT_EQ(posecast_plugin_load(nullptr, nullptr, POSECAST_PLUGIN_ABI_VERSION, &p, message,
                                 sizeof(message)),
            POSECAST_OK)
      << message;
  EXPECT_NE(std::string(message).find(dir), std::string::npos) << message;
  posecast_plugin_unload(&p);
  // the environment comes before the host's folders: a rejected copy there is an error
  setenv("POSECAST_PLUGIN_PATH", FAKE_PLUGIN_DIR "/libfake_major2.so", 1);
  EXPECT_EQ(posecast_plugin_load(nullptr, dir.c_str(), POSECAST_PLUGIN_ABI_VERSION, &p, message,
                                 sizeof(message)),
            POSECAST_ERROR_UNSUPPORTED);
  EXPECT_NE(std::string(message).find("POSECAST_PLUGIN_PATH"), std::string::npos) << message;
  // nothing in the environment: the host's folders
  setenv("POSECAST_PLUGIN_PATH", "", 1);
  ASSERT_EQ(posecast_plugin_load(nullptr, dir.c_str(), POSECAST_PLUGIN_ABI_VERSION, &p, message,
                                 sizeof(message)),
            POSECAST_OK)
      << message;
  posecast_plugin_unload(&p);
  posecast_plugin_unload(&p);  // twice is a no-op
  unsetenv("POSECAST_PLUGIN_PATH");
}

}  // namespace
}  // namespace posecast
