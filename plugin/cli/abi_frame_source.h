// The frames of `posecast generate` taken through the plug-in ABI the CLI ships, so the command
// line uses exactly what every other host gets.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "plugin_host.h"
#include "posecast/scenarios/generator.h"

namespace posecast::cli {

/// A FrameSource that renders through a loaded posecast plug-in instance.
class AbiFrameSource : public FrameSource {
 public:
  /// Creates an instance of `plugin` from the scenario (a file path, or the embedded default
  /// when empty) and the seed (when given). Errors carry the plug-in's message.
  static StatusOr<std::unique_ptr<AbiFrameSource>> Create(std::unique_ptr<LoadedPlugin> plugin,
                                                          const std::string& scenario_path,
                                                          std::optional<uint64_t> seed);
  ~AbiFrameSource() override;

  StatusOr<SimulatedFrame> Render(int sequence, int frame) override;
  const LoadedPlugin& plugin() const { return *plugin_; }

 private:
  AbiFrameSource() = default;
  Status Check(posecast_status status, const char* what) const;

  std::unique_ptr<LoadedPlugin> plugin_;
  posecast_instance* instance_ = nullptr;
  int sequence_ = -1;
  // buffers the plug-in writes into, reused from frame to frame
  std::vector<float> depth_, range_, amplitude_, ideal_depth_;
  std::vector<uint8_t> valid_, body_part_, hit_kind_, ideal_kind_, ideal_part_;
};

}  // namespace posecast::cli
