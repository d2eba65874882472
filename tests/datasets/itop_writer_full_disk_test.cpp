// The ITOP writer on a full disk: a small tmpfs fills up while the pair is written. The error
// must say so and name the file, and the process must then exit cleanly: HDF5 used to keep the
// file whose close failed among its open ids, and closing it again at exit crashed (SIGSEGV in
// H5F__close_cb).
#include <sys/mount.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>

#include <gtest/gtest.h>

#include "posecast/datasets/itop_writer.h"

namespace posecast {
namespace {

namespace fs = std::filesystem;

FrameRecord MakeFrame(int width, int height) {
  FrameRecord f;
  f.width = width;
  f.height = height;
  const size_t n = static_cast<size_t>(width) * height;
  f.depth_m.resize(n);
  f.labels.assign(n, 0);
  // values that do not compress, so the disk fills after a few frames
  uint32_t x = 12345;
  for (size_t i = 0; i < n; ++i) {
    x = x * 1664525u + 1013904223u;
    f.depth_m[i] = 1.0f + static_cast<float>(x >> 8) * 1e-7f;
  }
  f.camera.intrinsics = CameraIntrinsics::FromFov(width, height, 60, 45);
  f.camera.pose = CameraPose::LookAt({0, -3, 1}, {0, 0, 1});
  for (int j = 0; j < kJointCount; ++j) f.joints_world[j] = Eigen::Vector3d(0.1 * j, 0, 1);
  return f;
}

// writes frames into `folder` until the writer fails, closes it, prints the first error and
// exits: the death test's child, so a crash at exit shows as a signal instead of exit code 0
[[noreturn]] void WriteUntilFull(const std::string& folder, bool deflate) {
  ItopWriterOptions options;
  options.deflate_level = deflate ? 1 : 0;
  std::string error = "no error";
  {
    auto writer = ItopWriter::Create(folder, "full", 160, 120, options);
    if (!writer.ok()) {
      error = writer.status().ToString();
    } else {
      const FrameRecord frame = MakeFrame(160, 120);
      Status s;
      for (int i = 0; i < 200 && s.ok(); ++i) s = (*writer)->Append(frame);
      const Status closed = (*writer)->Close();
      if (!s.ok())
        error = s.ToString();
      else if (!closed.ok())
        error = closed.ToString();
    }
  }
  std::fprintf(stderr, "%s\n", error.c_str());
  std::exit(0);
}

class ItopWriterFullDiskTest : public ::testing::TestWithParam<bool> {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("posecast_full_disk_" + std::to_string(::getpid()));
    fs::create_directories(dir_);
    // 512 KiB: the pair's first frames fit, the 200 frames (15 MB) do not
    if (::mount("tmpfs", dir_.c_str(), "tmpfs", 0, "size=512k") != 0) {
      fs::remove_all(dir_);
      GTEST_SKIP() << "cannot mount a small tmpfs here (needs root): the full-disk case is "
                      "not exercised";
    }
    mounted_ = true;
  }
  void TearDown() override {
    if (mounted_) ::umount(dir_.c_str());
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }
  fs::path dir_;
  bool mounted_ = false;
};

TEST_P(ItopWriterFullDiskTest, ReportsTheFullDiskAndExitsCleanly) {
  const std::string depth = (dir_ / "full_depth_map.h5").string();
  const std::string labels = (dir_ / "full_labels.h5").string();
  // the one-line error names a file of the pair and the cause, and the exit code is 0
  EXPECT_EXIT(WriteUntilFull(dir_.string(), GetParam()), ::testing::ExitedWithCode(0),
              "i/o error: .*/full_(depth_map|labels)\\.h5.*: .*No space left on device");
  // nothing is left behind on the full disk
  EXPECT_FALSE(fs::exists(depth));
  EXPECT_FALSE(fs::exists(labels));
  EXPECT_TRUE(fs::is_empty(dir_)) << "temporaries left on the full disk";
}

INSTANTIATE_TEST_SUITE_P(Deflate, ItopWriterFullDiskTest, ::testing::Bool());

}  // namespace
}  // namespace posecast
