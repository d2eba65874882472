#include "posecast/core/atomic_file.h"

#include <signal.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <utility>
#include <vector>

namespace posecast {
namespace {

// "<path>.tmp-<pid>-<n>": unique per process and per guard, so two threads writing the same
// path never share a temporary
std::string TempPathFor(const std::string& path) {
  static std::atomic<unsigned long long> counter{0};
  return path + ".tmp-" + std::to_string(static_cast<long long>(::getpid())) + "-" +
         std::to_string(counter.fetch_add(1));
}

// true unless the process is known to be gone (kill(pid, 0) answers "no such process")
bool ProcessMayBeRunning(long long pid) {
  if (pid <= 0 || pid > 0x7fffffffLL) return false;
  return ::kill(static_cast<pid_t>(pid), 0) == 0 || errno != ESRCH;
}

// a probe file created and removed in `folder`: the one test that sees read-only file systems
// and permissions as they are (root passes access(W_OK) on a read-only mount's folder too)
Status ProbeFolder(const std::string& folder, const std::string& what) {
  AtomicFile probe((std::filesystem::path(folder) / ".posecast-write-check").string());
  std::FILE* f = std::fopen(probe.temp_path().c_str(), "wb");
  if (!f) {
    return IoError(what + ": cannot write in " + folder + " (" + std::strerror(errno) + ")");
  }
  std::fclose(f);
  probe.Discard();
  return Status::Ok();
}

}  // namespace

bool ParseAtomicTempName(std::string_view name, long long* pid) {
  // "<name>.tmp-<pid>-<n>": a non-empty name, then the digits of pid and n
  const size_t tmp = name.rfind(".tmp-");
  if (tmp == std::string_view::npos || tmp == 0) return false;
  const std::string_view rest = name.substr(tmp + 5);
  const size_t dash = rest.find('-');
  if (dash == std::string_view::npos || dash == 0 || dash + 1 == rest.size()) return false;
  auto digits = [](std::string_view s) {
    for (char c : s)
      if (c < '0' || c > '9') return false;
    return s.size() <= 18;
  };
  if (!digits(rest.substr(0, dash)) || !digits(rest.substr(dash + 1))) return false;
  if (pid) *pid = std::stoll(std::string(rest.substr(0, dash)));
  return true;
}

int RemoveStaleTemporaries(const std::string& folder) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (!fs::is_directory(folder, ec)) return 0;
  const long long self = static_cast<long long>(::getpid());
  std::vector<fs::path> stale;
  for (const auto& e : fs::directory_iterator(folder, ec)) {
    long long pid = 0;
    std::error_code type_ec;
    if (!e.is_regular_file(type_ec)) continue;
    if (!ParseAtomicTempName(e.path().filename().string(), &pid)) continue;
    if (pid == self || ProcessMayBeRunning(pid)) continue;
    stale.push_back(e.path());
  }
  int removed = 0;
  for (const fs::path& p : stale) removed += fs::remove(p, ec) ? 1 : 0;
  return removed;
}

Status CheckWritableFolder(const std::string& folder) {
  namespace fs = std::filesystem;
  if (folder.empty()) return InvalidArgumentError("the output folder must not be empty");
  std::error_code ec;
  // the folder, or the nearest ancestor that exists (the command creates the rest)
  fs::path existing = fs::absolute(folder, ec);
  if (ec) existing = folder;
  while (!fs::exists(existing, ec) && existing.has_relative_path())
    existing = existing.parent_path();
  if (!fs::is_directory(existing, ec)) {
    return InvalidArgumentError(folder + ": " + existing.string() + " is not a folder");
  }
  return ProbeFolder(existing.string(), folder);
}

Status CheckWritableFile(const std::string& path) {
  namespace fs = std::filesystem;
  if (path.empty()) return InvalidArgumentError("the output file must not be empty");
  std::error_code ec;
  if (fs::is_directory(path, ec)) {
    return InvalidArgumentError(path + ": is a folder, not a file to write");
  }
  fs::path parent = fs::path(path).parent_path();
  if (parent.empty()) parent = ".";
  if (!fs::exists(parent, ec)) {
    return NotFoundError(path + ": the folder " + parent.string() + " does not exist");
  }
  if (!fs::is_directory(parent, ec)) {
    return InvalidArgumentError(path + ": " + parent.string() + " is not a folder");
  }
  return ProbeFolder(parent.string(), path);
}

AtomicFile::AtomicFile(std::string path)
    : path_(std::move(path)), temp_path_(path_.empty() ? std::string() : TempPathFor(path_)) {}

AtomicFile::AtomicFile(AtomicFile&& other) noexcept
    : path_(std::move(other.path_)),
      temp_path_(std::move(other.temp_path_)),
      file_(std::exchange(other.file_, nullptr)),
      write_failed_(other.write_failed_),
      committed_(other.committed_),
      // the moved-from object must not remove the temporary it no longer owns
      released_(std::exchange(other.released_, true)) {}

AtomicFile& AtomicFile::operator=(AtomicFile&& other) noexcept {
  if (this != &other) {
    Discard();
    path_ = std::move(other.path_);
    temp_path_ = std::move(other.temp_path_);
    file_ = std::exchange(other.file_, nullptr);
    write_failed_ = other.write_failed_;
    committed_ = other.committed_;
    released_ = std::exchange(other.released_, true);
  }
  return *this;
}

AtomicFile::~AtomicFile() { Discard(); }

Status AtomicFile::Open() {
  if (file_) return Status::Ok();
  file_ = std::fopen(temp_path_.c_str(), "wb");
  if (!file_) {
    return IoError(temp_path_ + ": cannot create (" + std::strerror(errno) + ")");
  }
  committed_ = false;
  released_ = false;
  write_failed_ = false;
  return Status::Ok();
}

Status AtomicFile::Write(const void* data, size_t size) {
  if (!file_) return InternalError(temp_path_ + ": Write() before Open()");
  if (size > 0 && std::fwrite(data, 1, size, file_) != size) {
    write_failed_ = true;
    return IoError(temp_path_ + ": write failed (" + std::strerror(errno) + ")");
  }
  return Status::Ok();
}

Status AtomicFile::Commit() {
  if (committed_) return Status::Ok();
  if (released_) return IoError(path_ + ": the write was discarded; nothing to commit");
  if (file_) {
    const bool flush_failed = std::fflush(file_) != 0 || std::ferror(file_) != 0;
    const bool close_failed = std::fclose(file_) != 0;
    file_ = nullptr;
    if (write_failed_ || flush_failed || close_failed) {
      Discard();
      return IoError(temp_path_ + ": writing failed; " + path_ + " was left unchanged");
    }
  }
  if (std::rename(temp_path_.c_str(), path_.c_str()) != 0) {
    const std::string why = std::strerror(errno);
    Discard();
    return IoError(path_ + ": cannot rename the temporary into place (" + why + ")");
  }
  committed_ = true;
  released_ = true;
  return Status::Ok();
}

void AtomicFile::Discard() {
  if (file_) {
    std::fclose(file_);
    file_ = nullptr;
  }
  if (!released_ && !temp_path_.empty()) std::remove(temp_path_.c_str());
  released_ = true;
}

Status AtomicFile::WriteAll(const std::string& path, std::string_view contents) {
  AtomicFile file(path);
  POSECAST_RETURN_IF_ERROR(file.Open());
  POSECAST_RETURN_IF_ERROR(file.Write(contents));
  return file.Commit();
}

}  // namespace posecast
