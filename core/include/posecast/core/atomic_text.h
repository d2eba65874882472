// Writing whole files so that a reader never sees a half-written one.
#pragma once

#include <string>

#include "posecast/core/status.h"

namespace posecast {

/// Writes `contents` to "<path>.tmp-<pid>" in the same folder, flushes it, then renames it onto
/// `path`. On any failure the temporary file is removed and an IoError names the path.
Status WriteFileAtomically(const std::string& path, const std::string& contents);

}  // namespace posecast
