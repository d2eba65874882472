// Sensor presets: the shipped files, overrides, and errors that name file, line and key.
#include "posecast/renderer/sensor_preset.h"

#include <gtest/gtest.h>

namespace posecast {
namespace {

bool Contains(const std::string& s, const std::string& part) {
  return s.find(part) != std::string::npos;
}

TEST(SensorPreset, Sr4000FromDataSheet) {
  auto p = LoadSensorPreset("sr4000");
  ASSERT_TRUE(p.ok()) << p.status().ToString();
  EXPECT_EQ(p->name, "sr4000");
  EXPECT_EQ(p->intrinsics.width, 176);
  EXPECT_EQ(p->intrinsics.height, 144);
  EXPECT_NEAR(p->intrinsics.fov_x_deg(), 43.6, 1e-9);
  EXPECT_NEAR(p->intrinsics.fov_y_deg(), 34.6, 1e-9);
  EXPECT_NEAR(p->intrinsics.cx, 87.5, 1e-12);
  EXPECT_NEAR(p->intrinsics.cy, 71.5, 1e-12);
  EXPECT_DOUBLE_EQ(p->frame_rate_hz, 25);
  EXPECT_DOUBLE_EQ(p->modulation_frequency_hz, 30e6);
  EXPECT_NEAR(p->UnambiguousRange(), 4.9965, 1e-4);
  // shot noise anchored at Chiabrando et al.'s wall, within the camera's integration times
  EXPECT_EQ(p->noise.axial_model, ToFNoiseParameters::AxialModel::kShot);
  EXPECT_DOUBLE_EQ(p->noise.anchor_sigma_m, 0.004);
  EXPECT_DOUBLE_EQ(p->noise.anchor_range_m, 1.30);
  EXPECT_DOUBLE_EQ(p->IntegrationTime(), 0.0085);
  EXPECT_DOUBLE_EQ(p->integration_time_min_s, 0.0003);
  EXPECT_DOUBLE_EQ(p->integration_time_max_s, 0.0258);
  EXPECT_DOUBLE_EQ(p->noise.reference_range_m, 2.0);
  EXPECT_TRUE(p->noise.phase_wrapping);
}

TEST(SensorPreset, AllShippedPresetsLoad) {
  struct Want {
    const char* name;
    int w, h;
    double fov_x, fov_y, min_r, max_r, fps;
  };
  for (const Want& want : {Want{"azure-kinect-nfov", 640, 576, 75, 65, 0.5, 3.86, 30},
                           Want{"kinect-v2", 512, 424, 70.6, 60, 0.5, 4.5, 30}}) {
    auto p = LoadSensorPreset(want.name);
    ASSERT_TRUE(p.ok()) << p.status().ToString();
    EXPECT_EQ(p->intrinsics.width, want.w);
    EXPECT_EQ(p->intrinsics.height, want.h);
    EXPECT_NEAR(p->intrinsics.fov_x_deg(), want.fov_x, 1e-9);
    EXPECT_NEAR(p->intrinsics.fov_y_deg(), want.fov_y, 1e-9);
    EXPECT_DOUBLE_EQ(p->min_range_m, want.min_r);
    EXPECT_DOUBLE_EQ(p->max_range_m, want.max_r);
    EXPECT_DOUBLE_EQ(p->frame_rate_hz, want.fps);
    EXPECT_FALSE(p->noise.phase_wrapping) << want.name;
  }
  auto itop = LoadSensorPreset("itop");
  ASSERT_TRUE(itop.ok()) << itop.status().ToString();
  EXPECT_EQ(itop->intrinsics.width, 320);
  EXPECT_EQ(itop->intrinsics.height, 240);
  EXPECT_DOUBLE_EQ(itop->intrinsics.fx, 285.71);
  EXPECT_DOUBLE_EQ(itop->intrinsics.fy, 285.71);
  EXPECT_DOUBLE_EQ(itop->intrinsics.cx, 160);
  EXPECT_DOUBLE_EQ(itop->intrinsics.cy, 120);
  EXPECT_FALSE(itop->noise.mixed_pixels);
}

TEST(SensorPreset, UnknownNameIsNotFound) {
  auto p = LoadSensorPreset("no-such-camera");
  ASSERT_FALSE(p.ok());
  EXPECT_EQ(p.status().code(), StatusCode::kNotFound);
  EXPECT_TRUE(Contains(p.status().message(), "no-such-camera")) << p.status().message();
}

TEST(SensorPreset, IntegrationTimeStaysInTheSensorsRangeAndInAFrame) {
  auto p = LoadSensorPreset("sr4000");
  ASSERT_TRUE(p.ok());
  SensorPreset s = *p;
  Status st = ApplySensorOverride("integration_time_s", "0.03", &s);
  EXPECT_EQ(st.message(),
            "override 'integration_time_s': 'integration_time_s' is 0.03 s, outside the "
            "sensor's range [0.0003, 0.0258] s");
  EXPECT_DOUBLE_EQ(s.IntegrationTime(), 0.0085);  // unchanged
  // 0 means a frame's time, capped at the longest the sensor allows
  ASSERT_TRUE(ApplySensorOverride("integration_time_s", "0", &s).ok());
  EXPECT_DOUBLE_EQ(s.IntegrationTime(), 0.0258);
  ASSERT_TRUE(ApplySensorOverride("frame_rate_hz", "50", &s).ok());
  EXPECT_DOUBLE_EQ(s.IntegrationTime(), 0.02);
  // longer than a frame, with no sensor range to say so
  ASSERT_TRUE(ApplySensorOverride("integration_time_max_s", "0", &s).ok());
  st = ApplySensorOverride("integration_time_s", "0.025", &s);
  EXPECT_EQ(st.message(),
            "override 'integration_time_s': 'integration_time_s' (0.025 s) is longer than a "
            "frame at 50 Hz");
  // the inverse-amplitude key on a shot-noise preset would be taken and do nothing
  st = ApplySensorOverride("noise.sigma_ref_m", "0.006", &s);
  EXPECT_TRUE(Contains(st.message(), "is read by axial_model inverse_amplitude")) << st.message();
}

// a binned SR4000 (88 x 72): the same field of view, the principal point still at the centre
TEST(SensorPreset, NewImageSizeScalesTheIntrinsics) {
  auto p = LoadSensorPreset("sr4000");
  ASSERT_TRUE(p.ok());
  SensorPreset s = *p;
  ASSERT_TRUE(ApplySensorOverrides({"width=88", "height=72"}, &s).ok());
  EXPECT_NEAR(s.intrinsics.fx, p->intrinsics.fx / 2, 1e-9);
  EXPECT_NEAR(s.intrinsics.fy, p->intrinsics.fy / 2, 1e-9);
  EXPECT_NEAR(s.intrinsics.cx, 43.5, 1e-12);
  EXPECT_NEAR(s.intrinsics.cy, 35.5, 1e-12);
  EXPECT_NEAR(s.intrinsics.fov_x_deg(), 43.6, 1e-9);
  EXPECT_NEAR(s.intrinsics.fov_y_deg(), 34.6, 1e-9);
  // an off-centre principal point keeps its place in the image
  ASSERT_TRUE(ApplySensorOverrides({"cx=21.5", "width=176"}, &s).ok());
  EXPECT_NEAR(s.intrinsics.cx, 43.5, 1e-12);
}

TEST(SensorPreset, OverridesChangeFieldsAndCheckRanges) {
  auto p = LoadSensorPreset("sr4000");
  ASSERT_TRUE(p.ok());
  SensorPreset s = *p;
  ASSERT_TRUE(
      ApplySensorOverrides({"noise.axial_model=inverse_amplitude", "noise.sigma_ref_m=0.006",
                            "fov_x_deg=50", "noise.wiggling=false", "max_range_m=7"},
                           &s)
          .ok());
  EXPECT_EQ(s.noise.axial_model, ToFNoiseParameters::AxialModel::kInverseAmplitude);
  EXPECT_DOUBLE_EQ(s.noise.sigma_ref_m, 0.006);
  EXPECT_NEAR(s.intrinsics.fov_x_deg(), 50, 1e-9);
  EXPECT_FALSE(s.noise.wiggling);
  EXPECT_DOUBLE_EQ(s.max_range_m, 7);

  Status st = ApplySensorOverride("noise.sigma_ref_m", "-1", &s);
  EXPECT_EQ(st.code(), StatusCode::kInvalidArgument);
  EXPECT_TRUE(Contains(st.message(), "'noise.sigma_ref_m'")) << st.message();
  EXPECT_TRUE(Contains(st.message(), "[0, 1] m")) << st.message();
  EXPECT_DOUBLE_EQ(s.noise.sigma_ref_m, 0.006);  // unchanged on failure

  st = ApplySensorOverride("width", "12.5", &s);
  EXPECT_TRUE(Contains(st.message(), "an integer")) << st.message();
  st = ApplySensorOverride("noise.axial", "maybe", &s);
  EXPECT_TRUE(Contains(st.message(), "true or false")) << st.message();
  st = ApplySensorOverride("noise.sigma", "0.1", &s);
  EXPECT_TRUE(Contains(st.message(), "unknown sensor key 'noise.sigma'")) << st.message();
  st = ApplySensorOverrides({"max_range_m"}, &s);
  EXPECT_TRUE(Contains(st.message(), "key=value")) << st.message();
  // cross-field: min must stay below max
  st = ApplySensorOverride("min_range_m", "9", &s);
  EXPECT_TRUE(Contains(st.message(), "min_range_m")) << st.message();
  EXPECT_DOUBLE_EQ(s.min_range_m, 0.1);
}

TEST(SensorPreset, EveryKeyIsOverridable) {
  auto keys = SensorPresetKeys();
  EXPECT_GT(keys.size(), 30u);
  auto p = LoadSensorPreset("kinect-v2");
  ASSERT_TRUE(p.ok());
  for (const SensorPresetKey& k : keys) {
    EXPECT_FALSE(k.Expected().empty());
    EXPECT_FALSE(k.description.empty());
    SensorPreset s = *p;
    // an empty value is never valid, and the error names the key
    Status st = ApplySensorOverride(k.key, "", &s);
    EXPECT_TRUE(Contains(st.message(), "'" + k.key + "'")) << st.message();
  }
}

const SensorPresetKey* FindKey(const std::vector<SensorPresetKey>& keys, const std::string& name) {
  for (const SensorPresetKey& k : keys)
    if (k.key == name) return &k;
  return nullptr;
}

TEST(SensorPreset, KeysCarryTypeUnitAndRange) {
  const std::vector<SensorPresetKey> keys = SensorPresetKeys();
  const SensorPresetKey* fov = FindKey(keys, "fov_x_deg");
  ASSERT_NE(fov, nullptr);
  EXPECT_EQ(fov->type, SensorKeyType::kNumber);
  EXPECT_EQ(fov->unit, "degrees");
  EXPECT_EQ(fov->min, 0);
  EXPECT_EQ(fov->max, 179);
  EXPECT_TRUE(fov->min_open);
  EXPECT_FALSE(fov->max_open);
  EXPECT_EQ(fov->Expected(), "a number in (0, 179] degrees");

  const SensorPresetKey* width = FindKey(keys, "width");
  ASSERT_NE(width, nullptr);
  EXPECT_EQ(width->type, SensorKeyType::kInteger);
  EXPECT_EQ(width->Expected(), "an integer in [1, 16384] pixels");
  const SensorPresetKey* subsamples = FindKey(keys, "noise.subsamples");
  ASSERT_NE(subsamples, nullptr);
  EXPECT_EQ(subsamples->Expected(), "an integer in [1, 8] per axis");
  const SensorPresetKey* f = FindKey(keys, "modulation_frequency_hz");
  ASSERT_NE(f, nullptr);
  EXPECT_EQ(f->Expected(), "a number in [100000, 1e+10] Hz");
  const SensorPresetKey* reflectivity = FindKey(keys, "noise.reflectivity_body");
  ASSERT_NE(reflectivity, nullptr);
  EXPECT_EQ(reflectivity->unit, "");
  EXPECT_EQ(reflectivity->Expected(), "a number in [0, 1]");
  const SensorPresetKey* axial = FindKey(keys, "noise.axial");
  ASSERT_NE(axial, nullptr);
  EXPECT_EQ(axial->type, SensorKeyType::kBool);
  EXPECT_EQ(axial->unit, "");
  EXPECT_EQ(axial->Expected(), "true or false");

  // the text follows the fields: an open upper end, and a choice
  SensorPresetKey k = *fov;
  k.max_open = true;
  EXPECT_EQ(k.Expected(), "a number in (0, 179) degrees");
  k.type = SensorKeyType::kChoice;
  k.choices = {"near", "far", "auto"};
  EXPECT_EQ(k.Expected(), "one of near, far or auto");
}

TEST(SensorPreset, YamlErrorsNameFileLineAndColumn) {
  const char* unknown_key = R"(name: test
width: 64
height: 48
fov_x_deg: 60
fov_y_deg: 45
frame_rate_hz: 30
max_range_m: 5
modulation_frequency_hz: 2.0e7
noise:
  sigma_ref: 0.004
)";
  auto p = ParseSensorPreset(unknown_key, "test.yaml");
  ASSERT_FALSE(p.ok());
  EXPECT_TRUE(Contains(p.status().message(), "test.yaml:10:14: unknown key 'noise.sigma_ref'"))
      << p.status().message();

  std::string out_of_range = unknown_key;
  out_of_range.replace(out_of_range.find("sigma_ref: 0.004"), 16, "sigma_ref_m: 7");
  p = ParseSensorPreset(out_of_range, "test.yaml");
  ASSERT_FALSE(p.ok());
  EXPECT_TRUE(Contains(p.status().message(), "test.yaml:10:"));
  EXPECT_TRUE(Contains(p.status().message(), "'noise.sigma_ref_m' must be a number in [0, 1] m"))
      << p.status().message();

  p = ParseSensorPreset("width: 64\nheight: [1, 2\n", "broken.yaml");
  ASSERT_FALSE(p.ok());
  EXPECT_TRUE(Contains(p.status().message(), "broken.yaml:")) << p.status().message();

  p = ParseSensorPreset("width: 64\nheight: 48\n", "short.yaml");
  ASSERT_FALSE(p.ok());
  EXPECT_TRUE(Contains(p.status().message(), "missing key 'fx' or 'fov_x_deg'"))
      << p.status().message();
}

TEST(SensorPreset, GoodYamlParses) {
  auto p = ParseSensorPreset(R"(name: tiny
width: 64
height: 48
fx: 50
fy: 51
frame_rate_hz: 15
min_range_m: 0.2
max_range_m: 5
modulation_frequency_hz: 2.0e7
unambiguous_range_m: 7.5
noise: {sigma_ref_m: 0.01, outliers: off}
)",
                             "tiny.yaml");
  ASSERT_TRUE(p.ok()) << p.status().ToString();
  EXPECT_EQ(p->name, "tiny");
  EXPECT_DOUBLE_EQ(p->intrinsics.fy, 51);
  EXPECT_DOUBLE_EQ(p->intrinsics.cx, 31.5);
  EXPECT_DOUBLE_EQ(p->UnambiguousRange(), 7.5);
  EXPECT_DOUBLE_EQ(p->noise.sigma_ref_m, 0.01);
  EXPECT_FALSE(p->noise.outliers);
  EXPECT_DOUBLE_EQ(p->IntegrationTime(), 1.0 / 15);
}

}  // namespace
}  // namespace posecast
