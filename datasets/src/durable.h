// fsync for the dataset writers. The policy (dataset_writer.h): frame files are not synced one
// by one; when a sequence is finished, its file system is synced once (syncfs), before the
// records that vouch for the frames are renamed into place, each synced with its folder.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>

#include "posecast/core/status.h"

namespace posecast {

/// fsync of a file or folder by path (opened read-only). Errors name the path.
Status FsyncPath(const std::string& path);

/// Syncs the whole file system holding `path` (Linux syncfs; elsewhere sync). One call costs
/// about one journal commit plus the writeback of what is dirty, where an fsync of each of a
/// sequence's hundreds of frame files costs a commit each.
Status SyncFileSystemOf(const std::string& path);

/// The bytes of the regular file `path`, refused (naming the path and the size) when it is not
/// a regular file or is larger than `max_bytes`.
StatusOr<std::string> ReadFileCapped(const std::string& path, uint64_t max_bytes);

/// Makes `to` (which must not exist) the same file as `from`: a hard link where the file
/// system allows one, else a copy. Errors name both paths.
Status LinkOrCopy(const std::string& from, const std::string& to);

/// Replaces `path` with `contents` atomically (AtomicFile); with `sync`, the temporary is
/// fsynced before the rename and the folder after it, so the new file survives a power loss.
Status WriteAllDurably(const std::string& path, std::string_view contents, bool sync);

}  // namespace posecast
