// PNG files whose chunks claim more than they hold: a text chunk of 0x7fffffff bytes must be a
// one-line error, not a 2 GiB allocation; a device is refused by name.
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>

#include "posecast/renderer/png_io.h"

namespace posecast {
namespace {

namespace fs = std::filesystem;

std::string Be32(uint32_t v) {
  return std::string{static_cast<char>(v >> 24), static_cast<char>(v >> 16),
                     static_cast<char>(v >> 8), static_cast<char>(v)};
}

// a PNG's signature, a valid 4 x 4 8-bit gray IHDR, then a zTXt chunk claiming 0x7fffffff bytes
std::string HugeChunkPng() {
  std::string png("\x89PNG\r\n\x1a\n", 8);
  const std::string ihdr = "IHDR" + Be32(4) + Be32(4) + std::string("\x08\x00\x00\x00\x00", 5);
  // CRC-32 of the IHDR type and data (computed once, the same bytes every time)
  uint32_t crc = 0xffffffffu;
  for (unsigned char c : ihdr) {
    crc ^= c;
    for (int k = 0; k < 8; ++k) crc = (crc >> 1) ^ (0xedb88320u & (0u - (crc & 1u)));
  }
  png += Be32(13) + ihdr + Be32(crc ^ 0xffffffffu);
  png += Be32(0x7fffffffu) + "zTXt" + std::string(64, 'x');
  return png;
}

TEST(PngLimits, ChunkOf0x7fffffffBytesIsAnError) {
  const std::string path =
      (fs::temp_directory_path() / ("posecast_huge_chunk_" + std::to_string(::getpid()) + ".png"))
          .string();
  std::ofstream(path, std::ios::binary) << HugeChunkPng();
  auto image = ReadPngGray8(path);
  fs::remove(path);
  ASSERT_FALSE(image.ok());
  EXPECT_EQ(image.status().code(), StatusCode::kInvalidArgument);
  // the signature (8) and the IHDR chunk (25) come first, then the zTXt header (12) and 64 bytes
  EXPECT_EQ(image.status().message(),
            path +
                ": chunk 'zTXt' at byte 33 claims 2147483647 bytes, the file has 64 after its "
                "header");
}

TEST(PngLimits, DeviceIsRefusedByName) {
  const std::string path =
      (fs::temp_directory_path() / ("posecast_zero_" + std::to_string(::getpid()) + ".png"))
          .string();
  fs::remove(path);
  fs::create_symlink("/dev/zero", path);
  auto image = ReadPngRgb8(path);
  fs::remove(path);
  ASSERT_FALSE(image.ok());
  EXPECT_EQ(image.status().message(),
            path + ": is a character device, expected a regular PNG file");
}

}  // namespace
}  // namespace posecast
