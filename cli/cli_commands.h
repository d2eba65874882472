// Registration of the CLI's subcommand families.
#pragma once

#include <CLI/CLI.hpp>

#include <functional>
#include <string>

#include "posecast/core/status.h"

namespace posecast::cli {

/// Collects the action of the subcommand the user chose; Run() executes it and turns a failed
/// Status into one line on stderr and exit code 1.
class CommandRegistry {
 public:
  /// Binds an action to a subcommand; it runs when that subcommand was parsed.
  void Bind(CLI::App* command, std::function<Status()> action);
  int Run() const;

 private:
  std::vector<std::pair<CLI::App*, std::function<Status()>>> actions_;
};

/// A path as the user gave it when it exists, else the same relative path in the first folder
/// of the data search path that has it (so `--body bodies/cesium-man.glb` works from anywhere),
/// else the path as given so that errors name what the user typed.
std::string ResolveInput(const std::string& path);

/// `--data DIR` on every command and `posecast data [RELATIVE]` (data_command.cpp).
void AddDataCommands(CLI::App& app, CommandRegistry& registry);
void AddBodyCommands(CLI::App& app, CommandRegistry& registry);
void AddMocapCommands(CLI::App& app, CommandRegistry& registry);
void AddGenerateCommands(CLI::App& app, CommandRegistry& registry);
/// `posecast score`: pose-prediction metrics against generated ground truth.
void AddScoreCommands(CLI::App& app, CommandRegistry& registry);
/// `posecast plugin info [PATH]` (plugin_command.cpp).
void AddPluginCommands(CLI::App& app, CommandRegistry& registry);
/// `posecast train`, `estimate` and `evaluate`: the chapter-2 experiment (evaluate_command.cpp).
void AddExperimentCommands(CLI::App& app, CommandRegistry& registry);
/// `posecast sensor [PRESET]`: a preset and its wall noise against distance (sensor_command.cpp).
void AddSensorCommands(CLI::App& app, CommandRegistry& registry);
/// `posecast viewpoint train` and `viewpoint evaluate` (viewpoint_command.cpp).
void AddViewpointCommands(CLI::App& app, CommandRegistry& registry);

}  // namespace posecast::cli
