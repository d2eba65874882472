// Writing a file so that readers see either the old file or the complete new one, never a
// half-written one: bytes go to "<path>.tmp-<pid>-<n>" in the same folder, and Commit() renames
// that temporary over <path>. An AtomicFile that is destroyed without a successful Commit()
// closes and removes its temporary, so a failed or abandoned write leaves nothing behind.
#pragma once

#include <cstddef>
#include <cstdio>
#include <string>
#include <string_view>

#include "posecast/core/status.h"

namespace posecast {

/// RAII guard of one atomically written file. Two ways to use it: Open() then Write() from
/// this process, or hand temp_path() to a library that creates the file itself (HDF5, libpng
/// through file()) and then Commit(). Every guard has its own temporary, so threads may write
/// the same path at once: the last Commit() wins and no temporary is left behind.
class AtomicFile {
 public:
  /// Prepares to replace `path`; nothing touches the disk yet.
  explicit AtomicFile(std::string path);
  AtomicFile(AtomicFile&& other) noexcept;
  AtomicFile& operator=(AtomicFile&& other) noexcept;
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;
  /// Removes the temporary unless Commit() succeeded.
  ~AtomicFile();

  /// The file that Commit() replaces.
  const std::string& path() const { return path_; }
  /// "<path>.tmp-<pid>-<n>", n counting the guards of this process.
  const std::string& temp_path() const { return temp_path_; }

  /// Creates (truncates) the temporary for binary writing.
  Status Open();
  /// The open temporary, or nullptr before Open().
  std::FILE* file() const { return file_; }
  /// Appends bytes to the open temporary.
  Status Write(const void* data, size_t size);
  Status Write(std::string_view text) { return Write(text.data(), text.size()); }

  /// Closes the temporary when this object opened it, checks that every write reached the
  /// operating system, and renames it over path(). Fails (and removes the temporary) when the
  /// temporary does not exist or the rename is refused.
  Status Commit();
  /// Closes and removes the temporary now.
  void Discard();
  bool committed() const { return committed_; }

  /// Replaces `path` with `contents` atomically (Open, Write, Commit).
  static Status WriteAll(const std::string& path, std::string_view contents);

 private:
  std::string path_;
  std::string temp_path_;
  std::FILE* file_ = nullptr;
  bool write_failed_ = false;
  bool committed_ = false;  // renamed over path_
  bool released_ = false;   // the temporary is gone: renamed or removed
};

/// When `file_name` (a name, not a path) is an AtomicFile temporary "<name>.tmp-<pid>-<n>",
/// returns true and sets *pid (when not null) to the process that made it.
bool ParseAtomicTempName(std::string_view file_name, long long* pid);

/// Removes the AtomicFile temporaries in `folder` (not in its subfolders) that a process which
/// is no longer running left behind: a write interrupted by a kill or a crash. Those of this
/// process and of any live process are kept, so a guard writing now is never disturbed. Returns
/// how many were removed; a missing folder has none.
int RemoveStaleTemporaries(const std::string& folder);

/// Checks, before any work, that a command can create `folder` (when missing) and write files
/// in it: the folder, or its nearest existing ancestor, must be a folder in which a file can be
/// created (a probe file, created and removed at once). The error names the folder and why.
Status CheckWritableFolder(const std::string& folder);

/// Checks, before any work, that `path` can be written as a file: it is not a folder, its
/// folder exists and a file can be created in it. The error names the path and why.
Status CheckWritableFile(const std::string& path);

}  // namespace posecast
