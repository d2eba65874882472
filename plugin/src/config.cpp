#include "config.h"

#include <cerrno>
#include <cstdlib>
#include <map>
#include <set>

#include "posecast/renderer/sensor_preset.h"

namespace posecast::plugin {
namespace {

constexpr const char* kSensorPrefix = "sensor.";

// the config key of a preset key: "sensor.<key>"
std::string SensorKey(const std::string& preset_key) { return kSensorPrefix + preset_key; }

// the ABI's name of a preset key's value type
const char* TypeName(SensorKeyType type) {
  switch (type) {
    case SensorKeyType::kBool: return "bool";
    case SensorKeyType::kInteger: return "int";
    case SensorKeyType::kNumber: return "number";
    case SensorKeyType::kChoice: return "enum";
  }
  return "string";
}

ConfigKey FromPresetKey(const SensorPresetKey& k) {
  ConfigKey c;
  c.name = SensorKey(k.key);
  c.type = TypeName(k.type);
  c.unit = k.unit;
  c.default_value = "";  // the scenario sensor's preset value
  c.help = k.description + "; " + k.Expected() + "; overrides the preset of every sensor";
  return c;
}

bool ParseInt64(const std::string& text, long long lo, long long hi, long long* out) {
  if (text.empty() || text.size() > 20) return false;
  char* end = nullptr;
  errno = 0;
  const long long v = std::strtoll(text.c_str(), &end, 10);
  if (errno != 0 || *end != '\0' || v < lo || v > hi) return false;
  *out = v;
  return true;
}

bool ParseUint64(const std::string& text, uint64_t* out) {
  if (text.empty() || text[0] == '-' || text[0] == '+' || text.size() > 20) return false;
  char* end = nullptr;
  errno = 0;
  const unsigned long long v = std::strtoull(text.c_str(), &end, 10);
  if (errno != 0 || *end != '\0') return false;
  *out = v;
  return true;
}

Status KeyError(const std::string& key, const std::string& what) {
  return InvalidArgumentError("config key '" + key + "': " + what);
}

// adds the sensor.* overrides to every sensor; ResolveSensorPreset checks them, naming the key
void ApplySensorKeys(const std::map<std::string, std::string>& overrides, Scenario* scenario) {
  for (ScenarioSensor& sensor : scenario->sensors) {
    for (const auto& [key, value] : overrides)
      sensor.overrides[key] = ScenarioValue{value, 0, 0, "config key '" + SensorKey(key) + "'"};
  }
}

}  // namespace

const std::vector<ConfigKey>& ConfigKeys() {
  static const std::vector<ConfigKey>* keys = [] {
    auto* k = new std::vector<ConfigKey>{
        {"scenario", "path", "", "",
         "scenario YAML file (schema of scenarios/README.md); neither this nor scenario_yaml = "
         "the shipped default scenario"},
        {"scenario_yaml", "string", "", "", "the scenario as inline YAML text, instead of a file"},
        {"base_dir", "path", "", "",
         "folder for relative paths of scenario_yaml, tried before the shipped data folder"},
        {"sequence", "int", "0", "",
         "sequence index in [0, sequence_count): clips x bodies x sensors, in scenario order"},
        {"seed", "uint64", "", "", "random seed of the run; empty = the scenario's seed"},
        {"noise", "bool", "", "",
         "master switch of the ToF effects; empty = the scenario's noise.enabled"},
        {"threads", "int", "0", "", "render and estimate threads in [0, 256]; 0 = one per core"},
        {"backend", "enum", "embree", "", "renderer: embree or osmesa"},
    };
    for (const SensorPresetKey& p : SensorPresetKeys()) k->push_back(FromPresetKey(p));
    return k;
  }();
  return *keys;
}

StatusOr<Configuration> ParseConfiguration(
    const std::vector<std::pair<std::string, std::string>>& pairs) {
  std::map<std::string, std::string> fixed, sensor;
  std::set<std::string> known;
  for (const ConfigKey& k : ConfigKeys()) known.insert(k.name);
  for (const auto& [key, value] : pairs) {
    if (!known.count(key))
      return InvalidArgumentError("unknown config key '" + key +
                                  "' (posecast plugin info lists the keys)");
    const bool is_sensor = key.rfind(kSensorPrefix, 0) == 0;
    auto& target = is_sensor ? sensor : fixed;
    const std::string name =
        is_sensor ? key.substr(std::char_traits<char>::length(kSensorPrefix)) : key;
    if (!target.emplace(name, value).second) return KeyError(key, "given more than once");
  }
  auto get = [&](const char* key) -> const std::string* {
    auto it = fixed.find(key);
    return it == fixed.end() ? nullptr : &it->second;
  };

  Configuration c;
  const std::string* path = get("scenario");
  const std::string* yaml = get("scenario_yaml");
  const std::string* base_dir = get("base_dir");
  if (path && yaml) return KeyError("scenario_yaml", "give either 'scenario' or 'scenario_yaml'");
  if (base_dir && !yaml) return KeyError("base_dir", "applies to 'scenario_yaml' only");
  if (path) {
    if (path->empty()) return KeyError("scenario", "expected a file path, got an empty value");
    StatusOr<Scenario> s = LoadScenario(*path);
    if (!s.ok()) return s.status().WithContext("config key 'scenario'");
    c.scenario = std::move(*s);
  } else if (yaml) {
    ScenarioParseOptions options;
    if (base_dir) options.base_dir = *base_dir;
    StatusOr<Scenario> s = ParseScenario(*yaml, "scenario_yaml", options);
    if (!s.ok()) return s.status().WithContext("config key 'scenario_yaml'");
    c.scenario = std::move(*s);
  } else {
    StatusOr<Scenario> s = DefaultScenario();
    if (!s.ok()) return s.status().WithContext("the default scenario");
    c.scenario = std::move(*s);
  }

  if (const std::string* v = get("sequence")) {
    long long n = 0;
    if (!ParseInt64(*v, 0, INT32_MAX, &n))
      return KeyError("sequence", "expected an integer >= 0, got '" + *v + "'");
    c.sequence = static_cast<int>(n);
  }
  if (const std::string* v = get("seed"); v && !v->empty()) {
    uint64_t seed = 0;
    if (!ParseUint64(*v, &seed))
      return KeyError("seed", "expected an integer in [0, 2^64), got '" + *v + "'");
    c.options.seed = seed;
  }
  if (const std::string* v = get("noise"); v && !v->empty()) {
    if (*v == "true" || *v == "1" || *v == "on") {
      c.scenario.noise.enabled = true;
    } else if (*v == "false" || *v == "0" || *v == "off") {
      c.scenario.noise.enabled = false;
    } else {
      return KeyError("noise", "expected true or false, got '" + *v + "'");
    }
  }
  if (const std::string* v = get("threads")) {
    long long n = 0;
    if (!ParseInt64(*v, 0, 256, &n))
      return KeyError("threads", "expected an integer in [0, 256], got '" + *v + "'");
    c.options.threads = static_cast<int>(n);
  }
  if (const std::string* v = get("backend")) {
    if (*v == "embree") {
      c.options.backend = RendererBackend::kEmbree;
    } else if (*v == "osmesa") {
      c.options.backend = RendererBackend::kOsMesa;
    } else {
      return KeyError("backend", "expected embree or osmesa, got '" + *v + "'");
    }
  }
  ApplySensorKeys(sensor, &c.scenario);
  return c;
}

}  // namespace posecast::plugin
