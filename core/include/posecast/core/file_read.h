// Reading a whole input file with a size cap. Every reader of a user's file (scenario, model,
// CSV, joint map, preset) goes through here, so a symlink to /dev/zero, a FIFO or a directory
// is refused by name instead of being read until memory runs out.
#pragma once

#include <cstdint>
#include <string>

#include "posecast/core/status.h"

namespace posecast {

/// Checks that `path` (symlinks followed) is a regular file of at most `max_bytes` bytes and
/// returns its size. `what` names the kind of file in the errors, e.g. "scenario":
/// "walk.yaml: is a character device, expected a regular scenario file",
/// "big.csv: 3221225472 bytes, more than the 1073741824 a CSV file may hold".
StatusOr<uint64_t> CheckInputFile(const std::string& path, uint64_t max_bytes, const char* what);

/// The bytes of `path`, after CheckInputFile. A file that grows while it is read is refused
/// too: at most max_bytes are ever held.
StatusOr<std::string> ReadInputFile(const std::string& path, uint64_t max_bytes, const char* what);

/// "1 GiB", "64 MiB" or "N bytes": a cap as the errors print it.
std::string ByteCapName(uint64_t bytes);

}  // namespace posecast
