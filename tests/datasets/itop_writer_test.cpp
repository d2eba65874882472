#include "posecast/datasets/itop_writer.h"

#include <hdf5.h>

#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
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
  // ITOP's joint 8 is the torso, halfway between the neck (j = 1) and the hip centre (j = 8):
  // world (0.45, 0.2 f, 0.775)
  for (int f = 0; f < frames; ++f) {
    for (int j = 0; j < 15; ++j) {
      const float* p = &pair->real_world_coordinates[(f * 15 + j) * 3];
      EXPECT_NEAR(p[0], j == 8 ? 0.45 : 0.1 * j, 1e-6) << f << " " << j;
      EXPECT_NEAR(p[1], j == 8 ? -0.225 : -0.05 * j, 1e-6) << f << " " << j;
      EXPECT_NEAR(p[2], 3 + 0.2 * f, 1e-6) << f << " " << j;
    }
  }
  EXPECT_EQ(pair->joint_8, "torso: midpoint of neck and hip_centre");
  EXPECT_FALSE(pair->camera.has_value());  // none given: none recorded, as in ITOP's own files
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
  EXPECT_NEAR((*rows)[2][8].x(), 0.45, 1e-6);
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

namespace posecast {
namespace {

// the ids and bytes of a writer's pair
std::vector<std::string> IdsOf(const fs::path& dir, const std::string& name) {
  auto pair = ReadItopPair((dir / (name + "_depth_map.h5")).string(),
                           (dir / (name + "_labels.h5")).string());
  EXPECT_TRUE(pair.ok()) << pair.status().ToString();
  return pair.ok() ? pair->ids : std::vector<std::string>{};
}

std::string Bytes(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

TEST_F(ItopWriterTest, IdsCountEachPersonsFramesAndSurviveTheMerge) {
  // persons 3, 3, 7, 3: each counts its own frames
  const int persons[4] = {3, 3, 7, 3};
  ItopCamera camera{CameraIntrinsics::FromFov(4, 3, 60, 45), "sr4000", ""};
  ItopWriterOptions options;
  options.camera = camera;
  options.fsync = false;
  auto whole = ItopWriter::Create(dir_.string(), "whole", 4, 3, options);
  ASSERT_TRUE(whole.ok()) << whole.status().ToString();
  for (int i = 0; i < 4; ++i) {
    ASSERT_TRUE((*whole)->SetSubjectId(persons[i]).ok());
    ASSERT_TRUE((*whole)->Append(MakeFrame(i, 4, 3)).ok());
  }
  ASSERT_TRUE((*whole)->Close().ok());
  EXPECT_EQ(IdsOf(dir_, "whole"),
            (std::vector<std::string>{"03_00000", "03_00001", "07_00000", "03_00002"}));
  // two shards, frames 0-1 and 2-3, each numbering its own rows, joined as posecast merge does
  for (int part = 0; part < 2; ++part) {
    auto w = ItopWriter::Create(dir_.string(), "part" + std::to_string(part), 4, 3, options);
    ASSERT_TRUE(w.ok());
    for (int i = 2 * part; i < 2 * part + 2; ++i) {
      ASSERT_TRUE((*w)->SetSubjectId(persons[i]).ok());
      ASSERT_TRUE((*w)->Append(MakeFrame(i, 4, 3)).ok());
    }
    ASSERT_TRUE((*w)->Close().ok());
  }
  EXPECT_EQ(IdsOf(dir_, "part1"), (std::vector<std::string>{"07_00000", "03_00000"}));
  fs::create_directories(dir_ / "merged");
  auto merged = ItopWriter::Create((dir_ / "merged").string(), "whole", 4, 3, options);
  ASSERT_TRUE(merged.ok());
  for (int part = 0; part < 2; ++part) {
    const std::string stem = (dir_ / ("part" + std::to_string(part))).string();
    auto pair = ReadItopPair(stem + "_depth_map.h5", stem + "_labels.h5");
    ASSERT_TRUE(pair.ok()) << pair.status().ToString();
    for (int r = 0; r < pair->frames; ++r) ASSERT_TRUE((*merged)->AppendFrom(*pair, r).ok());
  }
  ASSERT_TRUE((*merged)->Close().ok());
  // the unsharded run's ids, and its bytes, camera attributes included
  EXPECT_EQ(IdsOf(dir_ / "merged", "whole"), IdsOf(dir_, "whole"));
  EXPECT_TRUE(Bytes(dir_ / "merged" / "whole_labels.h5") == Bytes(dir_ / "whole_labels.h5"));
  EXPECT_TRUE(Bytes(dir_ / "merged" / "whole_depth_map.h5") == Bytes(dir_ / "whole_depth_map.h5"));

  EXPECT_FALSE((*whole)->SetSubjectId(100).ok());
  EXPECT_FALSE((*whole)->SetSubjectId(-1).ok());
}

TEST_F(ItopWriterTest, CameraAttributesRoundTrip) {
  CameraIntrinsics k = CameraIntrinsics::FromFov(176, 144, 43.6, 34.6);
  k.cx = 87.25;  // not the centre: every field is its own
  ItopWriterOptions options;
  options.camera = ItopCamera{k, "sr4000", ""};
  options.fsync = false;
  auto writer = ItopWriter::Create(dir_.string(), "cam", 176, 144, options);
  ASSERT_TRUE(writer.ok()) << writer.status().ToString();
  FrameRecord f = MakeFrame(0, 176, 144);
  f.camera.intrinsics = k;
  ASSERT_TRUE((*writer)->Append(f).ok());
  ASSERT_TRUE((*writer)->Close().ok());
  auto pair = ReadItopPair((dir_ / "cam_depth_map.h5").string(), (dir_ / "cam_labels.h5").string());
  ASSERT_TRUE(pair.ok()) << pair.status().ToString();
  ASSERT_TRUE(pair->camera.has_value());
  EXPECT_EQ(pair->camera->sensor, "sr4000");
  EXPECT_EQ(pair->camera->resampled_from, "");
  EXPECT_EQ(pair->camera->intrinsics.width, 176);
  EXPECT_EQ(pair->camera->intrinsics.height, 144);
  EXPECT_EQ(pair->camera->intrinsics.fx, k.fx);
  EXPECT_EQ(pair->camera->intrinsics.fy, k.fy);
  EXPECT_EQ(pair->camera->intrinsics.cx, 87.25);
  EXPECT_EQ(pair->camera->intrinsics.cy, k.cy);
  // on both files, as HDF5 itself reads them
  for (const char* file : {"cam_depth_map.h5", "cam_labels.h5"}) {
    const hid_t h = H5Fopen((dir_ / file).string().c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
    ASSERT_GE(h, 0);
    for (const char* name : {"width", "height", "fx", "fy", "cx", "cy", "sensor"})
      EXPECT_GT(H5Aexists(h, name), 0) << file << " " << name;
    double fx = 0;
    const hid_t a = H5Aopen(h, "fx", H5P_DEFAULT);
    H5Aread(a, H5T_NATIVE_DOUBLE, &fx);
    H5Aclose(a);
    EXPECT_EQ(fx, k.fx) << file;
    H5Fclose(h);
  }
  // a camera of another size than the frames is refused
  ItopWriterOptions wrong = options;
  wrong.camera->intrinsics.width = 320;
  auto refused = ItopWriter::Create(dir_.string(), "wrong", 176, 144, wrong);
  ASSERT_FALSE(refused.ok());
  EXPECT_NE(refused.status().message().find("320 x 144 differs from the frame size 176 x 144"),
            std::string::npos)
      << refused.status().message();
}

TEST_F(ItopWriterTest, TorsoIsVisibleOnItsOwnSurface) {
  // a wall of torso pixels 2 m ahead; the torso halfway between neck and hip centre
  FrameRecord f = MakeFrame(0, 9, 7);
  f.camera.pose = CameraPose();  // world = camera frame
  std::fill(f.depth_m.begin(), f.depth_m.end(), 2.0f);
  std::fill(f.labels.begin(), f.labels.end(), static_cast<uint8_t>(BodyPart::kTorso));
  auto visible_at = [&](double torso_z, uint8_t label) {
    FrameRecord g = f;
    std::fill(g.labels.begin(), g.labels.end(), label);
    g.joints_world[1] = Eigen::Vector3d(0, -0.2, torso_z);
    g.joints_world[8] = Eigen::Vector3d(0, 0.2, torso_z);
    g.joint_occlusion[8] = 0;  // the hip centre's visibility does not decide the torso's
    const std::string name =
        "torso" + std::to_string(static_cast<int>(torso_z * 100)) + std::to_string(label);
    ItopWriterOptions o;
    o.fsync = false;
    auto w = ItopWriter::Create(dir_.string(), name, 9, 7, o);
    EXPECT_TRUE(w.ok());
    EXPECT_TRUE((*w)->Append(g).ok());
    EXPECT_TRUE((*w)->Close().ok());
    auto pair = ReadItopPair((dir_ / (name + "_depth_map.h5")).string(),
                             (dir_ / (name + "_labels.h5")).string());
    EXPECT_TRUE(pair.ok());
    return pair.ok() && pair->visible_joints[8] == 1;
  };
  EXPECT_TRUE(visible_at(2.10, static_cast<uint8_t>(BodyPart::kTorso)));   // 0.10 m behind
  EXPECT_FALSE(visible_at(2.20, static_cast<uint8_t>(BodyPart::kTorso)));  // 0.20 m behind
  EXPECT_FALSE(visible_at(2.10, static_cast<uint8_t>(BodyPart::kHead)));   // another part
}

// Resampling an SR4000 frame (176 x 144, 43.6 x 34.6 deg) into ITOP's camera (320 x 240,
// f = 285.71): a step from 2 m (left of the optical axis) to 3 m (right), a hole, and a joint.
TEST_F(ItopWriterTest, ResamplesIntoItopsCamera) {
  const CameraIntrinsics from = CameraIntrinsics::FromFov(176, 144, 43.6, 34.6);
  const CameraIntrinsics to = ItopIntrinsics();
  FrameRecord f = MakeFrame(0, 176, 144);
  f.camera.intrinsics = from;
  f.camera.pose = CameraPose();  // world = camera frame
  for (int r = 0; r < 144; ++r)
    for (int c = 0; c < 176; ++c) {
      const size_t i = static_cast<size_t>(r) * 176 + c;
      f.depth_m[i] = c < 88 ? 2.0f : 3.0f;  // pixel centres left of cx = 87.5 at 2 m
      f.labels[i] = c < 88 ? 1 : 2;
      if (r >= 60 && r < 70 && c >= 20 && c < 30) f.depth_m[i] = (c % 2) ? NAN : 0.0f;
    }
  f.joints_world[0] = Eigen::Vector3d(0.3, -0.2, 2.5);

  const FrameRecord out = ResampleFrame(f, to);
  ASSERT_EQ(out.width, 320);
  ASSERT_EQ(out.height, 240);
  ASSERT_TRUE(out.Validate().ok()) << out.Validate().ToString();
  int valid_cols = 0, valid_rows = 0;
  for (int v = 0; v < 240; ++v) {
    for (int u = 0; u < 320; ++u) {
      const float d = out.depth_m[static_cast<size_t>(v) * 320 + u];
      const uint8_t label = out.labels[static_cast<size_t>(v) * 320 + u];
      // never a blend: a reading is one of the scene's depths, with its label
      ASSERT_TRUE(d == 0.0f || d == 2.0f || d == 3.0f) << u << " " << v << " " << d;
      ASSERT_EQ(label, d == 0.0f ? 0 : (d == 2.0f ? 1 : 2)) << u << " " << v;
      // where the pixel's ray meets the SR4000's image, in its pixels
      const double xs = from.fx * (u - to.cx) / to.fx + from.cx;
      const double ys = from.fy * (v - to.cy) / to.fy + from.cy;
      if (xs < -0.45 || xs > 175.45 || ys < -0.45 || ys > 143.45) {
        EXPECT_EQ(d, 0.0f) << "outside the SR4000's view: " << u << " " << v;
      } else if (xs > 0.55 && xs < 174.45 && ys > 0.55 && ys < 142.45 &&
                 std::abs(xs - 87.5) > 0.55) {
        const bool hole = ys > 59.55 && ys < 69.45 && xs > 19.55 && xs < 29.45;
        const bool near_hole = ys > 58.45 && ys < 70.55 && xs > 18.45 && xs < 30.55;
        if (hole) {
          EXPECT_EQ(d, 0.0f) << "invalid stays invalid: " << u << " " << v;
        } else if (!near_hole) {
          EXPECT_EQ(d, xs < 87.5 ? 2.0f : 3.0f) << u << " " << v;
        }
      }
      if (v == 120 && d > 0) ++valid_cols;
      if (u == 100 && d > 0) ++valid_rows;
    }
  }
  // ITOP's wider view sees the SR4000's 43.6 x 34.6 deg as 2 f tan(fov / 2) pixels
  EXPECT_NEAR(valid_cols, 2 * to.fx * std::tan(43.6 / 2 * M_PI / 180), 1.5);
  EXPECT_NEAR(valid_rows, 2 * to.fy * std::tan(34.6 / 2 * M_PI / 180), 1.5);

  // the writer resamples, records ITOP's camera and the preset, and projects the joints anew
  ItopWriterOptions options;
  options.camera = ItopCamera{to, "sr4000", "sr4000"};
  options.resample = true;
  options.fsync = false;
  auto writer = ItopWriter::Create(dir_.string(), "resampled", 320, 240, options);
  ASSERT_TRUE(writer.ok()) << writer.status().ToString();
  ASSERT_TRUE((*writer)->Append(f).ok());
  ASSERT_TRUE((*writer)->Close().ok());
  auto pair = ReadItopPair((dir_ / "resampled_depth_map.h5").string(),
                           (dir_ / "resampled_labels.h5").string());
  ASSERT_TRUE(pair.ok()) << pair.status().ToString();
  EXPECT_EQ(pair->width, 320);
  ASSERT_TRUE(pair->camera.has_value());
  EXPECT_EQ(pair->camera->resampled_from, "sr4000");
  EXPECT_EQ(pair->camera->intrinsics.fx, 285.71);
  EXPECT_EQ(pair->camera->intrinsics.cx, 160.0);
  EXPECT_EQ(std::memcmp(pair->depth_m.data(), out.depth_m.data(), out.depth_m.size() * 4), 0);
  // (0.3, -0.2, 2.5) m: u = 285.71 * 0.3 / 2.5 + 160 = 194.3, v = -285.71 * 0.2 / 2.5 + 120 = 97.1
  EXPECT_EQ(pair->image_coordinates[0], 194);
  EXPECT_EQ(pair->image_coordinates[1], 97);
  EXPECT_NEAR(pair->real_world_coordinates[1], 0.2, 1e-6);  // ITOP's y up
  EXPECT_EQ(pair->segmentation[120 * 320 + 100], 0);        // label 1 (torso) - 1
}

}  // namespace
}  // namespace posecast
