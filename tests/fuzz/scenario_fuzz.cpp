// Scenario YAML (scenarios/scenario.h): ParseScenario on the bytes, paths resolved but not
// required to exist (so that a scenario naming the shipped bodies and clips parses without
// reading them: the mesh and BVH readers have their own targets).
#include <cstddef>
#include <cstdint>
#include <string>

#include "fuzz_file.h"
#include "posecast/scenarios/scenario.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  posecast::ScenarioParseOptions options;
  options.check_files_exist = false;
  posecast::StatusOr<posecast::Scenario> scenario =
      posecast::ParseScenario(text, "fuzz.yaml", options);
  posecast::fuzz::CheckErrorMessage(scenario.status());
  if (scenario.ok()) {
    // what generate asks of a parsed scenario next: each sensor's preset with its overrides
    for (const posecast::ScenarioSensor& sensor : scenario->sensors)
      posecast::fuzz::CheckErrorMessage(posecast::ResolveSensorPreset(*scenario, sensor).status());
    posecast::fuzz::CheckErrorMessage(posecast::ScenarioMotionBlurSubframes(*scenario).status());
  }
  return 0;
}
