#include "posecast/renderer/sensor_preset.h"

#include <cerrno>
#include <cmath>
#include <fstream>
#include <functional>
#include <map>
#include <set>
#include <sstream>

#include <yaml-cpp/yaml.h>

#include "posecast/core/data_paths.h"

namespace posecast {
namespace {

constexpr double kPi = 3.14159265358979323846;

enum class FieldType { kInt, kDouble, kBool };

// one settable key: how to check its text and where it goes
struct Field {
  const char* key;
  FieldType type;
  double lo, hi;
  bool lo_open;  // (lo, hi] instead of [lo, hi]
  const char* unit;
  const char* description;
  std::function<void(SensorPreset*, double)> set;
};

std::string FormatNumber(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

std::string Expected(const Field& f) {
  if (f.type == FieldType::kBool) return "true or false";
  std::string what = f.type == FieldType::kInt ? "an integer in " : "a number in ";
  what += (f.lo_open ? "(" : "[") + FormatNumber(f.lo) + ", " + FormatNumber(f.hi) + "]";
  if (*f.unit) what += std::string(" ") + f.unit;
  return what;
}

double FocalFromFov(int size, double fov_deg) {
  return 0.5 * size / std::tan(0.5 * fov_deg * kPi / 180.0);
}

const std::vector<Field>& Fields() {
  using P = SensorPreset;
  static const std::vector<Field>* fields = new std::vector<Field>{
      // image size first: fov and the default principal point depend on it
      {"width", FieldType::kInt, 1, 16384, false, "pixels", "image columns",
       [](P* p, double v) { p->intrinsics.width = static_cast<int>(v); }},
      {"height", FieldType::kInt, 1, 16384, false, "pixels", "image rows",
       [](P* p, double v) { p->intrinsics.height = static_cast<int>(v); }},
      {"fov_x_deg", FieldType::kDouble, 0, 179, true, "degrees",
       "full horizontal field of view; sets fx from width",
       [](P* p, double v) { p->intrinsics.fx = FocalFromFov(p->intrinsics.width, v); }},
      {"fov_y_deg", FieldType::kDouble, 0, 179, true, "degrees",
       "full vertical field of view; sets fy from height",
       [](P* p, double v) { p->intrinsics.fy = FocalFromFov(p->intrinsics.height, v); }},
      {"fx", FieldType::kDouble, 0, 1e6, true, "pixels", "horizontal focal length",
       [](P* p, double v) { p->intrinsics.fx = v; }},
      {"fy", FieldType::kDouble, 0, 1e6, true, "pixels", "vertical focal length",
       [](P* p, double v) { p->intrinsics.fy = v; }},
      {"cx", FieldType::kDouble, -1e5, 1e5, false, "pixels",
       "principal point column ((0, 0) = centre of the upper-left pixel)",
       [](P* p, double v) { p->intrinsics.cx = v; }},
      {"cy", FieldType::kDouble, -1e5, 1e5, false, "pixels", "principal point row",
       [](P* p, double v) { p->intrinsics.cy = v; }},
      {"frame_rate_hz", FieldType::kDouble, 0, 10000, true, "Hz", "frames per second",
       [](P* p, double v) { p->frame_rate_hz = v; }},
      {"integration_time_s", FieldType::kDouble, 0, 10, false, "s",
       "exposure per frame for motion blur; 0 = 1 / frame rate",
       [](P* p, double v) { p->integration_time_s = v; }},
      {"min_range_m", FieldType::kDouble, 0, 1000, false, "m", "closest valid radial range",
       [](P* p, double v) { p->min_range_m = v; }},
      {"max_range_m", FieldType::kDouble, 0, 1000, true, "m", "farthest valid radial range",
       [](P* p, double v) { p->max_range_m = v; }},
      {"modulation_frequency_hz", FieldType::kDouble, 1e5, 1e10, false, "Hz",
       "modulation frequency of the phasor model",
       [](P* p, double v) { p->modulation_frequency_hz = v; }},
      {"unambiguous_range_m", FieldType::kDouble, 0, 1e4, false, "m",
       "distance at which the phase wraps; 0 = c / (2 f)",
       [](P* p, double v) { p->unambiguous_range_m = v; }},
      {"depth_step_m", FieldType::kDouble, 0, 1, true, "m", "quantisation step of depth z",
       [](P* p, double v) { p->depth_step_m = v; }},
      {"noise.reference_range_m", FieldType::kDouble, 0, 100, true, "m",
       "range at which sigma_ref_m holds",
       [](P* p, double v) { p->noise.reference_range_m = v; }},
      {"noise.reference_reflectivity", FieldType::kDouble, 0, 1, true, "",
       "reflectivity of the reference target",
       [](P* p, double v) { p->noise.reference_reflectivity = v; }},
      {"noise.reflectivity_body", FieldType::kDouble, 0, 1, false, "",
       "reflectivity of the body at the sensor wavelength",
       [](P* p, double v) { p->noise.reflectivity_body = v; }},
      {"noise.reflectivity_occluder", FieldType::kDouble, 0, 1, false, "",
       "reflectivity of occluders",
       [](P* p, double v) { p->noise.reflectivity_occluder = v; }},
      {"noise.vignetting", FieldType::kBool, 0, 1, false, "", "cos^4 amplitude fall-off",
       [](P* p, double v) { p->noise.vignetting = v != 0; }},
      {"noise.axial", FieldType::kBool, 0, 1, false, "", "axial range noise",
       [](P* p, double v) { p->noise.axial = v != 0; }},
      {"noise.sigma_ref_m", FieldType::kDouble, 0, 1, false, "m",
       "1-sigma range noise of the reference target",
       [](P* p, double v) { p->noise.sigma_ref_m = v; }},
      {"noise.mixed_pixels", FieldType::kBool, 0, 1, false, "",
       "phasor sum of sub-pixel returns",
       [](P* p, double v) { p->noise.mixed_pixels = v != 0; }},
      {"noise.dropout", FieldType::kBool, 0, 1, false, "", "low-amplitude dropout",
       [](P* p, double v) { p->noise.dropout = v != 0; }},
      {"noise.dropout_amplitude", FieldType::kDouble, 0, 10, false, "",
       "relative amplitude below which a pixel is invalid",
       [](P* p, double v) { p->noise.dropout_amplitude = v; }},
      {"noise.amplitude_sigma", FieldType::kDouble, 0, 10, false, "",
       "1-sigma noise of the measured relative amplitude",
       [](P* p, double v) { p->noise.amplitude_sigma = v; }},
      {"noise.phase_wrapping", FieldType::kBool, 0, 1, false, "",
       "range modulo the unambiguous range",
       [](P* p, double v) { p->noise.phase_wrapping = v != 0; }},
      {"noise.range_limits", FieldType::kBool, 0, 1, false, "",
       "invalidate readings outside [min_range_m, max_range_m]",
       [](P* p, double v) { p->noise.range_limits = v != 0; }},
      {"noise.quantisation", FieldType::kBool, 0, 1, false, "", "round depth to depth_step_m",
       [](P* p, double v) { p->noise.quantisation = v != 0; }},
      {"noise.wiggling", FieldType::kBool, 0, 1, false, "", "systematic wiggling error",
       [](P* p, double v) { p->noise.wiggling = v != 0; }},
      {"noise.wiggling_amplitude_m", FieldType::kDouble, 0, 0.1, false, "m",
       "amplitude of the wiggling sinusoid",
       [](P* p, double v) { p->noise.wiggling_amplitude_m = v; }},
      {"noise.wiggling_phase_rad", FieldType::kDouble, -2 * kPi, 2 * kPi, false, "rad",
       "phase of the wiggling sinusoid",
       [](P* p, double v) { p->noise.wiggling_phase_rad = v; }},
      {"noise.outliers", FieldType::kBool, 0, 1, false, "", "sparse random-range outliers",
       [](P* p, double v) { p->noise.outliers = v != 0; }},
      {"noise.outlier_probability", FieldType::kDouble, 0, 1, false, "",
       "probability that a valid pixel is an outlier",
       [](P* p, double v) { p->noise.outlier_probability = v; }},
      {"noise.subsamples", FieldType::kInt, 1, 8, false, "per axis",
       "sub-pixel samples per axis for mixed pixels",
       [](P* p, double v) { p->noise.subsamples = static_cast<int>(v); }},
  };
  return *fields;
}

const Field* FindField(const std::string& key) {
  for (const Field& f : Fields())
    if (key == f.key) return &f;
  return nullptr;
}

// parses and range-checks a value; the message names the key and what was expected
Status ParseValue(const Field& f, const std::string& text, double* out) {
  auto bad = [&]() {
    return InvalidArgumentError("'" + std::string(f.key) + "' must be " + Expected(f) +
                                ", got '" + text + "'");
  };
  if (f.type == FieldType::kBool) {
    static const std::set<std::string> yes = {"true", "True", "TRUE", "1", "yes", "on"};
    static const std::set<std::string> no = {"false", "False", "FALSE", "0", "no", "off"};
    if (yes.count(text)) *out = 1;
    else if (no.count(text)) *out = 0;
    else return bad();
    return Status::Ok();
  }
  if (text.empty()) return bad();
  char* end = nullptr;
  errno = 0;
  const double v = std::strtod(text.c_str(), &end);
  if (errno != 0 || end != text.c_str() + text.size() || !std::isfinite(v)) return bad();
  if (f.type == FieldType::kInt && v != std::floor(v)) return bad();
  const bool low_ok = f.lo_open ? v > f.lo : v >= f.lo;
  if (!low_ok || v > f.hi) return bad();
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
        return InvalidArgumentError(Where(source, kv.first.Mark()) + "duplicate key '" + key +
                                    "'");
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
    auto it = flat.find(f.key);
    if (it == flat.end()) continue;
    double v = 0;
    Status s = ParseValue(f, it->second.text, &v);
    if (!s.ok()) return InvalidArgumentError(Where(source, it->second.mark) + s.message());
    f.set(&preset, v);
    if (f.key == std::string("height")) {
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
  return integration_time_s > 0 ? integration_time_s : 1.0 / frame_rate_hz;
}

std::vector<SensorPresetKey> SensorPresetKeys() {
  std::vector<SensorPresetKey> keys;
  for (const Field& f : Fields()) keys.push_back({f.key, Expected(f), f.description});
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
  return Status::Ok();
}

StatusOr<SensorPreset> ParseSensorPreset(const std::string& yaml_text,
                                         const std::string& source) {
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
  std::ifstream in(path);
  if (!in) {
    if (LooksLikePath(name_or_path)) return NotFoundError(path + ": cannot open sensor preset");
    return NotFoundError("unknown sensor preset '" + name_or_path + "': cannot open " + path);
  }
  std::stringstream text;
  text << in.rdbuf();
  POSECAST_ASSIGN_OR_RETURN(SensorPreset preset, ParseSensorPreset(text.str(), path));
  if (preset.name.empty() && !LooksLikePath(name_or_path)) preset.name = name_or_path;
  return preset;
}

Status ApplySensorOverride(const std::string& key, const std::string& value,
                           SensorPreset* preset) {
  POSECAST_CHECK(preset != nullptr);
  if (key == "name") {
    preset->name = value;
    return Status::Ok();
  }
  const Field* f = FindField(key);
  if (!f) return InvalidArgumentError("unknown sensor key '" + key + "' (see SensorPresetKeys())");
  double v = 0;
  POSECAST_RETURN_IF_ERROR(ParseValue(*f, value, &v));
  SensorPreset changed = *preset;
  f->set(&changed, v);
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
