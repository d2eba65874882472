// The scratch files of the fuzz targets whose reader takes a path: each process writes its
// inputs into its own folder under /dev/shm (RAM, so a run of millions of inputs does not wear a
// disk), named by the process id so that parallel fuzzers never share a file, and removed when
// the process exits.
#pragma once

#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>

#include "posecast/core/hash.h"
#include "posecast/core/status.h"

namespace posecast::fuzz {

/// The process's scratch folder, created on first use and removed at exit.
inline const std::filesystem::path& ScratchDir() {
  struct Dir {
    std::filesystem::path path;
    Dir() {
      std::error_code ec;
      const std::filesystem::path base = std::filesystem::is_directory("/dev/shm", ec)
                                             ? "/dev/shm"
                                             : std::filesystem::temp_directory_path();
      path = base / ("posecast-fuzz-" + std::to_string(getpid()));
      std::filesystem::create_directories(path, ec);
      if (ec) {
        std::fprintf(stderr, "%s: cannot create the fuzz scratch folder\n", path.c_str());
        std::abort();
      }
    }
    ~Dir() {
      std::error_code ec;
      std::filesystem::remove_all(path, ec);
    }
  };
  static const Dir dir;
  return dir.path;
}

/// Writes `size` bytes to ScratchDir()/name (replacing it) and returns the path.
inline std::string WriteScratchFile(const std::string& name, const uint8_t* data, size_t size) {
  const std::string path = (ScratchDir() / name).string();
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (f == nullptr || (size > 0 && std::fwrite(data, 1, size, f) != size) || std::fclose(f) != 0) {
    std::fprintf(stderr, "%s: cannot write the fuzz input\n", path.c_str());
    std::abort();
  }
  return path;
}

/// Splits `data` at the first occurrence of `separator`: the part before it goes to *head, the
/// rest to *tail (all of it to *head, none to *tail, when the separator is absent). For
/// targets whose reader takes two files.
inline void SplitInput(const uint8_t* data, size_t size, const std::string& separator,
                       std::string* head, std::string* tail) {
  const std::string all(reinterpret_cast<const char*>(data), size);
  const size_t at = all.find(separator);
  if (at == std::string::npos) {
    *head = all;
    tail->clear();
    return;
  }
  *head = all.substr(0, at);
  *tail = all.substr(at + separator.size());
}

/// The bytes of a posecast binary file (model, viewpoint model: magic[12], u32 version,
/// u64 payload size at offset 16, u32 CRC-32 of the payload at offset 24, the payload from
/// `header_bytes` on) with the size and checksum made to match the payload, so that the fuzzer's
/// mutations of the payload reach the payload's parser instead of the checksum test. Shorter
/// inputs come back unchanged.
inline std::string WithPayloadChecksum(std::string bytes, size_t header_bytes) {
  if (bytes.size() < header_bytes || header_bytes < 28) return bytes;
  const uint64_t payload = bytes.size() - header_bytes;
  const uint32_t crc = Crc32(bytes.data() + header_bytes, payload);
  for (int i = 0; i < 8; ++i) bytes[16 + i] = static_cast<char>((payload >> (8 * i)) & 0xff);
  for (int i = 0; i < 4; ++i) bytes[24 + i] = static_cast<char>((crc >> (8 * i)) & 0xff);
  return bytes;
}

/// The bytes of a PNG file with every chunk's CRC-32 recomputed (the chunk walk stops at the
/// first chunk whose length runs past the end), for the same reason: libpng refuses a chunk
/// whose CRC does not match before the reader sees it.
inline std::string WithPngChunkCrcs(std::string bytes) {
  auto u32 = [&](size_t at) {
    return (uint32_t{static_cast<uint8_t>(bytes[at])} << 24) |
           (uint32_t{static_cast<uint8_t>(bytes[at + 1])} << 16) |
           (uint32_t{static_cast<uint8_t>(bytes[at + 2])} << 8) |
           uint32_t{static_cast<uint8_t>(bytes[at + 3])};
  };
  size_t at = 8;  // after the signature
  while (at + 12 <= bytes.size()) {
    const uint64_t length = u32(at);
    if (length > bytes.size() - at - 12) break;
    const uint32_t crc = Crc32(bytes.data() + at + 4, 4 + length);  // type and data
    const size_t crc_at = at + 8 + length;
    for (int i = 0; i < 4; ++i) bytes[crc_at + i] = static_cast<char>((crc >> (24 - 8 * i)) & 0xff);
    at = crc_at + 4;
  }
  return bytes;
}

/// A reader's error must say what went wrong: an empty message is reported as a finding.
inline void CheckErrorMessage(const Status& status) {
  if (!status.ok() && status.message().empty()) {
    std::fprintf(stderr, "a reader returned an error Status without a message (%s)\n",
                 status.ToString().c_str());
    std::abort();
  }
}

}  // namespace posecast::fuzz
