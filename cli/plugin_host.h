// How the posecast CLI finds its own plug-in: an explicit path, else POSECAST_PLUGIN_PATH, else
// beside the executable (a build tree) or in ../lib/posecast (an install tree), else the
// install directory compiled into the loader.
#pragma once

#include <memory>
#include <string>

#include "posecast/core/status.h"
#include "posecast/plugin/loader.h"

namespace posecast::cli {

/// A loaded plug-in that unloads itself.
class LoadedPlugin {
 public:
  /// Loads the plug-in at `path` (empty = search as above). The message names every candidate
  /// tried and why it was refused.
  static StatusOr<std::unique_ptr<LoadedPlugin>> Load(const std::string& path);
  ~LoadedPlugin() { posecast_plugin_unload(&plugin_); }
  LoadedPlugin(const LoadedPlugin&) = delete;
  LoadedPlugin& operator=(const LoadedPlugin&) = delete;

  const posecast_plugin& api() const { return *plugin_.api; }
  const char* path() const { return plugin_.path; }
  /// "loaded <path>: posecast 0.1.0, ABI 1.2"
  const std::string& report() const { return report_; }

 private:
  LoadedPlugin() = default;
  posecast_loaded_plugin plugin_{};
  std::string report_;
};

}  // namespace posecast::cli
