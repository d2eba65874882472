#include "posecast/scenarios/scenario.h"

#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>

namespace posecast {
namespace {

// a small valid scenario; tests replace pieces of it
const char* kMinimal = R"(schema_version: 1
name: tiny
seed: 7
bodies:
  - name: male
    file: bodies/quaternius-human-male.glb
clips:
  - file: mocap/cmu-3dsmax/131_01.bvh
    action: walk
sensors:
  - name: front
    preset: sr4000
    pose: {position: [0, -2.5, 1], look_at: [0, 0, 1]}
)";

StatusOr<Scenario> Parse(const std::string& text) { return ParseScenario(text, "test.yaml"); }

std::string ErrorOf(const std::string& text) {
  auto s = Parse(text);
  EXPECT_FALSE(s.ok()) << "parsed although it should not:\n" << text;
  return s.ok() ? std::string() : s.status().message();
}

TEST(ScenarioTest, ParsesMinimalWithDefaults) {
  auto s = Parse(kMinimal);
  ASSERT_TRUE(s.ok()) << s.status().ToString();
  EXPECT_EQ(s->name, "tiny");
  EXPECT_EQ(s->seed, 7u);
  EXPECT_FALSE(s->fps.has_value());
  EXPECT_FALSE(s->frames.has_value());
  ASSERT_EQ(s->bodies.size(), 1u);
  EXPECT_EQ(s->bodies[0].line, 5);
  EXPECT_TRUE(std::filesystem::is_regular_file(s->bodies[0].file)) << s->bodies[0].file;
  ASSERT_EQ(s->clips.size(), 1u);
  EXPECT_EQ(s->clips[0].action, "walk");
  EXPECT_EQ(s->clips[0].body, "");
  EXPECT_EQ(s->clips[0].start_s, 0);
  EXPECT_FALSE(s->clips[0].end_s.has_value());
  ASSERT_EQ(s->sensors.size(), 1u);
  EXPECT_EQ(s->sensors[0].preset, "sr4000");
  EXPECT_EQ(s->sensors[0].trajectory.type(), SensorTrajectory::Type::kFixed);
  EXPECT_NEAR((s->sensors[0].trajectory.PoseAt(0).centre - Eigen::Vector3d(0, -2.5, 1)).norm(), 0,
              1e-12);
  EXPECT_TRUE(s->noise.enabled);
  EXPECT_TRUE(s->noise.effects.empty());
  EXPECT_TRUE(s->outputs.depth_png && s->outputs.itop_h5 && s->outputs.joints_csv);
  EXPECT_FALSE(s->outputs.cloud_pcd || s->outputs.previews);
  EXPECT_EQ(s->text_hash, ScenarioTextHash(kMinimal));
  EXPECT_EQ(s->text_hash.size(), 16u);
}

TEST(ScenarioTest, ParsesEverySection) {
  const std::string text = std::string(kMinimal) + R"(fps: 25
frames: 40
noise:
  enabled: false
  axial: {sigma_scale: 1.5, enabled: true}
  dropouts: 0.01
  wiggling: false
occluders:
  - {type: box, name: crate, position: [0, -1, 0.4], size_m: [0.5, 0.4, 0.8], yaw_deg: 30}
  - {type: plane, position: [0.3, -1.2, 1], size_m: [1, 2], normal: [0, -2, 0]}
  - {type: mesh, file: bodies/cesium-man.glb, scale: 0.5}
random_occluders: {count: 3, target_fraction: 0.4, seed_offset: 9, size_range_m: [0.1, 0.3]}
outputs: {cloud_pcd: true, itop_h5: false}
)";
  auto s = Parse(text);
  ASSERT_TRUE(s.ok()) << s.status().ToString();
  EXPECT_EQ(*s->fps, 25);
  EXPECT_EQ(*s->frames, 40);
  EXPECT_FALSE(s->noise.enabled);
  ASSERT_EQ(s->noise.effects.count("axial.sigma_scale"), 1u);
  EXPECT_EQ(s->noise.effects.at("axial.sigma_scale").value, "1.5");
  EXPECT_EQ(s->noise.effects.at("dropouts").value, "0.01");
  EXPECT_EQ(s->noise.effects.at("dropouts").line, 19);
  EXPECT_EQ(s->noise.effects.at("dropouts").column, 3);
  EXPECT_EQ(s->noise.effects.at("wiggling").value, "false");
  ASSERT_EQ(s->occluders.size(), 3u);
  EXPECT_EQ(s->occluders[0].type, OccluderType::kBox);
  EXPECT_EQ(s->occluders[0].name, "crate");
  EXPECT_DOUBLE_EQ(s->occluders[0].size_m.z(), 0.8);
  EXPECT_DOUBLE_EQ(s->occluders[0].yaw_deg, 30);
  EXPECT_EQ(s->occluders[1].type, OccluderType::kPlane);
  EXPECT_NEAR((s->occluders[1].normal - Eigen::Vector3d(0, -1, 0)).norm(), 0, 1e-12);
  EXPECT_EQ(s->occluders[2].type, OccluderType::kMesh);
  EXPECT_DOUBLE_EQ(s->occluders[2].scale, 0.5);
  ASSERT_TRUE(s->random_occluders.has_value());
  EXPECT_EQ(s->random_occluders->count, 3);
  EXPECT_EQ(s->random_occluders->seed_offset, 9u);
  EXPECT_DOUBLE_EQ(s->random_occluders->size_max_m, 0.3);
  EXPECT_TRUE(s->outputs.cloud_pcd);
  EXPECT_FALSE(s->outputs.itop_h5);
  EXPECT_TRUE(s->outputs.depth_png);
}

TEST(ScenarioTest, ParsesTrajectoriesAndOverrides) {
  const std::string text = R"(schema_version: 1
name: moving
bodies: [{name: a, file: bodies/quaternius-human-female.glb}]
clips: [{file: mocap/cmu-iclone/002_01.bvh, action: walk, body: a, start_s: 1, end_s: 2.5}]
sensors:
  - name: orbiting
    preset: sr4000
    overrides: {integration_time_us: 2000, modulation_mhz: 30, mode: fast}
    trajectory: {type: orbit, centre: [0, 0, 1], radius_m: 2, speed_deg_s: 45, direction: cw}
  - name: path
    preset: kinect2
    trajectory:
      type: waypoints
      waypoints:
        - {time_s: 0, position: [0, -3, 1], look_at: [0, 0, 1]}
        - {time_s: 2, position: [3, 0, 1], orientation: [1, 0, 0, 0]}
  - name: still
    preset: sr4000
    trajectory: {type: fixed, position: [1, 1, 1], look_at: [0, 0, 1]}
)";
  auto s = Parse(text);
  ASSERT_TRUE(s.ok()) << s.status().ToString();
  EXPECT_EQ(s->clips[0].body, "a");
  EXPECT_DOUBLE_EQ(*s->clips[0].end_s, 2.5);
  const ScenarioSensor& orbit = s->sensors[0];
  EXPECT_EQ(orbit.overrides.at("integration_time_us").value, "2000");
  EXPECT_EQ(orbit.overrides.at("mode").value, "fast");
  EXPECT_EQ(orbit.overrides.at("modulation_mhz").line, 8);
  EXPECT_EQ(orbit.trajectory.type(), SensorTrajectory::Type::kOrbit);
  EXPECT_EQ(orbit.trajectory.orbit_direction(), SensorTrajectory::Direction::kClockwise);
  EXPECT_DOUBLE_EQ(orbit.trajectory.orbit_height_m(), 1.0);  // default: the centre's height
  // default start -90 degrees: on the -Y side of the centre at t = 0
  EXPECT_NEAR((orbit.trajectory.PoseAt(0).centre - Eigen::Vector3d(0, -2, 1)).norm(), 0, 1e-12);
  EXPECT_EQ(s->sensors[1].trajectory.type(), SensorTrajectory::Type::kWaypoints);
  EXPECT_EQ(s->sensors[1].trajectory.waypoints().size(), 2u);
  EXPECT_EQ(s->sensors[2].trajectory.type(), SensorTrajectory::Type::kFixed);
}

TEST(ScenarioTest, DefaultScenarioParses) {
  const std::string yaml = DefaultScenarioYaml();
  EXPECT_NE(yaml.find("schema_version: 1"), std::string::npos);
  auto s = DefaultScenario();
  ASSERT_TRUE(s.ok()) << s.status().ToString();
  EXPECT_EQ(s->bodies.size(), 2u);
  EXPECT_EQ(s->clips.size(), 11u);
  ASSERT_EQ(s->sensors.size(), 1u);
  EXPECT_EQ(s->sensors[0].preset, "sr4000");
  const CameraPose pose = s->sensors[0].trajectory.PoseAt(0);
  EXPECT_NEAR(pose.centre.z(), 1.0, 1e-9);
  // 3 m: the SR4000's vertical field of view needs it to see a 1.8 m person whole; the sensor
  // keeps that station relative to the person
  EXPECT_NEAR(Eigen::Vector2d(pose.centre.x(), pose.centre.y()).norm(), 3.0, 1e-9);
  EXPECT_TRUE(s->sensors[0].follow);
  EXPECT_TRUE(s->noise.enabled);
  EXPECT_EQ(s->noise.effects.size(), ScenarioNoiseEffects().size());
  int walks = 0;
  for (const auto& c : s->clips) walks += c.action == "walk";
  EXPECT_EQ(walks, 4);
  EXPECT_EQ(s->clips[4].action, "climb-sit");
}

TEST(ScenarioTest, LoadScenarioResolvesAgainstItsFolder) {
  const auto dir = std::filesystem::temp_directory_path() / "posecast_scenario_test";
  std::filesystem::create_directories(dir);
  { std::ofstream(dir / "my.bvh") << "HIERARCHY\n"; }
  std::string text = kMinimal;
  text.replace(text.find("mocap/cmu-3dsmax/131_01.bvh"), 27, "my.bvh");
  { std::ofstream(dir / "s.yaml") << text; }
  auto s = LoadScenario((dir / "s.yaml").string());
  ASSERT_TRUE(s.ok()) << s.status().ToString();
  EXPECT_EQ(std::filesystem::path(s->clips[0].file), dir / "my.bvh");
  EXPECT_FALSE(LoadScenario((dir / "absent.yaml").string()).ok());
  std::filesystem::remove_all(dir);
}

TEST(ScenarioTest, AFolderIsRefusedByName) {
  const auto dir = std::filesystem::temp_directory_path() / "posecast_scenario_folder_test";
  std::filesystem::create_directories(dir);
  const auto s = LoadScenario(dir.string());
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.status().message(),
            dir.string() + ": is a directory, expected a regular scenario file");
  std::filesystem::remove_all(dir);
}

TEST(ScenarioErrorTest, ControlCharactersInKeysAndValuesAreEscaped) {
  // an escape sequence and a carriage return in a key, a bell in a value (YAML's escapes)
  auto s = ParseScenario(std::string(kMinimal) + "\"col\\e[2Jour\\r\": red\n", "s.yaml");
  ASSERT_FALSE(s.ok());
  const std::string m = s.status().message();
  EXPECT_NE(m.find("'col\\x1b[2Jour\\r' is not a known key"), std::string::npos) << m;
  for (char c : m) EXPECT_FALSE(static_cast<unsigned char>(c) < 0x20 || c == 0x7f) << m;
  std::string text = kMinimal;
  text.replace(text.find("seed: 7"), 7, "seed: \"4\\a2\"");
  s = ParseScenario(text, "s.yaml");
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.status().message().find("\\x07"), std::string::npos) << s.status().message();
  for (char c : s.status().message()) EXPECT_FALSE(static_cast<unsigned char>(c) < 0x20);
}

TEST(ScenarioErrorTest, UnknownKeyNamesLineAndColumn) {
  const std::string text = std::string(kMinimal) + "colour: red\n";
  EXPECT_EQ(ErrorOf(text).rfind("test.yaml:14:1: 'colour' is not a known key", 0), 0u)
      << ErrorOf(text);
  // nested: an unknown key in a sensor's pose at line 13, column 36
  std::string nested = kMinimal;
  nested.replace(nested.find("look_at"), 7, "lookat");
  EXPECT_EQ(
      ErrorOf(nested).rfind("test.yaml:13:36: 'sensors[0].pose.lookat' is not a known key", 0), 0u)
      << ErrorOf(nested);
}

TEST(ScenarioErrorTest, WrongTypes) {
  std::string t = kMinimal;
  t.replace(t.find("seed: 7"), 7, "seed: seven");
  EXPECT_NE(ErrorOf(t).find("test.yaml:3:7: 'seed' must be an integer"), std::string::npos)
      << ErrorOf(t);
  EXPECT_NE(ErrorOf(std::string(kMinimal) + "fps: [25]\n").find("'fps' must be a number"),
            std::string::npos);
  EXPECT_NE(ErrorOf(std::string(kMinimal) + "outputs: {depth_png: 1}\n")
                .find("'outputs.depth_png' must be true or false"),
            std::string::npos);
  std::string pos = kMinimal;
  pos.replace(pos.find("[0, -2.5, 1]"), 12, "[0, -2.5]");
  EXPECT_NE(ErrorOf(pos).find("'sensors[0].pose.position' must be a list of 3 numbers"),
            std::string::npos)
      << ErrorOf(pos);
  EXPECT_NE(ErrorOf(std::string(kMinimal) + "noise: {axial: strong}\n")
                .find("'noise.axial' must be true, false or a number"),
            std::string::npos);
  EXPECT_NE(ErrorOf(std::string(kMinimal) + "bodies: 3\n").find("appears more than once"),
            std::string::npos);
}

TEST(ScenarioErrorTest, OutOfRangeValues) {
  EXPECT_NE(ErrorOf(std::string(kMinimal) + "fps: 0\n").find("test.yaml:14:6: 'fps' must be in (0"),
            std::string::npos)
      << ErrorOf(std::string(kMinimal) + "fps: 0\n");
  EXPECT_NE(ErrorOf(std::string(kMinimal) + "frames: -3\n").find("'frames' must be in [1"),
            std::string::npos);
  std::string clip = kMinimal;
  clip.replace(clip.find("action: walk"), 12, "action: walk\n    start_s: 2\n    end_s: 1");
  EXPECT_NE(ErrorOf(clip).find("'clips[0].end_s' must be in (2"), std::string::npos)
      << ErrorOf(clip);
  EXPECT_NE(ErrorOf(std::string(kMinimal) +
                    "occluders: [{type: box, position: [0, 0, 0], size_m: [1, 0, 1]}]\n")
                .find("'occluders[0].size_m[1]' must be a positive number"),
            std::string::npos);
  EXPECT_NE(ErrorOf(std::string(kMinimal) + "random_occluders: {count: 2, target_fraction: 1.5}\n")
                .find("'random_occluders.target_fraction' must be in (0, 1]"),
            std::string::npos);
}

TEST(ScenarioErrorTest, BadSchemaVersion) {
  std::string t = kMinimal;
  t.replace(0, 17, "schema_version: 2");
  EXPECT_EQ(ErrorOf(t).rfind("test.yaml:1:17: 'schema_version' is 2", 0), 0u) << ErrorOf(t);
  EXPECT_NE(ErrorOf(std::string(kMinimal).substr(18)).find("'schema_version' is required"),
            std::string::npos);
}

TEST(ScenarioErrorTest, MissingAndEmptyBodies) {
  std::string none = kMinimal;
  const size_t b = none.find("bodies:"), c = none.find("clips:");
  none.erase(b, c - b);
  EXPECT_NE(ErrorOf(none).find("'bodies' is required"), std::string::npos) << ErrorOf(none);
  std::string empty = none;
  empty.insert(b, "bodies: []\n");
  EXPECT_NE(ErrorOf(empty).find("'bodies' must list at least one entry"), std::string::npos)
      << ErrorOf(empty);
  std::string no_file = kMinimal;
  no_file.replace(no_file.find("    file: bodies/quaternius-human-male.glb\n"), 43, "");
  EXPECT_NE(ErrorOf(no_file).find("'bodies[0].file' is required"), std::string::npos)
      << ErrorOf(no_file);
}

TEST(ScenarioErrorTest, DuplicateNamesAndReferences) {
  std::string dup = kMinimal;
  dup.replace(dup.find("clips:"), 6,
              "  - name: male\n    file: bodies/quaternius-human-female.glb\nclips:");
  EXPECT_NE(ErrorOf(dup).find("test.yaml:7:11: 'bodies[1].name' 'male' is already the name"),
            std::string::npos)
      << ErrorOf(dup);
  std::string ref = kMinimal;
  ref.replace(ref.find("action: walk"), 12, "action: walk\n    body: nobody");
  EXPECT_NE(ErrorOf(ref).find("'clips[0].body' names no body"), std::string::npos);
  const std::string two_sensors = std::string(kMinimal) +
                                  "  - {name: front, preset: sr4000, pose: {position: [1, 0, 1], "
                                  "look_at: [0, 0, 1]}}\n";
  EXPECT_NE(ErrorOf(two_sensors).find("already the name of another sensor"), std::string::npos);
}

TEST(ScenarioErrorTest, SensorPlacement) {
  std::string both = kMinimal;
  both += "    trajectory: {type: orbit, centre: [0, 0, 1], radius_m: 2}\n";
  EXPECT_NE(ErrorOf(both).find("needs exactly one of 'pose' and 'trajectory'"), std::string::npos)
      << ErrorOf(both);
  std::string same = kMinimal;
  same.replace(same.find("look_at: [0, 0, 1]"), 18, "look_at: [0, -2.5, 1]");
  EXPECT_NE(ErrorOf(same).find("must differ from 'position'"), std::string::npos) << ErrorOf(same);
  std::string type = kMinimal;
  type.replace(type.find("pose: {position: [0, -2.5, 1], look_at: [0, 0, 1]}"), 50,
               "trajectory: {type: spiral}");
  EXPECT_NE(ErrorOf(type).find("'sensors[0].trajectory.type' must be fixed, waypoints or orbit"),
            std::string::npos)
      << ErrorOf(type);
  std::string order = kMinimal;
  order.replace(order.find("pose: {position: [0, -2.5, 1], look_at: [0, 0, 1]}"), 50,
                "trajectory: {type: waypoints, waypoints: [{time_s: 1, position: [0, -2, 1], "
                "look_at: [0, 0, 1]}, {time_s: 1, position: [1, -2, 1], look_at: [0, 0, 1]}]}");
  EXPECT_NE(ErrorOf(order).find("waypoints[1].time_s' must be greater"), std::string::npos)
      << ErrorOf(order);
}

TEST(ScenarioErrorTest, MissingFilesAndSyntax) {
  std::string missing = kMinimal;
  missing.replace(missing.find("131_01.bvh"), 10, "999_99.bvh");
  EXPECT_NE(ErrorOf(missing).find("test.yaml:8:11: 'clips[0].file' names a file that does not "
                                  "exist"),
            std::string::npos)
      << ErrorOf(missing);
  const std::string syntax = ErrorOf("schema_version: 1\nname: [unclosed\n");
  EXPECT_EQ(syntax.rfind("test.yaml:", 0), 0u);
  EXPECT_NE(syntax.find("YAML syntax error"), std::string::npos) << syntax;
  EXPECT_NE(ErrorOf("- a\n- b\n").find("must be a YAML map"), std::string::npos);
  EXPECT_NE(ErrorOf("").find("must be a YAML map"), std::string::npos);
}

TEST(ScenarioTest, ResolvesPresetOverridesAndFps) {
  auto s = Parse(kMinimal);
  ASSERT_TRUE(s.ok());
  auto preset = ResolveSensorPreset(*s, s->sensors[0]);
  ASSERT_TRUE(preset.ok()) << preset.status().ToString();
  // no fps in the scenario: the preset's rate
  EXPECT_DOUBLE_EQ(ScenarioFps(*s, *preset), preset->frame_rate_hz);
  s->fps = 12.5;
  EXPECT_DOUBLE_EQ(ScenarioFps(*s, *preset), 12.5);

  std::string over = kMinimal;
  over += "    overrides: {frame_rate_hz: 15}\n";
  auto o = Parse(over);
  ASSERT_TRUE(o.ok()) << o.status().ToString();
  auto p = ResolveSensorPreset(*o, o->sensors[0]);
  ASSERT_TRUE(p.ok()) << p.status().ToString();
  EXPECT_DOUBLE_EQ(p->frame_rate_hz, 15);
  EXPECT_DOUBLE_EQ(ScenarioFps(*o, *p), 15);

  // an unknown override key is reported at its line and column in the scenario
  std::string bad = kMinimal;
  bad += "    overrides: {no_such_key: 1}\n";
  auto b = Parse(bad);
  ASSERT_TRUE(b.ok()) << b.status().ToString();
  auto q = ResolveSensorPreset(*b, b->sensors[0]);
  ASSERT_FALSE(q.ok());
  EXPECT_EQ(q.status().message().rfind("test.yaml:14:17: 'no_such_key' of sensor 'front'", 0), 0u)
      << q.status().message();
  b->sensors[0].preset = "no-such-sensor";
  EXPECT_FALSE(ResolveSensorPreset(*b, b->sensors[0]).ok());
}

// the overrides' map is in key order (cx before width): the size goes first, so that a focal
// length or principal point written beside it is the one the sensor gets
TEST(ScenarioTest, ImageSizeOverridesApplyBeforeTheIntrinsics) {
  std::string text = kMinimal;
  text += "    overrides: {width: 88, height: 72, cx: 40.0}\n";
  auto s = Parse(text);
  ASSERT_TRUE(s.ok()) << s.status().ToString();
  auto plain = LoadSensorPreset("sr4000");
  ASSERT_TRUE(plain.ok());
  auto p = ResolveSensorPreset(*s, s->sensors[0]);
  ASSERT_TRUE(p.ok()) << p.status().ToString();
  EXPECT_EQ(p->intrinsics.width, 88);
  EXPECT_NEAR(p->intrinsics.fx, plain->intrinsics.fx / 2, 1e-9);
  EXPECT_NEAR(p->intrinsics.cx, 40.0, 1e-12);  // as written, not rescaled afterwards
  EXPECT_NEAR(p->intrinsics.cy, 35.5, 1e-12);  // scaled with the height
}

TEST(ScenarioTest, ResolvesNoiseEffectsIntoPresetKeys) {
  std::string text = kMinimal;
  text += R"(    overrides: {noise.anchor_sigma_m: 0.01, noise.wiggling_amplitude_m: 0.002}
noise:
  axial: 0.006
  dropouts: {dropout_amplitude: 0.05}
  quantisation: {depth_step_m: 0.002}
  wiggling: false
  motion_blur: 4
)";
  auto s = Parse(text);
  ASSERT_TRUE(s.ok()) << s.status().ToString();
  auto plain = LoadSensorPreset("sr4000");
  ASSERT_TRUE(plain.ok());
  auto p = ResolveSensorPreset(*s, s->sensors[0]);
  ASSERT_TRUE(p.ok()) << p.status().ToString();
  // the noise map comes after the overrides: its number sets the same key last (the SR4000's
  // shot-noise anchor)
  EXPECT_TRUE(p->noise.axial);
  EXPECT_DOUBLE_EQ(p->noise.anchor_sigma_m, 0.006);
  EXPECT_DOUBLE_EQ(p->noise.wiggling_amplitude_m, 0.002);
  EXPECT_FALSE(p->noise.wiggling);
  // a parameter names noise.<name>, or a top-level key when there is no such noise key
  EXPECT_DOUBLE_EQ(p->noise.dropout_amplitude, 0.05);
  EXPECT_EQ(p->noise.dropout, plain->noise.dropout);
  EXPECT_DOUBLE_EQ(p->depth_step_m, 0.002);
  EXPECT_NE(plain->depth_step_m, 0.002);
  auto k = ScenarioMotionBlurSubframes(*s);
  ASSERT_TRUE(k.ok()) << k.status().ToString();
  EXPECT_EQ(*k, 4);
  auto none = ScenarioMotionBlurSubframes(*Parse(kMinimal));
  ASSERT_TRUE(none.ok());
  EXPECT_EQ(*none, 1);

  // a bad value names the noise entry where it was written and the preset key it sets
  std::string bad = std::string(kMinimal) + "noise:\n  axial: {anchor_sigma_m: 5}\n";
  auto b = Parse(bad);
  ASSERT_TRUE(b.ok()) << b.status().ToString();
  auto q = ResolveSensorPreset(*b, b->sensors[0]);
  ASSERT_FALSE(q.ok());
  EXPECT_EQ(q.status().message(),
            "test.yaml:15:11: 'noise.axial.anchor_sigma_m': 'noise.anchor_sigma_m' must be a "
            "number in (0, 1] m, got '5'");
  // the inverse-amplitude model's key on a shot-noise preset would do nothing: refused
  auto unread = Parse(std::string(kMinimal) + "noise:\n  axial: {sigma_ref_m: 0.005}\n");
  ASSERT_TRUE(unread.ok());
  auto u = ResolveSensorPreset(*unread, unread->sensors[0]);
  ASSERT_FALSE(u.ok());
  EXPECT_NE(u.status().message().find("'noise.sigma_ref_m' is read by axial_model "
                                      "inverse_amplitude"),
            std::string::npos)
      << u.status().message();
  std::string blur = std::string(kMinimal) + "noise:\n  motion_blur: 40\n";
  auto m = ScenarioMotionBlurSubframes(*Parse(blur));
  ASSERT_FALSE(m.ok());
  EXPECT_EQ(m.status().message().rfind("test.yaml:15:3: 'noise.motion_blur': sub-frames", 0), 0u)
      << m.status().message();
}

TEST(ScenarioTest, OverrideErrorsNameTheirOrigin) {
  auto s = Parse(kMinimal);
  ASSERT_TRUE(s.ok()) << s.status().ToString();
  // a value set outside the scenario text (the plug-in's sensor.* keys) is named by its origin
  s->sensors[0].overrides["width"] = ScenarioValue{"0", 0, 0, "config key 'sensor.width'"};
  auto p = ResolveSensorPreset(*s, s->sensors[0]);
  ASSERT_FALSE(p.ok());
  EXPECT_EQ(p.status().message(),
            "config key 'sensor.width': 'width' must be an integer in [1, 16384] pixels, got '0'");
}

TEST(ScenarioTest, TextHashIsStableAndSensitive) {
  EXPECT_EQ(ScenarioTextHash(""), "cbf29ce484222325");   // the FNV-1a 64 offset basis
  EXPECT_EQ(ScenarioTextHash("a"), "af63dc4c8601ec8c");  // published FNV-1a test vector
  EXPECT_NE(ScenarioTextHash("seed: 1"), ScenarioTextHash("seed: 2"));
}

}  // namespace
}  // namespace posecast

namespace posecast {
namespace {

TEST(ScenarioTest, FollowIsABoolean) {
  const std::string base = R"(schema_version: 1
name: f
bodies: [{name: b, file: bodies/cesium-man.glb}]
clips: [{file: mocap/cmu-3dsmax/131_01.bvh, action: walk}]
sensors:
  - name: s
    preset: sr4000
    pose: {position: [0, -3, 1], look_at: [0, 0, 1]}
)";
  auto off = ParseScenario(base, "f.yaml");
  ASSERT_TRUE(off.ok()) << off.status().ToString();
  EXPECT_FALSE(off->sensors[0].follow);
  auto on = ParseScenario(base + "    follow: true\n", "f.yaml");
  ASSERT_TRUE(on.ok()) << on.status().ToString();
  EXPECT_TRUE(on->sensors[0].follow);
  auto bad = ParseScenario(base + "    follow: sometimes\n", "f.yaml");
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.status().message().find("f.yaml:9:13"), std::string::npos)
      << bad.status().message();
}

TEST(ScenarioTest, OccluderMotion) {
  const std::string text = std::string(kMinimal) + R"(occluders:
  - {type: box, position: [0, -1, 0.4], size_m: [0.5, 0.4, 0.8], yaw_deg: 10}
  - type: box
    size_m: [0.5, 0.4, 0.8]
    motion: {velocity_m_s: [0.5, 0, 0]}
    position: [-1, -1, 0.4]
  - type: box
    size_m: [0.5, 0.4, 0.8]
    yaw_deg: 15
    motion:
      waypoints:
        - {time_s: -2, position: [-2, -1, 0.4]}
        - {time_s: 2, position: [2, -1, 0.4]}
  - type: plane
    size_m: [1, 2]
    normal: [0, -1, 0]
    motion:
      waypoints:
        - {time_s: 0, position: [0, -1.5, 1], yaw_deg: 90}
        - {time_s: 4, position: [0, -1.5, 1], yaw_deg: 0}
)";
  auto s = Parse(text);
  ASSERT_TRUE(s.ok()) << s.status().ToString();
  ASSERT_EQ(s->occluders.size(), 4u);
  EXPECT_FALSE(s->occluders[0].moving());
  EXPECT_EQ(s->occluders[0].motion.kind, OccluderMotion::Kind::kStatic);

  const ScenarioOccluder& v = s->occluders[1];
  EXPECT_TRUE(v.moving());
  EXPECT_EQ(v.motion.kind, OccluderMotion::Kind::kVelocity);
  EXPECT_NEAR((v.motion.velocity_m_s - Eigen::Vector3d(0.5, 0, 0)).norm(), 0, 1e-15);
  EXPECT_EQ(v.motion.line, 18);

  // the path gives the position at t = 0 (half way), the written yaw stays
  const ScenarioOccluder& w = s->occluders[2];
  EXPECT_EQ(w.motion.kind, OccluderMotion::Kind::kWaypoints);
  ASSERT_EQ(w.motion.waypoints.size(), 2u);
  EXPECT_FALSE(w.motion.waypoint_yaw);
  EXPECT_DOUBLE_EQ(w.motion.waypoints[1].time_s, 2);
  EXPECT_NEAR((w.position - Eigen::Vector3d(0, -1, 0.4)).norm(), 0, 1e-12);
  EXPECT_DOUBLE_EQ(w.yaw_deg, 15);

  // a plane's normal is written for yaw 0 and starts turned by the path's first yaw
  const ScenarioOccluder& p = s->occluders[3];
  EXPECT_TRUE(p.motion.waypoint_yaw);
  EXPECT_DOUBLE_EQ(p.motion.waypoints[0].yaw_deg, 90);
  EXPECT_NEAR((p.position - Eigen::Vector3d(0, -1.5, 1)).norm(), 0, 1e-12);
  EXPECT_NEAR((p.normal - Eigen::Vector3d(1, 0, 0)).norm(), 0, 1e-12);
}

TEST(ScenarioErrorTest, OccluderMotion) {
  const std::string box = std::string(kMinimal) +
                          "occluders:\n"
                          "  - {type: box, position: [0, 0, 0.5], size_m: [1, 1, 1]}\n"
                          "  - type: box\n"
                          "    size_m: [1, 1, 1]\n";
  auto error = [&](const std::string& rest) { return ErrorOf(box + rest); };
  const std::string unordered = error(
      "    motion:\n"
      "      waypoints:\n"
      "        - {time_s: 1, position: [0, 0, 0.5]}\n"
      "        - {time_s: 1, position: [1, 0, 0.5]}\n");
  EXPECT_NE(unordered.find("test.yaml:21:20: 'occluders[1].motion.waypoints[1].time_s' must be "
                           "greater than the previous waypoint's time_s (1), got 1"),
            std::string::npos)
      << unordered;
  EXPECT_NE(error("    position: [0, 0, 0.5]\n    motion: {}\n")
                .find("test.yaml:19:13: 'occluders[1].motion' needs exactly one of "
                      "'velocity_m_s' and 'waypoints'"),
            std::string::npos)
      << error("    position: [0, 0, 0.5]\n    motion: {}\n");
  EXPECT_NE(error("    position: [0, 0, 0.5]\n"
                  "    motion: {velocity_m_s: [1, 0, 0], waypoints: []}\n")
                .find("'occluders[1].motion' needs exactly one of"),
            std::string::npos);
  EXPECT_NE(error("    position: [0, 0, 0.5]\n    motion: {velocity_m_s: [1, 0]}\n")
                .find("'occluders[1].motion.velocity_m_s' must be a list of 3 numbers"),
            std::string::npos);
  EXPECT_NE(error("    position: [0, 0, 0.5]\n    motion: {speed: 1}\n")
                .find("'occluders[1].motion.speed' is not a known key of 'occluders[1].motion' "
                      "(expected one of: velocity_m_s, waypoints)"),
            std::string::npos);
  EXPECT_NE(
      error("    motion: {velocity_m_s: [1, 0, 0]}\n").find("'occluders[1].position' is required"),
      std::string::npos);
  EXPECT_NE(error("    motion: {waypoints: []}\n")
                .find("'occluders[1].motion.waypoints' must list at least one entry"),
            std::string::npos);
  EXPECT_NE(error("    motion: {waypoints: [{time_s: 0}]}\n")
                .find("'occluders[1].motion.waypoints[0].position' is required"),
            std::string::npos);
  EXPECT_NE(error("    motion: {waypoints: [{time_s: x, position: [0, 0, 0]}]}\n")
                .find("'occluders[1].motion.waypoints[0].time_s' must be a finite number"),
            std::string::npos);
  EXPECT_NE(error("    position: [0, 0, 0.5]\n"
                  "    motion: {waypoints: [{time_s: 0, position: [0, 0, 0]}]}\n")
                .find("test.yaml:18:15: 'occluders[1].position' must be omitted when "
                      "'motion.waypoints' gives the positions"),
            std::string::npos)
      << error(
             "    position: [0, 0, 0.5]\n"
             "    motion: {waypoints: [{time_s: 0, position: [0, 0, 0]}]}\n");
  EXPECT_NE(error("    yaw_deg: 5\n"
                  "    motion: {waypoints: [{time_s: 0, position: [0, 0, 0], yaw_deg: 3}]}\n")
                .find("'occluders[1].yaw_deg' must be omitted when the waypoints"),
            std::string::npos);
  // yaw on every waypoint or on none
  const std::string some = error(
      "    motion:\n"
      "      waypoints:\n"
      "        - {time_s: 0, position: [0, 0, 0], yaw_deg: 3}\n"
      "        - {time_s: 1, position: [0, 0, 0]}\n");
  EXPECT_NE(some.find("test.yaml:21:11: 'occluders[1].motion.waypoints[1]' needs 'yaw_deg' as "
                      "waypoints[0] has one"),
            std::string::npos)
      << some;
  EXPECT_NE(error("    motion:\n"
                  "      waypoints:\n"
                  "        - {time_s: 0, position: [0, 0, 0]}\n"
                  "        - {time_s: 1, position: [0, 0, 0], yaw_deg: 3}\n")
                .find("'occluders[1].motion.waypoints[1]' must not give 'yaw_deg'"),
            std::string::npos);
}

}  // namespace
}  // namespace posecast
