#include "posecast/core/file_read.h"

#include <sys/stat.h>

#include <cerrno>
#include <cstdio>
#include <cstring>

namespace posecast {
namespace {

const char* KindOf(mode_t mode) {
  if (S_ISDIR(mode)) return "a directory";
  if (S_ISCHR(mode)) return "a character device";
  if (S_ISBLK(mode)) return "a block device";
  if (S_ISFIFO(mode)) return "a FIFO";
  if (S_ISSOCK(mode)) return "a socket";
  return "not a regular file";
}

}  // namespace

std::string ByteCapName(uint64_t bytes) {
  if (bytes >= (uint64_t{1} << 30) && bytes % (uint64_t{1} << 30) == 0)
    return std::to_string(bytes >> 30) + " GiB";
  if (bytes >= (uint64_t{1} << 20) && bytes % (uint64_t{1} << 20) == 0)
    return std::to_string(bytes >> 20) + " MiB";
  return std::to_string(bytes) + " bytes";
}

StatusOr<uint64_t> CheckInputFile(const std::string& path, uint64_t max_bytes, const char* what) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) {
    const int why = errno;
    if (why == ENOENT || why == ENOTDIR) return NotFoundError(path + ": no such file");
    return IoError(path + ": cannot open the " + what + " file (" + std::strerror(why) + ")");
  }
  if (!S_ISREG(st.st_mode)) {
    return InvalidArgumentError(path + ": is " + KindOf(st.st_mode) + ", expected a regular " +
                                what + " file");
  }
  const uint64_t size = static_cast<uint64_t>(st.st_size);
  if (size > max_bytes) {
    return InvalidArgumentError(path + ": " + std::to_string(size) + " bytes, more than the " +
                                ByteCapName(max_bytes) + " a " + what + " file may hold");
  }
  return size;
}

StatusOr<std::string> ReadInputFile(const std::string& path, uint64_t max_bytes, const char* what) {
  POSECAST_ASSIGN_OR_RETURN(const uint64_t size, CheckInputFile(path, max_bytes, what));
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (f == nullptr) {
    return IoError(path + ": cannot open the " + what + " file (" + std::strerror(errno) + ")");
  }
  // read what stat announced and one byte more, to see a file that grew meanwhile
  std::string bytes(static_cast<size_t>(size) + 1, '\0');
  const size_t got = std::fread(bytes.data(), 1, bytes.size(), f);
  const bool failed = std::ferror(f) != 0;
  const int why = errno;
  std::fclose(f);
  if (failed)
    return IoError(path + ": cannot read the " + what + " file (" + std::strerror(why) + ")");
  if (got > size && got > max_bytes) {
    return InvalidArgumentError(path + ": grew past the " + ByteCapName(max_bytes) + " a " + what +
                                " file may hold while it was read");
  }
  bytes.resize(got);
  return bytes;
}

}  // namespace posecast
