#include "durable.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>

#include "posecast/core/atomic_file.h"

namespace posecast {

Status FsyncPath(const std::string& path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return IoError(path + ": cannot open to sync (" + std::strerror(errno) + ")");
  const bool ok = ::fsync(fd) == 0;
  const int why = errno;
  ::close(fd);
  if (!ok) return IoError(path + ": fsync failed (" + std::strerror(why) + ")");
  return Status::Ok();
}

Status SyncFileSystemOf(const std::string& path) {
#ifdef __linux__
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return IoError(path + ": cannot open to sync (" + std::strerror(errno) + ")");
  const bool ok = ::syncfs(fd) == 0;
  const int why = errno;
  ::close(fd);
  if (!ok) return IoError(path + ": syncfs failed (" + std::strerror(why) + ")");
#else
  (void)path;
  ::sync();
#endif
  return Status::Ok();
}

Status WriteAllDurably(const std::string& path, std::string_view contents, bool sync) {
  if (!sync) return AtomicFile::WriteAll(path, contents);
  AtomicFile file(path);
  POSECAST_RETURN_IF_ERROR(file.Open());
  POSECAST_RETURN_IF_ERROR(file.Write(contents));
  if (std::fflush(file.file()) != 0 || ::fsync(::fileno(file.file())) != 0) {
    return IoError(file.temp_path() + ": fsync failed (" + std::strerror(errno) + "); " + path +
                   " was left unchanged");
  }
  POSECAST_RETURN_IF_ERROR(file.Commit());
  std::string folder = std::filesystem::path(path).parent_path().string();
  return FsyncPath(folder.empty() ? "." : folder);
}

}  // namespace posecast
