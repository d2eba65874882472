#include "cli_commands.h"

namespace posecast::cli {

void AddMocapCommands(CLI::App& app, CommandRegistry& registry) {
  CLI::App* mocap = app.add_subcommand("mocap", "Inspect motion capture and export joints");
  mocap->require_subcommand(1);
}

}  // namespace posecast::cli
