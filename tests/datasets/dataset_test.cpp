#include "posecast/datasets/dataset.h"

#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>

#include "posecast/datasets/csv.h"
#include "posecast/datasets/dataset_writer.h"

namespace posecast {
namespace {

namespace fs = std::filesystem;

// a 4 x 3 frame whose depth and joints encode the frame index
FrameRecord MakeFrame(int index) {
  FrameRecord f;
  f.width = 4;
  f.height = 3;
  f.depth_m.assign(12, 0.0f);
  for (int i = 1; i < 12; ++i) f.depth_m[i] = 1.0f + 0.125f * i + 0.001f * index;
  f.labels.resize(12);
  for (int i = 0; i < 12; ++i) f.labels[i] = static_cast<uint8_t>((i + index) % 15);
  f.camera.intrinsics = CameraIntrinsics::FromFov(4, 3, 60, 45);
  f.camera.pose = CameraPose::LookAt({0.1 * index, -2.5, 1}, {0, 0, 1});
  for (int j = 0; j < kJointCount; ++j) {
    f.joints_world[j] = Eigen::Vector3d(0.01 * j, 0.1 * index, 1.0 + 0.05 * j);
  }
  f.time_s = index / 25.0;
  return f;
}

class DatasetTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("posecast_dataset_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  // writes sequence `name` with `frames` frames through the writer posecast generate uses
  void WriteSequence(const std::string& name, int frames, const std::string& action) {
    SequenceInfo info;
    info.scenario_name = "tiny";
    info.scenario_hash = "00000000000000aa";
    info.sequence_name = name;
    info.sensor_preset = "sr4000";
    info.action = action;
    auto w = SequenceWriter::Open((dir_ / name).string(), info);
    ASSERT_TRUE(w.ok()) << w.status().ToString();
    for (int f = 0; f < frames; ++f) ASSERT_TRUE((*w)->WriteFrame(MakeFrame(f)).ok());
    ASSERT_TRUE((*w)->Finish().ok());
  }
  fs::path dir_;
};

TEST_F(DatasetTest, ReadsBackWhatTheWriterWrote) {
  WriteSequence("male_walk_front", 3, "walk");
  WriteSequence("female_hop_front", 2, "hop");
  auto d = Dataset::Open(dir_.string());
  ASSERT_TRUE(d.ok()) << d.status().ToString();
  ASSERT_EQ(d->sequences().size(), 2u);
  EXPECT_EQ(d->frame_count(), 5u);
  // name order
  const DatasetSequence& hop = d->sequences()[0];
  const DatasetSequence& walk = d->sequences()[1];
  EXPECT_EQ(hop.name, "female_hop_front");
  EXPECT_EQ(hop.action, "hop");
  EXPECT_EQ(walk.action, "walk");
  EXPECT_EQ(walk.frames, (std::vector<int>{0, 1, 2}));
  // joints.csv: world to 6 decimals; camera = R (X - C)
  const FrameRecord two = MakeFrame(2);
  for (int j = 0; j < kJointCount; ++j) {
    EXPECT_NEAR((walk.world[2][j] - two.joints_world[j]).norm(), 0, 2e-6) << j;
    const Eigen::Vector3d c = two.camera.pose.WorldToCamera(two.joints_world[j]);
    EXPECT_NEAR((walk.camera[2][j] - c).norm(), 0, 2e-6) << j;
    EXPECT_TRUE(walk.world_valid[2][j]);
  }
  // a frame: depth in millimetres back to metres, labels, the frame's own camera pose
  auto image = d->ReadFrame(1, 2, /*labels=*/true);
  ASSERT_TRUE(image.ok()) << image.status().ToString();
  ASSERT_TRUE(image->Validate().ok()) << image->Validate().ToString();
  for (int i = 0; i < 12; ++i) EXPECT_NEAR(image->depth_m[i], two.depth_m[i], 0.0005 + 1e-7) << i;
  EXPECT_EQ(image->depth_m[0], 0.0f);
  EXPECT_EQ(image->labels, two.labels);
  EXPECT_NEAR((image->camera.pose.centre - two.camera.pose.centre).norm(), 0, 1e-9);
  EXPECT_NEAR(image->camera.intrinsics.fx, two.camera.intrinsics.fx, 1e-9);
  // a sequence folder alone is a dataset of one sequence
  auto one = Dataset::Open((dir_ / "male_walk_front").string());
  ASSERT_TRUE(one.ok()) << one.status().ToString();
  ASSERT_EQ(one->sequences().size(), 1u);
  EXPECT_EQ(one->sequences()[0].name, "male_walk_front");
}

TEST_F(DatasetTest, ErrorsNameTheFileAndWhatIsWrong) {
  WriteSequence("s", 2, "walk");
  auto d = Dataset::Open(dir_.string());
  ASSERT_TRUE(d.ok());
  auto missing = d->ReadFrame(0, 7);
  ASSERT_FALSE(missing.ok());
  EXPECT_NE(missing.status().message().find("camera.json: no entry for frame 7"), std::string::npos)
      << missing.status().message();
  EXPECT_FALSE(d->ReadFrame(3, 0).ok());
  // a damaged camera.json is an error naming it, on every read
  { std::ofstream(dir_ / "s" / "camera.json") << "{\"format\": \"posecast-camera\"}"; }
  auto again = Dataset::Open(dir_.string());
  ASSERT_TRUE(again.ok());
  for (int attempt = 0; attempt < 2; ++attempt) {
    auto bad = again->ReadFrame(0, 0);
    ASSERT_FALSE(bad.ok());
    EXPECT_NE(bad.status().message().find("camera.json: 'intrinsics' missing"), std::string::npos)
        << bad.status().message();
  }
  // a 'format' given twice, the second a list (found by the camera_json fuzzer: it threw out
  // of the reader), and a frame number beyond int
  for (const char* text :
       {"{\"format\": \"posecast-camera\", \"format\": []}",
        "{\"format\": \"posecast-camera\", \"intrinsics\": {\"width\": 2, \"height\": 3, "
        "\"fx\": 2.0, \"fy\": 2.0, \"cx\": 1.5, \"cy\": 1.0, \"skew\": 0.0}, "
        "\"frames\": [{\"frame\": 4294967296}]}"}) {
    { std::ofstream(dir_ / "s" / "camera.json") << text; }
    auto odd = Dataset::Open(dir_.string());
    ASSERT_TRUE(odd.ok());
    auto bad = odd->ReadFrame(0, 0);
    ASSERT_FALSE(bad.ok()) << text;
    EXPECT_NE(bad.status().message().find("camera.json: '"), std::string::npos)
        << bad.status().message();
  }
  // a joints.csv row with a bad number names the line and the column
  {
    std::ofstream(dir_ / "s" / "joints.csv")
        << "frame,joint,world_x,world_y,world_z\n0,head,1,x,3\n";
  }
  auto csv = Dataset::Open(dir_.string());
  ASSERT_FALSE(csv.ok());
  EXPECT_NE(
      csv.status().message().find("joints.csv:2: column 'world_y': expected a number, got 'x'"),
      std::string::npos)
      << csv.status().message();
  EXPECT_EQ(Dataset::Open((dir_ / "nowhere").string()).status().code(), StatusCode::kNotFound);
}

TEST(Csv, ColumnsByNameTrimmedCellsAndErrorsWithLines) {
  const fs::path p = fs::temp_directory_path() / ("posecast_csv_" + std::to_string(::getpid()));
  { std::ofstream(p) << "frame, joint ,x\r\n\r\n 3,head, 1.5\r\n4,neck,\n"; }
  auto t = ReadCsv(p.string());
  ASSERT_TRUE(t.ok()) << t.status().ToString();
  EXPECT_EQ(t->header, (std::vector<std::string>{"frame", "joint", "x"}));
  EXPECT_EQ(t->lines, (std::vector<int>{3, 4}));
  EXPECT_EQ(*t->Int(0, t->Column("frame")), 3);
  EXPECT_EQ(*t->Joint(1, t->Column("joint")), static_cast<int>(Joint::kNeck));
  EXPECT_EQ(*t->Real(0, t->Column("x")), 1.5);
  EXPECT_TRUE(std::isnan(*t->Real(1, t->Column("x"))));
  EXPECT_EQ(t->Column("y"), -1);
  EXPECT_EQ(t->Require({"frame", "y"}).message(),
            p.string() + ":1: missing column 'y' in the header");
  { std::ofstream(p) << "a,b\n1,2,3\n"; }
  auto wide = ReadCsv(p.string());
  ASSERT_FALSE(wide.ok());
  EXPECT_EQ(wide.status().message(), p.string() + ":2: expected 2 columns, found 3");
  fs::remove(p);
}

}  // namespace
}  // namespace posecast
