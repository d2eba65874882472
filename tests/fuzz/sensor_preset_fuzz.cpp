// Sensor preset YAML (renderer/sensor_preset.h): ParseSensorPreset on the bytes; a preset that
// parses is validated.
#include <cstddef>
#include <cstdint>
#include <string>

#include "fuzz_file.h"
#include "posecast/renderer/sensor_preset.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  posecast::StatusOr<posecast::SensorPreset> preset =
      posecast::ParseSensorPreset(text, "fuzz.yaml");
  posecast::fuzz::CheckErrorMessage(preset.status());
  if (preset.ok()) posecast::fuzz::CheckErrorMessage(posecast::ValidateSensorPreset(*preset));
  return 0;
}
