#include "posecast/core/data_paths.h"

#include <cstdlib>
#include <filesystem>

namespace posecast {

std::string DataDir() {
  if (const char* env = std::getenv("POSECAST_DATA_DIR"); env && *env) return env;
  std::error_code ec;
  if (std::filesystem::is_directory(POSECAST_SOURCE_DATA_DIR, ec)) return POSECAST_SOURCE_DATA_DIR;
  return POSECAST_INSTALL_DATA_DIR;
}

std::string DataPath(const std::string& relative) {
  return (std::filesystem::path(DataDir()) / relative).string();
}

const char* PosecastVersion() { return POSECAST_VERSION; }

}  // namespace posecast
