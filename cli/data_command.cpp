// `posecast --data DIR` (before or after any subcommand) and `posecast data [RELATIVE]`: the data
// search path, and which file of it a relative data path resolves to.
#include <cstdio>
#include <filesystem>
#include <string>

#include "cli_commands.h"
#include "posecast/bodies/joint_map.h"
#include "posecast/core/data_paths.h"

namespace posecast::cli {

static Status ShowDataPath(const std::string& relative) {
  std::printf("data search path (first match wins):\n");
  int i = 0;
  for (const DataFolder& f : DataSearchPath())
    std::printf("  %d. %-10s %s%s\n", ++i,
                f.origin == "POSECAST_DATA_PATH" ? "path" : f.origin.c_str(), f.path.c_str(),
                f.exists ? "" : "  (does not exist)");
  if (!relative.empty()) {
    std::error_code ec;
    const std::string found = DataPath(relative);
    if (!std::filesystem::exists(found, ec))
      return NotFoundError(relative + ": in no folder of the data search path (searched " +
                           DataCandidatesText(relative) + ")");
    std::printf("%s: %s\n", relative.c_str(), found.c_str());
    return Status::Ok();
  }
  // the joint maps, the data a user most often adds, with the folder each came from
  StatusOr<std::vector<JointMap>> maps = LoadJointMaps();
  if (!maps.ok()) return maps.status();
  std::printf("joint maps:\n");
  for (const JointMap& m : *maps) std::printf("  %-22s %s\n", m.name.c_str(), m.source.c_str());
  return Status::Ok();
}

void AddDataCommands(CLI::App& app, CommandRegistry& registry) {
  app.add_option_function<std::string>(
         "--data", [](const std::string& dir) { AddDataFolder(dir); },
         "a data folder searched before $POSECAST_DATA_PATH, the user's folder "
         "(~/.local/share/posecast) and the shipped data; it holds the shipped tree's relative "
         "paths (maps/, presets/, bodies/, mocap/, props/); repeatable, the first is searched "
         "first")
      ->type_name("DIR")
      ->check(CLI::ExistingDirectory)
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
  // `posecast generate --data DIR` as well as `posecast --data DIR generate`
  app.fallthrough();

  auto* data = app.add_subcommand(
      "data", "print the data search path and the joint maps it holds, or where RELATIVE is found");
  static std::string relative;
  data->add_option("relative", relative,
                   "a path relative to a data folder, e.g. maps/cmu.yaml or presets/sr4000.yaml");
  registry.Bind(data, [] { return ShowDataPath(relative); });
}

}  // namespace posecast::cli
