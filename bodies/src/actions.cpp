#include "posecast/bodies/actions.h"

#include <yaml-cpp/yaml.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "posecast/core/data_paths.h"
#include "posecast/core/file_read.h"

namespace posecast {
namespace {

std::string At(const std::string& source, const YAML::Mark& m) {
  return source + ":" + std::to_string(m.line + 1) + ":" + std::to_string(m.column + 1);
}

bool ValidLabel(const std::string& s) {
  if (s.empty() || s.front() == '-' || s.back() == '-') return false;
  for (char c : s)
    if (!((c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '-')) return false;
  return true;
}

}  // namespace

StatusOr<std::string> ActionManifest::LabelFor(const std::string& clip_path) const {
  namespace fs = std::filesystem;
  std::error_code ec;
  fs::path rel =
      fs::relative(fs::weakly_canonical(clip_path, ec), fs::weakly_canonical(folder, ec), ec);
  const std::string key = ec ? clip_path : rel.generic_string();
  const auto it = labels.find(key);
  if (it == labels.end())
    return NotFoundError(folder + "/actions.yaml: no action label for clip '" + key + "'");
  return it->second;
}

StatusOr<ActionManifest> ParseActionManifest(const std::string& yaml_text,
                                             const std::string& source, const std::string& folder) {
  ActionManifest manifest;
  manifest.folder = folder;
  try {
    const YAML::Node root = YAML::Load(yaml_text);
    if (!root.IsMap()) return InvalidArgumentError(source + ": expected a YAML mapping");
    bool have_schema = false;
    for (const auto& kv : root) {
      const std::string key = kv.first.as<std::string>();
      if (key == "schema") {
        if (kv.second.as<std::string>() != "posecast.actions/1")
          return InvalidArgumentError(At(source, kv.second.Mark()) +
                                      ": 'schema' must be posecast.actions/1");
        have_schema = true;
      } else if (key == "clips") {
        if (!kv.second.IsMap())
          return InvalidArgumentError(At(source, kv.second.Mark()) +
                                      ": 'clips' must map clip paths to action labels");
        for (const auto& c : kv.second) {
          const std::string clip = c.first.as<std::string>();
          const std::string label = c.second.as<std::string>();
          if (!ValidLabel(label))
            return InvalidArgumentError(At(source, c.second.Mark()) + ": label '" + label +
                                        "' of '" + clip +
                                        "' must be lowercase words joined by '-'");
          if (!manifest.labels.emplace(clip, label).second)
            return InvalidArgumentError(At(source, c.first.Mark()) + ": clip '" + clip +
                                        "' listed twice");
        }
      } else {
        return InvalidArgumentError(At(source, kv.first.Mark()) + ": unknown key '" + key +
                                    "' (expected schema, clips)");
      }
    }
    if (!have_schema) return InvalidArgumentError(source + ": missing key 'schema'");
  } catch (const YAML::Exception& e) {
    return InvalidArgumentError(At(source, e.mark) + ": " + e.msg);
  }
  return manifest;
}

StatusOr<ActionManifest> LoadActionManifest(const std::string& path_in) {
  const std::string path = path_in.empty() ? DataPath("mocap/actions.yaml") : path_in;
  POSECAST_ASSIGN_OR_RETURN(const std::string text,
                            ReadInputFile(path, uint64_t{16} << 20, "action manifest"));
  return ParseActionManifest(text, path, std::filesystem::path(path).parent_path().string());
}

}  // namespace posecast
