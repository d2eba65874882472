#include "posecast/datasets/itop_writer.h"

#include <hdf5.h>

#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <gtest/gtest.h>

#include "posecast/datasets/itop_reader.h"

namespace posecast {
namespace {

namespace fs = std::filesystem;

// what HDF5 itself says of a dataset: its type class and size, its shape and maximum shape
struct H5Layout {
  H5T_class_t type_class = H5T_NO_CLASS;
  size_t type_size = 0;
  H5T_sign_t sign = H5T_SGN_ERROR;
  std::vector<hsize_t> dims, max_dims;
};

H5Layout LayoutOf(const std::string& file, const char* dataset) {
  H5Layout out;
  const hid_t f = H5Fopen(file.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  EXPECT_GE(f, 0) << file;
  if (f < 0) return out;
  const hid_t d = H5Dopen2(f, dataset, H5P_DEFAULT);
  EXPECT_GE(d, 0) << file << " " << dataset;
  if (d >= 0) {
    const hid_t t = H5Dget_type(d);
    out.type_class = H5Tget_class(t);
    out.type_size = H5Tget_size(t);
    if (out.type_class == H5T_INTEGER) out.sign = H5Tget_sign(t);
    H5Tclose(t);
    const hid_t space = H5Dget_space(d);
    const int rank = H5Sget_simple_extent_ndims(space);
    out.dims.resize(rank);
    out.max_dims.resize(rank);
    H5Sget_simple_extent_dims(space, out.dims.data(), out.max_dims.data());
    H5Sclose(space);
    H5Dclose(d);
  }
  H5Fclose(f);
  return out;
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
    // visible, else hidden by an occluder or by the body itself: both count as not visible
    f.joint_occlusion[j] = (j + index) % 2 == 0 ? 0 : (j % 4 == 1 ? 1 : 2);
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

  // the layout ITOP's loaders expect, as HDF5 reports it
  const std::string depth = (dir_ / "test_depth_map.h5").string();
  const std::string labels = (dir_ / "test_labels.h5").string();
  const hsize_t N = frames, H = h, W = w;
  const H5Layout data = LayoutOf(depth, "data");
  EXPECT_EQ(data.type_class, H5T_FLOAT);
  EXPECT_EQ(data.type_size, 4u);
  EXPECT_EQ(data.dims, (std::vector<hsize_t>{N, H, W}));
  EXPECT_EQ(data.max_dims, (std::vector<hsize_t>{H5S_UNLIMITED, H, W}));
  const H5Layout id = LayoutOf(depth, "id");
  EXPECT_EQ(id.type_class, H5T_STRING);
  EXPECT_EQ(id.type_size, 8u);
  EXPECT_EQ(id.dims, (std::vector<hsize_t>{N}));
  const H5Layout valid = LayoutOf(labels, "is_valid");
  EXPECT_EQ(valid.type_class, H5T_INTEGER);
  EXPECT_EQ(valid.type_size, 1u);
  EXPECT_EQ(valid.sign, H5T_SGN_NONE);
  const H5Layout visible = LayoutOf(labels, "visible_joints");
  EXPECT_EQ(visible.type_size, 4u);
  EXPECT_EQ(visible.dims, (std::vector<hsize_t>{N, 15}));
  const H5Layout image = LayoutOf(labels, "image_coordinates");
  EXPECT_EQ(image.type_size, 4u);
  EXPECT_EQ(image.dims, (std::vector<hsize_t>{N, 15, 2}));
  const H5Layout world = LayoutOf(labels, "real_world_coordinates");
  EXPECT_EQ(world.type_class, H5T_FLOAT);
  EXPECT_EQ(world.dims, (std::vector<hsize_t>{N, 15, 3}));
  const H5Layout seg = LayoutOf(labels, "segmentation");
  EXPECT_EQ(seg.type_class, H5T_INTEGER);
  EXPECT_EQ(seg.type_size, 1u);
  EXPECT_EQ(seg.sign, H5T_SGN_2);
  EXPECT_EQ(seg.dims, (std::vector<hsize_t>{N, H, W}));

  // the values, read back with posecast's ITOP reader
  auto pair = ReadItopPair(depth, labels);
  ASSERT_TRUE(pair.ok()) << pair.status().ToString();
  EXPECT_EQ(pair->frames, frames);
  EXPECT_EQ(pair->width, w);
  EXPECT_EQ(pair->height, h);
  EXPECT_EQ(pair->ids, (std::vector<std::string>{"04_00000", "04_00001", "04_00002"}));
  for (int f = 0; f < frames; ++f) {
    for (int i = 0; i < w * h; ++i) {
      const float want = i == 1 ? 0.0f : 1.0f + 0.001f * static_cast<float>(i) + 0.5f * f;
      ASSERT_NEAR(pair->depth_m[f * w * h + i], want, 1e-6) << "frame " << f << " pixel " << i;
    }
  }
  EXPECT_EQ(pair->is_valid, (std::vector<uint8_t>{1, 0, 1}));
  EXPECT_EQ(pair->visible_joints[15 * 1 + 0], 0);
  EXPECT_EQ(pair->visible_joints[15 * 1 + 1], 1);
  EXPECT_EQ(pair->visible_joints[15 * 2 + 0], 1);
  // joint j of frame f: world (0.1 j, 0.2 f, 1 - 0.05 j) seen from (0, -3, 1) looking +Y;
  // ITOP: x right, y up, z forward
  for (int f = 0; f < frames; ++f) {
    for (int j = 0; j < 15; ++j) {
      const float* p = &pair->real_world_coordinates[(f * 15 + j) * 3];
      EXPECT_NEAR(p[0], 0.1 * j, 1e-6) << f << " " << j;
      EXPECT_NEAR(p[1], -0.05 * j, 1e-6) << f << " " << j;
      EXPECT_NEAR(p[2], 3 + 0.2 * f, 1e-6) << f << " " << j;
    }
  }
  // the principal point (3.5, 2.5) rounds to (4, 3)
  EXPECT_EQ(pair->image_coordinates[0], 4);
  EXPECT_EQ(pair->image_coordinates[1], 3);
  for (int i = 0; i < w * h; ++i)
    ASSERT_EQ(pair->segmentation[2 * w * h + i], static_cast<int8_t>(i % 15 - 1)) << i;
  // and the joint rows alone, as `posecast score` reads prediction files
  auto rows = ReadItopJointRows(labels);
  ASSERT_TRUE(rows.ok()) << rows.status().ToString();
  ASSERT_EQ(rows->size(), 3u);
  EXPECT_NEAR((*rows)[2][14].z(), 3.4, 1e-6);
  EXPECT_TRUE(IsHdf5File(labels));
  EXPECT_FALSE(IsHdf5File((dir_ / "missing.h5").string()));
}

TEST_F(ItopWriterTest, ReaderNamesWhatIsWrong) {
  auto writer = ItopWriter::Create(dir_.string(), "a", 4, 3);
  ASSERT_TRUE(writer.ok());
  ASSERT_TRUE((*writer)->Append(MakeFrame(0, 4, 3)).ok());
  ASSERT_TRUE((*writer)->Close().ok());
  auto other = ItopWriter::Create(dir_.string(), "b", 4, 3);
  ASSERT_TRUE(other.ok());
  ASSERT_TRUE((*other)->Append(MakeFrame(0, 4, 3)).ok());
  ASSERT_TRUE((*other)->Append(MakeFrame(1, 4, 3)).ok());
  ASSERT_TRUE((*other)->Close().ok());
  const std::string a_depth = (dir_ / "a_depth_map.h5").string();
  const std::string b_labels = (dir_ / "b_labels.h5").string();
  auto mixed = ReadItopPair(a_depth, b_labels);
  ASSERT_FALSE(mixed.ok());
  EXPECT_NE(mixed.status().message().find("'id' list differs"), std::string::npos)
      << mixed.status().message();
  // a depth file is no labels file
  auto swapped = ReadItopJointRows(a_depth);
  ASSERT_FALSE(swapped.ok());
  EXPECT_NE(swapped.status().message().find("no dataset 'real_world_coordinates'"),
            std::string::npos)
      << swapped.status().message();
  // not HDF5 at all
  { std::ofstream(dir_ / "junk.h5") << "not hdf5"; }
  auto junk = ReadItopPair((dir_ / "junk.h5").string(), b_labels);
  ASSERT_FALSE(junk.ok());
  EXPECT_NE(junk.status().message().find("junk.h5: HDF5 cannot open"), std::string::npos)
      << junk.status().message();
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
