#include "posecast/core/file_read.h"

#include <sys/stat.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

namespace posecast {
namespace {

namespace fs = std::filesystem;

class FileReadTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("posecast_file_read_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string Path(const char* name) const { return (dir_ / name).string(); }
  fs::path dir_;
};

TEST_F(FileReadTest, ReadsARegularFile) {
  std::ofstream(Path("a.txt"), std::ios::binary) << "seven b";
  auto bytes = ReadInputFile(Path("a.txt"), 7, "test");
  ASSERT_TRUE(bytes.ok()) << bytes.status().ToString();
  EXPECT_EQ(*bytes, "seven b");
}

TEST_F(FileReadTest, RefusesAFileAboveTheCap) {
  std::ofstream(Path("a.txt"), std::ios::binary) << "eight by";
  auto bytes = ReadInputFile(Path("a.txt"), 7, "scenario");
  ASSERT_FALSE(bytes.ok());
  EXPECT_EQ(bytes.status().message(),
            Path("a.txt") + ": 8 bytes, more than the 7 bytes a scenario file may hold");
}

TEST_F(FileReadTest, RefusesASymlinkToDevZeroByName) {
  fs::create_symlink("/dev/zero", Path("zero.yaml"));
  auto bytes = ReadInputFile(Path("zero.yaml"), uint64_t{1} << 30, "scenario");
  ASSERT_FALSE(bytes.ok());
  EXPECT_EQ(bytes.status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(bytes.status().message(),
            Path("zero.yaml") + ": is a character device, expected a regular scenario file");
}

TEST_F(FileReadTest, RefusesAFifoAndADirectory) {
  ASSERT_EQ(::mkfifo(Path("pipe").c_str(), 0600), 0);
  auto fifo = ReadInputFile(Path("pipe"), 1 << 20, "CSV");
  ASSERT_FALSE(fifo.ok());
  EXPECT_EQ(fifo.status().message(), Path("pipe") + ": is a FIFO, expected a regular CSV file");
  auto dir = CheckInputFile(dir_.string(), 1 << 20, "model");
  ASSERT_FALSE(dir.ok());
  EXPECT_EQ(dir.status().message(),
            dir_.string() + ": is a directory, expected a regular model file");
}

TEST_F(FileReadTest, MissingFileIsNotFound) {
  auto bytes = ReadInputFile(Path("nope"), 10, "model");
  ASSERT_FALSE(bytes.ok());
  EXPECT_EQ(bytes.status().code(), StatusCode::kNotFound);
  EXPECT_EQ(bytes.status().message(), Path("nope") + ": no such file");
}

TEST(ByteCapNameTest, NamesRoundCaps) {
  EXPECT_EQ(ByteCapName(uint64_t{1} << 30), "1 GiB");
  EXPECT_EQ(ByteCapName(uint64_t{64} << 20), "64 MiB");
  EXPECT_EQ(ByteCapName(1000), "1000 bytes");
}

}  // namespace
}  // namespace posecast
