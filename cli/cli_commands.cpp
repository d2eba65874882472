#include "cli_commands.h"

#include <cstdio>
#include <exception>
#include <filesystem>
#include <new>

#include "posecast/core/data_paths.h"

namespace posecast::cli {

std::string ResolveInput(const std::string& path) {
  std::error_code ec;
  if (std::filesystem::exists(path, ec)) return path;
  if (std::filesystem::path(path).is_relative()) {
    const std::string shipped = DataPath(path);
    if (std::filesystem::exists(shipped, ec)) return shipped;
  }
  return path;
}

// "posecast body pose": the chain of parsed subcommand names
static std::string CommandPath(const CLI::App* command) {
  std::string path = command->get_name();
  for (const CLI::App* p = command->get_parent(); p && p->get_parent(); p = p->get_parent())
    path = p->get_name() + " " + path;
  return "posecast " + path;
}

void CommandRegistry::Bind(CLI::App* command, std::function<Status()> action) {
  actions_.emplace_back(command, std::move(action));
}

int CommandRegistry::Run() const {
  for (const auto& [command, action] : actions_) {
    if (!command->parsed()) continue;
    Status status;
    try {
      status = action();
    } catch (const std::bad_alloc&) {
      // a size the checks let through still needed more memory than the machine gave
      status = InternalError(
          "out of memory: an allocation failed (lower the sensor size, the frames, the threads "
          "or the scenario's sequences)");
    } catch (const std::exception& e) {
      status = InternalError(e.what());
    }
    if (!status.ok()) {
      std::fprintf(stderr, "%s: %s\n", CommandPath(command).c_str(), status.message().c_str());
      // an estimate of a frame without a person is told apart from a failure
      return status.code() == StatusCode::kNoPerson ? 3 : 1;
    }
    return 0;
  }
  return 0;
}

}  // namespace posecast::cli
