#include "cli_commands.h"

#include <cstdio>
#include <exception>

namespace posecast::cli {

void CommandRegistry::Bind(CLI::App* command, std::function<Status()> action) {
  actions_.emplace_back(command, std::move(action));
}

int CommandRegistry::Run() const {
  for (const auto& [command, action] : actions_) {
    if (!command->parsed()) continue;
    Status status;
    try {
      status = action();
    } catch (const std::exception& e) {
      status = InternalError(e.what());
    }
    if (!status.ok()) {
      std::fprintf(stderr, "posecast %s: %s\n", command->get_name().c_str(),
                   status.message().c_str());
      return 1;
    }
    return 0;
  }
  return 0;
}

}  // namespace posecast::cli
