// How a scenario configures a sensor's preset: the preset file, then the sensor's overrides, then
// the `noise:` map translated to preset keys. Every value goes through ApplySensorOverride, the one
// place that parses, range-checks and applies a preset key.
#include "posecast/scenarios/scenario.h"

#include <algorithm>
#include <cstdlib>

namespace posecast {
namespace {

// a `noise:` effect: the preset switch it sets, and the preset key a bare number sets
struct NoiseEffect {
  const char* effect;
  const char* switch_key;  // nullptr: not a preset effect (motion blur, done by the simulation)
  const char* number_key;  // nullptr: the effect takes true or false only
};

constexpr const char* kMotionBlur = "motion_blur";

constexpr NoiseEffect kNoiseEffects[] = {
    {"axial", "noise.axial", "noise.sigma_ref_m"},
    {"mixed_pixels", "noise.mixed_pixels", "noise.subsamples"},
    {"dropouts", "noise.dropout", "noise.dropout_amplitude"},
    {"phase_wrapping", "noise.phase_wrapping", nullptr},
    {"range_limits", "noise.range_limits", nullptr},
    {"quantisation", "noise.quantisation", "depth_step_m"},
    {"wiggling", "noise.wiggling", "noise.wiggling_amplitude_m"},
    {kMotionBlur, nullptr, nullptr},
    {"outliers", "noise.outliers", "noise.outlier_probability"},
};

const NoiseEffect* FindNoiseEffect(const std::string& effect) {
  for (const NoiseEffect& e : kNoiseEffects)
    if (effect == e.effect) return &e;
  return nullptr;
}

bool IsFalse(const std::string& v) { return v == "false" || v == "False" || v == "FALSE"; }
bool IsTrue(const std::string& v) { return v == "true" || v == "True" || v == "TRUE"; }

bool IsPresetKey(const std::string& key) {
  static const std::vector<SensorPresetKey>* keys =
      new std::vector<SensorPresetKey>(SensorPresetKeys());
  return std::any_of(keys->begin(), keys->end(),
                     [&](const SensorPresetKey& k) { return k.key == key; });
}

// the preset key a noise parameter ("effect.<param>") names: noise.<param>, else <param> itself
// (quantisation.depth_step_m)
std::string ParameterKey(const std::string& param) {
  const std::string noise_key = "noise." + param;
  return IsPresetKey(noise_key) ? noise_key : param;
}

// sets what one entry of the noise map ("effect" or "effect.param") says on the preset
Status ApplyNoiseEntry(const NoiseEffect& e, const std::string& key, const std::string& value,
                       SensorPreset* preset) {
  const size_t dot = key.find('.');
  if (dot != std::string::npos)
    return ApplySensorOverride(ParameterKey(key.substr(dot + 1)), value, preset);
  if (IsTrue(value) || IsFalse(value))
    return ApplySensorOverride(e.switch_key, IsTrue(value) ? "true" : "false", preset);
  if (!e.number_key) return InvalidArgumentError("expected true or false, got '" + value + "'");
  // a number turns the effect on at that strength; the axial noise's strength is the anchor's
  // sigma of a shot-noise preset
  POSECAST_RETURN_IF_ERROR(ApplySensorOverride(e.switch_key, "true", preset));
  const bool shot = preset->noise.axial_model == ToFNoiseParameters::AxialModel::kShot;
  if (std::string(e.effect) == "axial" && shot)
    return ApplySensorOverride("noise.anchor_sigma_m", value, preset);
  return ApplySensorOverride(e.number_key, value, preset);
}

// "<file>:<line>:<column>: 'noise.<key>': <message>"
Status NoiseError(const Scenario& scenario, const std::string& key, const ScenarioValue& v,
                  const Status& s) {
  return InvalidArgumentError(scenario.source + ":" + std::to_string(v.line) + ":" +
                              std::to_string(v.column) + ": 'noise." + key + "': " + s.message());
}

}  // namespace

const std::vector<std::string>& ScenarioNoiseEffects() {
  static const std::vector<std::string>* effects = [] {
    auto* names = new std::vector<std::string>;
    for (const NoiseEffect& e : kNoiseEffects) names->push_back(e.effect);
    return names;
  }();
  return *effects;
}

StatusOr<SensorPreset> ResolveSensorPreset(const Scenario& scenario, const ScenarioSensor& sensor) {
  auto preset = LoadSensorPreset(sensor.preset);
  if (!preset.ok()) {
    return Status(preset.status().code(), scenario.source + ":" + std::to_string(sensor.line) +
                                              ": sensor '" + sensor.name +
                                              "': " + preset.status().message());
  }
  // the image size first: it scales the intrinsics, which a later key may then set
  std::vector<std::pair<std::string, const ScenarioValue*>> ordered;
  for (const char* size : {"width", "height"})
    if (auto it = sensor.overrides.find(size); it != sensor.overrides.end())
      ordered.emplace_back(it->first, &it->second);
  for (const auto& [key, v] : sensor.overrides)
    if (key != "width" && key != "height") ordered.emplace_back(key, &v);
  for (const auto& [key, value] : ordered) {
    const ScenarioValue& v = *value;
    const Status s = ApplySensorOverride(key, v.value, &*preset);
    if (s.ok()) continue;
    if (!v.origin.empty()) return InvalidArgumentError(v.origin + ": " + s.message());
    return InvalidArgumentError(scenario.source + ":" + std::to_string(v.line) + ":" +
                                std::to_string(v.column) + ": '" + key + "' of sensor '" +
                                sensor.name + "': " + s.message());
  }
  for (const auto& [key, v] : scenario.noise.effects) {
    const NoiseEffect* e = FindNoiseEffect(key.substr(0, key.find('.')));
    if (!e) return NoiseError(scenario, key, v, InvalidArgumentError("unknown noise effect"));
    if (!e->switch_key) continue;  // motion blur: ScenarioMotionBlurSubframes
    const Status s = ApplyNoiseEntry(*e, key, v.value, &*preset);
    if (!s.ok()) return NoiseError(scenario, key, v, s);
  }
  return preset;
}

StatusOr<int> ScenarioMotionBlurSubframes(const Scenario& scenario) {
  int subframes = 1;
  for (const auto& [key, v] : scenario.noise.effects) {
    if (key.substr(0, key.find('.')) != kMotionBlur) continue;
    if (IsFalse(v.value)) {
      subframes = 1;
    } else if (IsTrue(v.value)) {
      subframes = std::max(subframes, 3);
    } else if (key == kMotionBlur || key == std::string(kMotionBlur) + ".subframes") {
      char* end = nullptr;
      const long n = std::strtol(v.value.c_str(), &end, 10);
      if (*end || n < 1 || n > 16)
        return NoiseError(scenario, key, v,
                          InvalidArgumentError("sub-frames must be an integer in [1, 16], got '" +
                                               v.value + "'"));
      subframes = static_cast<int>(n);
    } else {
      return NoiseError(scenario, key, v,
                        InvalidArgumentError("motion_blur takes true, false or subframes"));
    }
  }
  return subframes;
}

double ScenarioFps(const Scenario& scenario, const SensorPreset& preset) {
  return scenario.fps ? *scenario.fps : preset.frame_rate_hz;
}

}  // namespace posecast
