// posecast: the command-line host. Each subcommand family lives in its own file and registers
// itself here; every command exits 0 on success and prints one line to stderr on failure.
#include <CLI/CLI.hpp>

#include <cstdio>

#include "cli_commands.h"
#include "posecast/core/data_paths.h"

int main(int argc, char** argv) {
  CLI::App app{"posecast: synthetic time-of-flight depth of posed human bodies, with ground truth"};
  app.set_version_flag("--version", std::string("posecast ") + posecast::PosecastVersion());
  app.require_subcommand(1);
  posecast::cli::CommandRegistry registry;
  posecast::cli::AddDataCommands(app, registry);
  posecast::cli::AddBodyCommands(app, registry);
  posecast::cli::AddMocapCommands(app, registry);
  posecast::cli::AddGenerateCommands(app, registry);
  posecast::cli::AddScoreCommands(app, registry);
  posecast::cli::AddPluginCommands(app, registry);
  posecast::cli::AddExperimentCommands(app, registry);
  posecast::cli::AddViewpointCommands(app, registry);
  posecast::cli::AddSensorCommands(app, registry);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  return registry.Run();
}
