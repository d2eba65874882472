// What the CLI tests share: a file's bytes, every file a run wrote, and one shell command run
// with its output kept (the tests run the real `posecast` binary as a user would).
#pragma once

#include <sys/wait.h>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>

namespace posecast::testing {

/// The bytes of `path`; empty when it cannot be read.
inline std::string ReadAll(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

/// Every regular file under `root`, by its path relative to root, with its bytes.
inline std::map<std::string, std::string> Files(const std::filesystem::path& root) {
  std::map<std::string, std::string> files;
  for (const auto& e : std::filesystem::recursive_directory_iterator(root))
    if (e.is_regular_file())
      files[std::filesystem::relative(e.path(), root).string()] = ReadAll(e.path());
  return files;
}

/// Runs `command` through the shell with stdout and stderr into `log`; the exit code (-1 when
/// it died of a signal), with the log's text in *out when given.
inline int RunLogged(const std::string& command, const std::filesystem::path& log,
                     std::string* out = nullptr) {
  const int rc = std::system((command + " > " + log.string() + " 2>&1").c_str());
  if (out) *out = ReadAll(log);
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

}  // namespace posecast::testing
