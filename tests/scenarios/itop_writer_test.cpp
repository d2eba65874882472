#include "posecast/scenarios/itop_writer.h"

#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <gtest/gtest.h>

namespace posecast {
namespace {

namespace fs = std::filesystem;

// Debian's h5py is installed for the system interpreter only
constexpr const char* kPython = "/usr/bin/python3";

bool HaveH5py() {
  const std::string cmd = std::string(kPython) + " -c 'import h5py, numpy' >/dev/null 2>&1";
  return fs::exists(kPython) && std::system(cmd.c_str()) == 0;
}

// a width x height frame whose values encode (frame, pixel) so a reader can check them
FrameRecord MakeFrame(int index, int width, int height) {
  FrameRecord f;
  f.width = width;
  f.height = height;
  const size_t n = static_cast<size_t>(width) * height;
  f.depth_m.resize(n);
  f.labels.resize(n);
  for (size_t i = 0; i < n; ++i) {
    f.depth_m[i] = 1.0f + 0.001f * static_cast<float>(i) + 0.5f * index;
    f.labels[i] = static_cast<uint8_t>(i % kBodyPartCount);  // 0 = no body -> -1
  }
  f.depth_m[1] = NAN;  // invalid -> 0
  f.camera.intrinsics = CameraIntrinsics::FromFov(width, height, 60, 45);
  f.camera.pose = CameraPose::LookAt({0, -3, 1}, {0, 0, 1});
  for (int j = 0; j < kJointCount; ++j) {
    // camera frame: x right = world +X, y down = world -Z, z forward = world +Y
    f.joints_world[j] = Eigen::Vector3d(0.1 * j, 0.2 * index, 1.0 - 0.05 * j);
    f.joint_visible[j] = (j + index) % 2 == 0;
  }
  return f;
}

class ItopWriterTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("posecast_itop_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  size_t FileCount() const {
    return std::distance(fs::directory_iterator(dir_), fs::directory_iterator());
  }
  fs::path dir_;
};

TEST_F(ItopWriterTest, WritesReadableItopPair) {
  const int w = 8, h = 6, frames = 3;
  ItopWriterOptions options;
  options.subject_id = 4;
  options.deflate_level = 1;
  auto writer = ItopWriter::Create(dir_.string(), "test", w, h, options);
  ASSERT_TRUE(writer.ok()) << writer.status().ToString();
  for (int i = 0; i < frames; ++i) {
    ASSERT_TRUE((*writer)->Append(MakeFrame(i, w, h), i != 1).ok());
  }
  // nothing at the final names until Close()
  EXPECT_FALSE(fs::exists((*writer)->depth_path()));
  ASSERT_TRUE((*writer)->Close().ok());
  EXPECT_TRUE(fs::exists(dir_ / "test_depth_map.h5"));
  EXPECT_TRUE(fs::exists(dir_ / "test_labels.h5"));
  EXPECT_EQ(FileCount(), 2u);  // no temporaries left
  EXPECT_FALSE((*writer)->Append(MakeFrame(0, w, h)).ok());

  if (!HaveH5py()) GTEST_SKIP() << kPython << " has no h5py; the files were not read back";
  const fs::path script = dir_ / "check.py";
  {
    std::ofstream py(script);
    py << R"(import sys, h5py, numpy as np
d = h5py.File(sys.argv[1] + '/test_depth_map.h5', 'r')
l = h5py.File(sys.argv[1] + '/test_labels.h5', 'r')
W, H, N = 8, 6, 3
assert d['data'].shape == (N, H, W) and d['data'].dtype == np.float32, d['data']
assert d['data'].maxshape == (None, H, W)
assert d['id'].shape == (N,) and d['id'].dtype == np.dtype('S8'), d['id'].dtype
assert list(d['id'][:]) == [b'04_00000', b'04_00001', b'04_00002'], d['id'][:]
assert list(l['id'][:]) == list(d['id'][:])
i = np.arange(W * H).reshape(H, W)
for f in range(N):
    want = (1.0 + 0.001 * i.astype(np.float32) + 0.5 * f).astype(np.float32)
    want[0, 1] = 0
    assert np.allclose(d['data'][f], want, atol=1e-6), f
assert list(l['is_valid'][:]) == [1, 0, 1] and l['is_valid'].dtype == np.uint8
v = l['visible_joints']
assert v.shape == (N, 15) and v.dtype == np.int32
assert v[1, 0] == 0 and v[1, 1] == 1 and v[2, 0] == 1
rw = l['real_world_coordinates']
assert rw.shape == (N, 15, 3) and rw.dtype == np.float32
# joint j of frame f: world (0.1 j, 0.2 f, 1 - 0.05 j) seen from (0, -3, 1) looking +Y;
# ITOP: x right, y up, z forward
for f in range(N):
    for j in range(15):
        want = [0.1 * j, -0.05 * j, 3 + 0.2 * f]
        assert np.allclose(rw[f, j], want, atol=1e-6), (f, j, rw[f, j], want)
ic = l['image_coordinates']
assert ic.shape == (N, 15, 2) and ic.dtype == np.int32
assert list(ic[0, 0]) == [4, 3], ic[0, 0]  # the principal point (3.5, 2.5) rounds to (4, 3)
s = l['segmentation']
assert s.shape == (N, H, W) and s.dtype == np.int8
want = (i % 15).astype(np.int64) - 1
assert (s[2] == want).all(), s[2]
print('ok')
)";
  }
  const std::string cmd = std::string(kPython) + " " + script.string() + " " + dir_.string() +
                          " > " + (dir_ / "out.txt").string() + " 2>&1";
  const int rc = std::system(cmd.c_str());
  std::ifstream out(dir_ / "out.txt");
  std::stringstream text;
  text << out.rdbuf();
  EXPECT_EQ(rc, 0) << text.str();
  EXPECT_EQ(text.str(), "ok\n");
}

TEST_F(ItopWriterTest, AbandonedWriterLeavesNothing) {
  {
    auto writer = ItopWriter::Create(dir_.string(), "gone", 4, 3);
    ASSERT_TRUE(writer.ok()) << writer.status().ToString();
    ASSERT_TRUE((*writer)->Append(MakeFrame(0, 4, 3)).ok());
    EXPECT_EQ(FileCount(), 2u);  // the two temporaries
  }
  EXPECT_EQ(FileCount(), 0u);
}

TEST_F(ItopWriterTest, RejectsBadInput) {
  EXPECT_FALSE(ItopWriter::Create(dir_.string(), "x", 0, 3).ok());
  EXPECT_FALSE(ItopWriter::Create((dir_ / "missing").string(), "x", 4, 3).ok());
  ItopWriterOptions bad;
  bad.subject_id = 100;
  EXPECT_FALSE(ItopWriter::Create(dir_.string(), "x", 4, 3, bad).ok());
  auto writer = ItopWriter::Create(dir_.string(), "size", 4, 3);
  ASSERT_TRUE(writer.ok());
  const Status s = (*writer)->Append(MakeFrame(0, 5, 3));
  EXPECT_NE(s.message().find("frame is 5 x 3, the file holds 4 x 3"), std::string::npos)
      << s.ToString();
  EXPECT_EQ((*writer)->frame_count(), 0);
}

}  // namespace
}  // namespace posecast
