// The plug-in's key-value configuration (plugin/src/config.h, what create() of the C ABI
// parses): the input is lines "key=value" (a value may hold '=' but no newline), passed as
// pairs to ParseConfiguration, whose scenario_yaml key reaches the scenario parser too; a
// configuration that parses has each sensor's preset resolved with the sensor.* overrides.
#include <cstddef>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "config.h"
#include "fuzz_file.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  std::vector<std::pair<std::string, std::string>> pairs;
  size_t start = 0;
  while (start < text.size()) {
    size_t end = text.find('\n', start);
    if (end == std::string::npos) end = text.size();
    const std::string line = text.substr(start, end - start);
    const size_t eq = line.find('=');
    if (eq == std::string::npos) {
      pairs.emplace_back(line, "");
    } else {
      // "\n" in a value is written "\\n", so that scenario_yaml can hold a whole scenario
      std::string value = line.substr(eq + 1);
      for (size_t at = value.find("\\n"); at != std::string::npos; at = value.find("\\n", at + 1))
        value.replace(at, 2, "\n");
      pairs.emplace_back(line.substr(0, eq), value);
    }
    start = end + 1;
  }
  posecast::StatusOr<posecast::plugin::Configuration> config =
      posecast::plugin::ParseConfiguration(pairs);
  posecast::fuzz::CheckErrorMessage(config.status());
  if (config.ok()) {
    // the sensor.* values are checked when Simulation::Create resolves each sensor's preset
    for (const posecast::ScenarioSensor& sensor : config->scenario.sensors)
      posecast::fuzz::CheckErrorMessage(
          posecast::ResolveSensorPreset(config->scenario, sensor).status());
  }
  return 0;
}
