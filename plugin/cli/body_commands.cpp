#include "cli_commands.h"

namespace posecast::cli {

void AddBodyCommands(CLI::App& app, CommandRegistry& registry) {
  CLI::App* body = app.add_subcommand("body", "Inspect and pose rigged body meshes");
  body->require_subcommand(1);
}

}  // namespace posecast::cli
