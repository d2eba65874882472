#include "durable.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>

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

StatusOr<std::string> ReadFileCapped(const std::string& path, uint64_t max_bytes) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) return NotFoundError(path + ": no such file");
  const uintmax_t size = fs::file_size(path, ec);
  if (ec) return IoError(path + ": cannot read its size (" + ec.message() + ")");
  if (size > max_bytes) {
    return InvalidArgumentError(path + ": " + std::to_string(size) + " bytes, more than the " +
                                std::to_string(max_bytes) + " such a file may hold");
  }
  std::ifstream in(path, std::ios::binary);
  std::string bytes(static_cast<size_t>(size), '\0');
  if (!in.read(bytes.data(), static_cast<std::streamsize>(size)))
    return IoError(path + ": cannot read (" + std::strerror(errno) + ")");
  return bytes;
}

Status LinkOrCopy(const std::string& from, const std::string& to) {
  namespace fs = std::filesystem;
  std::error_code ec;
  fs::create_hard_link(from, to, ec);
  if (!ec) return Status::Ok();
  if (!fs::is_regular_file(from)) return NotFoundError(from + ": no such file");
  // another file system, or one without hard links
  ec.clear();
  fs::copy_file(from, to, ec);
  if (ec) return IoError(to + ": cannot copy " + from + " (" + ec.message() + ")");
  return Status::Ok();
}

}  // namespace posecast
