#include "posecast/renderer/sensor_preset.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <fstream>
#include <functional>
#include <map>
#include <set>
#include <sstream>

#include <yaml-cpp/yaml.h>

#include "posecast/core/data_paths.h"
#include "posecast/core/file_read.h"

namespace posecast {
namespace {

constexpr double kPi = 3.14159265358979323846;

using Setter = std::function<void(SensorPreset*, double)>;

// one settable key: its type and range, and where its value goes (a bool as 0 / 1, a choice as
// the index of its text)
struct Field {
  SensorPresetKey spec;
  Setter set;
};

std::string FormatNumber(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

Field Ranged(SensorKeyType type, const char* key, double lo, double hi, bool lo_open,
             const char* unit, const char* description, Setter set) {
  SensorPresetKey k;
  k.key = key;
  k.type = type;
  k.unit = unit;
  k.min = lo;
  k.max = hi;
  k.min_open = lo_open;
  k.description = description;
  return {std::move(k), std::move(set)};
}

// a number in [lo, hi], or (lo, hi] when lo_open
Field Number(const char* key, double lo, double hi, bool lo_open, const char* unit,
             const char* description, Setter set) {
  return Ranged(SensorKeyType::kNumber, key, lo, hi, lo_open, unit, description, std::move(set));
}

// an integer in [lo, hi]
Field Integer(const char* key, double lo, double hi, const char* unit, const char* description,
              Setter set) {
  return Ranged(SensorKeyType::kInteger, key, lo, hi, false, unit, description, std::move(set));
}

// an on / off switch of the noise model
Field Switch(const char* key, const char* description, bool ToFNoiseParameters::*member) {
  SensorPresetKey k;
  k.key = key;
  k.type = SensorKeyType::kBool;
  k.description = description;
  return {std::move(k), [member](SensorPreset* p, double v) { p->noise.*member = v != 0; }};
}

// one of `choices`; the setter gets the index of the text
Field Choice(const char* key, std::vector<std::string> choices, const char* description,
             Setter set) {
  SensorPresetKey k;
  k.key = key;
  k.type = SensorKeyType::kChoice;
  k.choices = std::move(choices);
  k.description = description;
  return {std::move(k), std::move(set)};
}

double FocalFromFov(int size, double fov_deg) {
  return 0.5 * size / std::tan(0.5 * fov_deg * kPi / 180.0);
}

const std::vector<Field>& Fields() {
  using P = SensorPreset;
  using N = ToFNoiseParameters;
  static const std::vector<Field>* fields = new std::vector<Field>{
      // image size first: fov and the default principal point depend on it
      Integer("width", 1, 16384, "pixels", "image columns",
              [](P* p, double v) { p->intrinsics.width = static_cast<int>(v); }),
      Integer("height", 1, 16384, "pixels", "image rows",
              [](P* p, double v) { p->intrinsics.height = static_cast<int>(v); }),
      Number("fov_x_deg", 0, 179, true, "degrees",
             "full horizontal field of view; sets fx from width",
             [](P* p, double v) { p->intrinsics.fx = FocalFromFov(p->intrinsics.width, v); }),
      Number("fov_y_deg", 0, 179, true, "degrees",
             "full vertical field of view; sets fy from height",
             [](P* p, double v) { p->intrinsics.fy = FocalFromFov(p->intrinsics.height, v); }),
      Number("fx", 0, 1e6, true, "pixels", "horizontal focal length",
             [](P* p, double v) { p->intrinsics.fx = v; }),
      Number("fy", 0, 1e6, true, "pixels", "vertical focal length",
             [](P* p, double v) { p->intrinsics.fy = v; }),
      Number("cx", -1e5, 1e5, false, "pixels",
             "principal point column ((0, 0) = centre of the upper-left pixel)",
             [](P* p, double v) { p->intrinsics.cx = v; }),
      Number("cy", -1e5, 1e5, false, "pixels", "principal point row",
             [](P* p, double v) { p->intrinsics.cy = v; }),
      Number("frame_rate_hz", 0, 10000, true, "Hz", "frames per second",
             [](P* p, double v) { p->frame_rate_hz = v; }),
      // the sensor's range before the time set in it
      Number("integration_time_min_s", 0, 10, false, "s",
             "shortest integration time the sensor allows; 0 = no limit",
             [](P* p, double v) { p->integration_time_min_s = v; }),
      Number("integration_time_max_s", 0, 10, false, "s",
             "longest integration time the sensor allows; 0 = no limit",
             [](P* p, double v) { p->integration_time_max_s = v; }),
      Number("integration_time_s", 0, 10, false, "s",
             "exposure per frame (shot noise, motion blur); 0 = 1 / frame rate, capped at the "
             "longest allowed",
             [](P* p, double v) { p->integration_time_s = v; }),
      Number("min_range_m", 0, 1000, false, "m", "closest valid radial range",
             [](P* p, double v) { p->min_range_m = v; }),
      Number("max_range_m", 0, 1000, true, "m", "farthest valid radial range",
             [](P* p, double v) { p->max_range_m = v; }),
      Number("modulation_frequency_hz", 1e5, 1e10, false, "Hz",
             "modulation frequency of the phasor model",
             [](P* p, double v) { p->modulation_frequency_hz = v; }),
      Number("unambiguous_range_m", 0, 1e4, false, "m",
             "distance at which the phase wraps; 0 = c / (2 f)",
             [](P* p, double v) { p->unambiguous_range_m = v; }),
      Number("depth_step_m", 0, 1, true, "m", "quantisation step of depth z",
             [](P* p, double v) { p->depth_step_m = v; }),
      Number("noise.reference_range_m", 0, 100, true, "m", "range at which sigma_ref_m holds",
             [](P* p, double v) { p->noise.reference_range_m = v; }),
      Number("noise.reference_reflectivity", 0, 1, true, "", "reflectivity of the reference target",
             [](P* p, double v) { p->noise.reference_reflectivity = v; }),
      Number("noise.reflectivity_body", 0, 1, false, "",
             "reflectivity of the body at the sensor wavelength",
             [](P* p, double v) { p->noise.reflectivity_body = v; }),
      Number("noise.reflectivity_occluder", 0, 1, false, "", "reflectivity of occluders",
             [](P* p, double v) { p->noise.reflectivity_occluder = v; }),
      Switch("noise.vignetting", "cos^4 amplitude fall-off", &N::vignetting),
      Integer("noise.illumination_falloff_power", 0, 16, "",
              "n of the illumination's cos^n fall-off away from the optical axis",
              [](P* p, double v) { p->noise.illumination_falloff_power = static_cast<int>(v); }),
      Switch("noise.axial", "axial range noise", &N::axial),
      Choice("noise.axial_model", {"inverse_amplitude", "shot"},
             "how the axial noise follows the amplitude: sigma_ref_m / A, or shot noise of "
             "signal and background (Lange) anchored at one measurement",
             [](P* p, double v) { p->noise.axial_model = static_cast<N::AxialModel>(v); }),
      Number("noise.sigma_ref_m", 0, 1, false, "m",
             "inverse_amplitude: 1-sigma range noise of the reference target",
             [](P* p, double v) { p->noise.sigma_ref_m = v; }),
      Number("noise.anchor_sigma_m", 0, 1, true, "m",
             "shot: measured 1-sigma range noise of the reference target at the anchor",
             [](P* p, double v) { p->noise.anchor_sigma_m = v; }),
      Number("noise.anchor_range_m", 0, 100, true, "m", "shot: distance of the anchor measurement",
             [](P* p, double v) { p->noise.anchor_range_m = v; }),
      Number("noise.anchor_integration_time_s", 0, 10, true, "s",
             "shot: integration time of the anchor measurement",
             [](P* p, double v) { p->noise.anchor_integration_time_s = v; }),
      Number("noise.demodulation_contrast", 0, 1, true, "",
             "shot: amplitude over the offset of the active light",
             [](P* p, double v) { p->noise.demodulation_contrast = v; }),
      Number("noise.ambient_electrons_per_s", 0, 1e12, false, "electrons/s",
             "shot: background light and dark current accumulated per pixel",
             [](P* p, double v) { p->noise.ambient_electrons_per_s = v; }),
      Number("noise.full_well_electrons", 0, 1e12, false, "electrons",
             "shot: offset above which a pixel saturates; 0 = never",
             [](P* p, double v) { p->noise.full_well_electrons = v; }),
      Switch("noise.saturation", "shot: saturated pixels are invalid", &N::saturation),
      Switch("noise.mixed_pixels", "phasor sum of sub-pixel returns", &N::mixed_pixels),
      Switch("noise.dropout", "low-amplitude dropout", &N::dropout),
      Number("noise.dropout_amplitude", 0, 10, false, "",
             "relative amplitude below which a pixel is invalid",
             [](P* p, double v) { p->noise.dropout_amplitude = v; }),
      Number("noise.amplitude_sigma", 0, 10, false, "",
             "1-sigma noise of the measured relative amplitude",
             [](P* p, double v) { p->noise.amplitude_sigma = v; }),
      Switch("noise.phase_wrapping", "range modulo the unambiguous range", &N::phase_wrapping),
      Switch("noise.range_limits", "invalidate readings outside [min_range_m, max_range_m]",
             &N::range_limits),
      Switch("noise.quantisation", "round depth to depth_step_m", &N::quantisation),
      Switch("noise.wiggling", "systematic wiggling error", &N::wiggling),
      Number("noise.wiggling_amplitude_m", 0, 0.1, false, "m", "amplitude of the wiggling sinusoid",
             [](P* p, double v) { p->noise.wiggling_amplitude_m = v; }),
      Number("noise.wiggling_phase_rad", -2 * kPi, 2 * kPi, false, "rad",
             "phase of the wiggling sinusoid",
             [](P* p, double v) { p->noise.wiggling_phase_rad = v; }),
      Number("noise.wiggling8_amplitude_m", 0, 0.1, false, "m",
             "amplitude of the wiggling's R_amb / 8 term",
             [](P* p, double v) { p->noise.wiggling8_amplitude_m = v; }),
      Number("noise.wiggling8_phase_rad", -2 * kPi, 2 * kPi, false, "rad",
             "phase of the wiggling's R_amb / 8 term",
             [](P* p, double v) { p->noise.wiggling8_phase_rad = v; }),
      Switch("noise.intensity_bias", "intensity-related distance error", &N::intensity_bias),
      Number("noise.intensity_bias_m", -0.1, 0.1, false, "m",
             "range error per e-fold of amplitude below the reference target's (dark reads far)",
             [](P* p, double v) { p->noise.intensity_bias_m = v; }),
      Switch("noise.multipath", "one extra bounce between the surfaces in view", &N::multipath),
      Integer("noise.multipath_block_px", 1, 64, "pixels",
              "side of the pixel blocks that act as multipath emitters",
              [](P* p, double v) { p->noise.multipath_block_px = static_cast<int>(v); }),
      Switch("noise.fixed_pattern", "per-pixel fixed-pattern range offset", &N::fixed_pattern),
      Number("noise.fixed_pattern_m", 0, 0.1, false, "m",
             "1-sigma of the fixed-pattern range offset",
             [](P* p, double v) { p->noise.fixed_pattern_m = v; }),
      Integer("noise.fixed_pattern_seed", 0, 2147483647, "",
              "the camera unit whose fixed pattern is drawn",
              [](P* p, double v) { p->noise.fixed_pattern_seed = static_cast<int>(v); }),
      Switch("noise.outliers", "sparse random-range outliers", &N::outliers),
      Number("noise.outlier_probability", 0, 1, false, "",
             "probability that a valid pixel is an outlier",
             [](P* p, double v) { p->noise.outlier_probability = v; }),
      Integer("noise.subsamples", 1, 8, "per axis", "sub-pixel samples per axis for mixed pixels",
              [](P* p, double v) { p->noise.subsamples = static_cast<int>(v); }),
      Switch("noise.adaptive", "sub-pixel samples only at depth edges and moving pixels",
             &N::adaptive),
      Number("noise.edge_threshold_m", 0, 10, true, "m",
             "depth step that marks an edge for adaptive sub-pixel sampling",
             [](P* p, double v) { p->noise.edge_threshold_m = v; }),
  };
  return *fields;
}

const Field* FindField(const std::string& key) {
  for (const Field& f : Fields())
    if (key == f.spec.key) return &f;
  return nullptr;
}

// parses and range-checks a value; the message names the key and what was expected
Status ParseValue(const SensorPresetKey& k, const std::string& text, double* out) {
  auto bad = [&]() {
    return InvalidArgumentError("'" + k.key + "' must be " + k.Expected() + ", got '" + text + "'");
  };
  if (k.type == SensorKeyType::kBool) {
    static const std::set<std::string> yes = {"true", "True", "TRUE", "1", "yes", "on"};
    static const std::set<std::string> no = {"false", "False", "FALSE", "0", "no", "off"};
    if (!yes.count(text) && !no.count(text)) return bad();
    *out = yes.count(text) ? 1 : 0;
    return Status::Ok();
  }
  if (k.type == SensorKeyType::kChoice) {
    for (size_t i = 0; i < k.choices.size(); ++i) {
      if (text == k.choices[i]) {
        *out = static_cast<double>(i);
        return Status::Ok();
      }
    }
    return bad();
  }
  if (text.empty()) return bad();
  char* end = nullptr;
  errno = 0;
  const double v = std::strtod(text.c_str(), &end);
  if (errno != 0 || end != text.c_str() + text.size() || !std::isfinite(v)) return bad();
  if (k.type == SensorKeyType::kInteger && v != std::floor(v)) return bad();
  const bool low_ok = k.min_open ? v > k.min : v >= k.min;
  const bool high_ok = k.max_open ? v < k.max : v <= k.max;
  if (!low_ok || !high_ok) return bad();
  *out = v;
  return Status::Ok();
}

std::string Where(const std::string& source, const YAML::Mark& mark) {
  if (mark.is_null()) return source + ": ";
  return source + ":" + std::to_string(mark.line + 1) + ":" + std::to_string(mark.column + 1) +
         ": ";
}

struct FlatValue {
  std::string text;
  YAML::Mark mark;
};

// flattens nested maps into dotted keys; anything but scalars and maps is an error
Status Flatten(const YAML::Node& map, const std::string& prefix, const std::string& source,
               std::map<std::string, FlatValue>* out) {
  for (const auto& kv : map) {
    const std::string key = prefix + kv.first.as<std::string>();
    if (kv.second.IsMap()) {
      POSECAST_RETURN_IF_ERROR(Flatten(kv.second, key + ".", source, out));
    } else if (kv.second.IsScalar()) {
      if (out->count(key))
        return InvalidArgumentError(Where(source, kv.first.Mark()) + "duplicate key '" + key + "'");
      (*out)[key] = {kv.second.Scalar(), kv.second.Mark()};
    } else {
      return InvalidArgumentError(Where(source, kv.second.Mark()) + "'" + key +
                                  "' must be a scalar or a map");
    }
  }
  return Status::Ok();
}

StatusOr<SensorPreset> FromYaml(const YAML::Node& root, const std::string& source) {
  if (!root.IsMap())
    return InvalidArgumentError(Where(source, root.Mark()) +
                                "expected a map of sensor keys at the top level");
  std::map<std::string, FlatValue> flat;
  POSECAST_RETURN_IF_ERROR(Flatten(root, "", source, &flat));

  SensorPreset preset;
  if (auto it = flat.find("name"); it != flat.end()) {
    preset.name = it->second.text;
    flat.erase(it);
  }
  for (const auto& [key, value] : flat) {
    if (!FindField(key))
      return InvalidArgumentError(Where(source, value.mark) + "unknown key '" + key +
                                  "' (see SensorPresetKeys())");
  }
  auto require = [&](std::initializer_list<const char*> any_of) -> Status {
    for (const char* k : any_of)
      if (flat.count(k)) return Status::Ok();
    std::string names;
    for (const char* k : any_of) names += (names.empty() ? "'" : " or '") + std::string(k) + "'";
    return InvalidArgumentError(source + ": missing key " + names);
  };
  POSECAST_RETURN_IF_ERROR(require({"width"}));
  POSECAST_RETURN_IF_ERROR(require({"height"}));
  POSECAST_RETURN_IF_ERROR(require({"fx", "fov_x_deg"}));
  POSECAST_RETURN_IF_ERROR(require({"fy", "fov_y_deg"}));
  POSECAST_RETURN_IF_ERROR(require({"frame_rate_hz"}));
  POSECAST_RETURN_IF_ERROR(require({"max_range_m"}));
  POSECAST_RETURN_IF_ERROR(require({"modulation_frequency_hz"}));

  // apply in table order so that width/height precede the fields derived from them
  for (const Field& f : Fields()) {
    auto it = flat.find(f.spec.key);
    if (it == flat.end()) continue;
    double v = 0;
    Status s = ParseValue(f.spec, it->second.text, &v);
    if (!s.ok()) return InvalidArgumentError(Where(source, it->second.mark) + s.message());
    f.set(&preset, v);
    if (f.spec.key == "height") {
      // default principal point: the image centre in posecast's pixel convention
      preset.intrinsics.cx = 0.5 * preset.intrinsics.width - 0.5;
      preset.intrinsics.cy = 0.5 * preset.intrinsics.height - 0.5;
    }
  }
  Status s = ValidateSensorPreset(preset);
  if (!s.ok()) return s.WithContext(source);
  return preset;
}

bool LooksLikePath(const std::string& s) {
  return s.find('/') != std::string::npos ||
         (s.size() > 5 && s.compare(s.size() - 5, 5, ".yaml") == 0) ||
         (s.size() > 4 && s.compare(s.size() - 4, 4, ".yml") == 0);
}

}  // namespace

double SensorPreset::UnambiguousRange() const {
  if (unambiguous_range_m > 0) return unambiguous_range_m;
  return kSpeedOfLight / (2.0 * modulation_frequency_hz);
}

double SensorPreset::IntegrationTime() const {
  if (integration_time_s > 0) return integration_time_s;
  const double frame = 1.0 / frame_rate_hz;
  return integration_time_max_s > 0 ? std::min(frame, integration_time_max_s) : frame;
}

std::string SensorPresetKey::Expected() const {
  switch (type) {
    case SensorKeyType::kBool: return "true or false";
    case SensorKeyType::kChoice: {
      std::string what = "one of ";
      for (size_t i = 0; i < choices.size(); ++i) {
        if (i > 0) what += i + 1 == choices.size() ? " or " : ", ";
        what += choices[i];
      }
      return what;
    }
    case SensorKeyType::kInteger:
    case SensorKeyType::kNumber: break;
  }
  std::string what = type == SensorKeyType::kInteger ? "an integer in " : "a number in ";
  what += (min_open ? "(" : "[") + FormatNumber(min) + ", " + FormatNumber(max) +
          (max_open ? ")" : "]");
  if (!unit.empty()) what += " " + unit;
  return what;
}

std::vector<SensorPresetKey> SensorPresetKeys() {
  std::vector<SensorPresetKey> keys;
  for (const Field& f : Fields()) keys.push_back(f.spec);
  return keys;
}

Status ValidateSensorPreset(const SensorPreset& p) {
  POSECAST_RETURN_IF_ERROR(p.intrinsics.Validate());
  if (!(p.min_range_m < p.max_range_m))
    return InvalidArgumentError("'min_range_m' (" + FormatNumber(p.min_range_m) +
                                ") must be less than 'max_range_m' (" +
                                FormatNumber(p.max_range_m) + ")");
  if (!(p.modulation_frequency_hz > 0))
    return InvalidArgumentError("'modulation_frequency_hz' must be positive");
  const double lo = p.integration_time_min_s, hi = p.integration_time_max_s;
  if (lo > 0 && hi > 0 && !(lo <= hi))
    return InvalidArgumentError("'integration_time_min_s' (" + FormatNumber(lo) +
                                ") must not exceed 'integration_time_max_s' (" + FormatNumber(hi) +
                                ")");
  const double t = p.IntegrationTime();
  if ((lo > 0 && t < lo) || (hi > 0 && t > hi))
    return InvalidArgumentError("'integration_time_s' is " + FormatNumber(t) +
                                " s, outside the sensor's range [" + FormatNumber(lo) + ", " +
                                (hi > 0 ? FormatNumber(hi) : std::string("inf")) + "] s");
  if (p.integration_time_s > 1.0 / p.frame_rate_hz * (1 + 1e-9))
    return InvalidArgumentError("'integration_time_s' (" + FormatNumber(p.integration_time_s) +
                                " s) is longer than a frame at " + FormatNumber(p.frame_rate_hz) +
                                " Hz");
  return Status::Ok();
}

StatusOr<SensorPreset> ParseSensorPreset(const std::string& yaml_text, const std::string& source) {
  try {
    const YAML::Node root = YAML::Load(yaml_text);
    return FromYaml(root, source);
  } catch (const YAML::Exception& e) {
    return InvalidArgumentError(Where(source, e.mark) + e.msg);
  } catch (const std::exception& e) {
    return InternalError(source + ": " + e.what());
  }
}

StatusOr<SensorPreset> LoadSensorPreset(const std::string& name_or_path) {
  const std::string path =
      LooksLikePath(name_or_path) ? name_or_path : DataPath("presets/" + name_or_path + ".yaml");
  StatusOr<std::string> text = ReadInputFile(path, uint64_t{16} << 20, "sensor preset");
  if (!text.ok()) {
    if (LooksLikePath(name_or_path) || text.status().code() != StatusCode::kNotFound)
      return text.status();
    return NotFoundError("unknown sensor preset '" + name_or_path + "': no " + name_or_path +
                         ".yaml in the data search path (searched " +
                         DataCandidatesText("presets/" + name_or_path + ".yaml") + ")");
  }
  POSECAST_ASSIGN_OR_RETURN(SensorPreset preset, ParseSensorPreset(*text, path));
  if (preset.name.empty() && !LooksLikePath(name_or_path)) preset.name = name_or_path;
  return preset;
}

Status ApplySensorOverride(const std::string& key, const std::string& value, SensorPreset* preset) {
  POSECAST_CHECK(preset != nullptr);
  if (key == "name") {
    preset->name = value;
    return Status::Ok();
  }
  const Field* f = FindField(key);
  if (!f) return InvalidArgumentError("unknown sensor key '" + key + "' (see SensorPresetKeys())");
  // a key the preset's axial model does not read would be taken and do nothing
  if (key == "noise.sigma_ref_m" &&
      preset->noise.axial_model == ToFNoiseParameters::AxialModel::kShot)
    return InvalidArgumentError(
        "'noise.sigma_ref_m' is read by axial_model inverse_amplitude; this preset's axial noise "
        "is shot noise anchored at 'noise.anchor_sigma_m' (set that, or set "
        "'noise.axial_model' to inverse_amplitude first)");
  double v = 0;
  POSECAST_RETURN_IF_ERROR(ParseValue(f->spec, value, &v));
  SensorPreset changed = *preset;
  f->set(&changed, v);
  // a new image size keeps the field of view and where the principal point lies in the image
  // (a binned or scaled sensor): fx and cx (fy and cy) scale with it
  CameraIntrinsics& k = changed.intrinsics;
  const CameraIntrinsics& was = preset->intrinsics;
  if (key == "width" && k.width != was.width && was.width > 0) {
    const double s = static_cast<double>(k.width) / was.width;
    k.fx = was.fx * s;
    k.cx = (was.cx + 0.5) * s - 0.5;
  }
  if (key == "height" && k.height != was.height && was.height > 0) {
    const double s = static_cast<double>(k.height) / was.height;
    k.fy = was.fy * s;
    k.cy = (was.cy + 0.5) * s - 0.5;
  }
  POSECAST_RETURN_IF_ERROR(ValidateSensorPreset(changed).WithContext("override '" + key + "'"));
  *preset = changed;
  return Status::Ok();
}

Status ApplySensorOverrides(const std::vector<std::string>& key_equals_value,
                            SensorPreset* preset) {
  for (const std::string& kv : key_equals_value) {
    const size_t eq = kv.find('=');
    if (eq == std::string::npos || eq == 0)
      return InvalidArgumentError("override '" + kv + "' must have the form key=value");
    POSECAST_RETURN_IF_ERROR(ApplySensorOverride(kv.substr(0, eq), kv.substr(eq + 1), preset));
  }
  return Status::Ok();
}

}  // namespace posecast
