// The plug-in's configuration: the keys create() accepts, and how key-value strings become a
// checked Scenario plus SimulationOptions. Private to the plug-in.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "posecast/core/status.h"
#include "posecast/scenarios/scenario.h"
#include "posecast/scenarios/simulation.h"

namespace posecast::plugin {

/// One configuration key as the ABI lists it (posecast_config_key).
struct ConfigKey {
  std::string name, type, default_value, unit, help;
};

/// Every key, fixed keys first, then "sensor.<key>" for each SensorPresetKeys() entry. Built
/// once; the strings live until the plug-in is unloaded.
const std::vector<ConfigKey>& ConfigKeys();

/// What create() builds from its key-value pairs.
struct Configuration {
  Scenario scenario;
  SimulationOptions options;
  int sequence = 0;
};

/// Parses key-value pairs: unknown or repeated keys, malformed or out-of-range values and
/// scenario errors fail with a message that starts with the key at fault. Two checks come later,
/// in Simulation::Create: the sensor.* values, when ResolveSensorPreset applies them to each
/// sensor's preset (their messages, too, start with "config key 'sensor.<key>'"), and the
/// sequence index, against the Simulation's sequence count.
StatusOr<Configuration> ParseConfiguration(
    const std::vector<std::pair<std::string, std::string>>& pairs);

}  // namespace posecast::plugin
