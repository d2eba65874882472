// The frames of `posecast generate` taken through the plug-in ABI the CLI ships, so the command
// line uses exactly what every other host gets.
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "plugin_host.h"
#include "posecast/datasets/generator.h"
#include "posecast/scenarios/scenario.h"

namespace posecast::cli {

/// A FrameSource that renders through a loaded posecast plug-in instance. The instance builds
/// the one Simulation of the run; the sequence list comes from its get_info() (ABI 1.2 names
/// each sequence's body, clip and sensor), the presets from the scenario the host parsed
/// (ResolveSensorPreset, as the Simulation resolves them).
class AbiFrameSource : public FrameSource {
 public:
  /// Creates an instance of `plugin` from the scenario (`scenario` parsed from `scenario_path`,
  /// or the embedded default when the path is empty) and the seed (when given). Errors carry
  /// the plug-in's message.
  static StatusOr<std::unique_ptr<AbiFrameSource>> Create(std::unique_ptr<LoadedPlugin> plugin,
                                                          Scenario scenario,
                                                          const std::string& scenario_path,
                                                          std::optional<uint64_t> seed);
  ~AbiFrameSource() override;

  const Scenario& scenario() const override { return scenario_; }
  uint64_t seed() const override { return seed_; }
  const std::vector<SequenceSpec>& sequences() const override { return sequences_; }
  const SensorPreset& preset(int sequence) const override {
    return presets_[sequences_[sequence].sensor];
  }
  StatusOr<SimulatedFrame> Render(int sequence, int frame) override;
  /// Renders straight into `out`'s buffers (resized, so a recycled frame allocates nothing).
  Status RenderInto(int sequence, int frame, SimulatedFrame* out) override;
  const LoadedPlugin& plugin() const { return *plugin_; }

 private:
  AbiFrameSource() = default;
  Status Check(posecast_status status, const char* what) const;
  // the sequence list and the sensors' presets, from get_info() of every sequence
  Status ReadSequences();

  std::unique_ptr<LoadedPlugin> plugin_;
  posecast_instance* instance_ = nullptr;
  Scenario scenario_;
  uint64_t seed_ = 0;
  std::vector<SequenceSpec> sequences_;
  std::vector<SensorPreset> presets_;  // per scenario sensor
  int sequence_ = -1;
};

}  // namespace posecast::cli
