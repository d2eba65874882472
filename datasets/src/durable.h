// fsync for the dataset writers. The policy (dataset_writer.h): frame files are not synced one
// by one; a sequence's files and folders are synced when the sequence is finished, before the
// records that vouch for them are renamed into place.
#pragma once

#include <string>
#include <string_view>

#include "posecast/core/status.h"

namespace posecast {

/// fsync of a file or folder by path (opened read-only). Errors name the path.
Status FsyncPath(const std::string& path);

/// Replaces `path` with `contents` atomically (AtomicFile); with `sync`, the temporary is
/// fsynced before the rename and the folder after it, so the new file survives a power loss.
Status WriteAllDurably(const std::string& path, std::string_view contents, bool sync);

}  // namespace posecast
