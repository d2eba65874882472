// The occlusion outputs of a sequence folder on hand-built frames: occlusion/ and
// amodal_labels/ PNGs, joints.csv's occlusion and part_occluded columns, meta.json's per-frame
// occlusion lists and block, the records a resumed writer keeps (also those of an older
// posecast), and the Dataset reader reading all of it back, or tolerating its absence.
#include <unistd.h>

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "posecast/datasets/dataset.h"
#include "posecast/datasets/dataset_writer.h"
#include "posecast/renderer/png_io.h"
#include "posecast/scenarios/simulation.h"

namespace posecast {
namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;

std::string Slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

std::vector<std::string> Lines(const fs::path& p) {
  std::istringstream in(Slurp(p));
  std::vector<std::string> lines;
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

int Part(BodyPart p) { return static_cast<int>(p); }

// a 4 x 3 frame with occlusion ground truth; frame 1 has no target and no placed occluder
FrameRecord MakeFrame(int index) {
  FrameRecord f;
  f.width = 4;
  f.height = 3;
  f.depth_m.assign(12, 2.0f);
  f.labels.assign(12, 1);
  f.camera.intrinsics = CameraIntrinsics::FromFov(4, 3, 60, 45);
  f.camera.pose = CameraPose::LookAt({0, -2.5, 1}, {0, 0, 1});
  for (int j = 0; j < kJointCount; ++j) {
    f.joints_world[j] = Eigen::Vector3d(0.01 * j, 0.1 * index, 1.0 + 0.05 * j);
    f.joint_occlusion[j] = static_cast<uint8_t>((j + index) % 4);
    f.joint_part_occluded[j] = 0.125f * ((j + index) % 9);
  }
  f.occlusion_mask.resize(12);
  f.amodal_labels.resize(12);
  for (int i = 0; i < 12; ++i) {
    f.occlusion_mask[i] = static_cast<uint8_t>((i + index) % 6);  // none .. occluder 2
    f.amodal_labels[i] = static_cast<uint8_t>((3 * i + index) % 15);
  }
  f.part_pixels[Part(BodyPart::kTorso)] = 5;
  f.part_occluded[Part(BodyPart::kTorso)] = 0.4f;
  f.part_pixels[Part(BodyPart::kHead)] = 2;
  f.part_occluded[Part(BodyPart::kHead)] = 0.5f;
  f.part_occluded[Part(BodyPart::kLeftHip)] = 0;  // no pixels: left out of meta.json
  f.occluded_fraction = 0.3 + 0.01 * index;
  if (index != 1) {
    f.occlusion_target = 0.3;
    f.occluder_kind = "box";
  }
  f.time_s = index / 25.0;
  return f;
}

SequenceInfo Info() {
  SequenceInfo info;
  info.scenario_name = "tiny";
  info.scenario_hash = "00000000000000aa";
  info.seed = 42;
  info.sequence_name = "male_walk_front";
  info.sensor_preset = "sr4000";
  info.action = "walk";
  return info;
}

SequenceWriterOptions WithOcclusion() {
  SequenceWriterOptions o;
  o.occlusion_png = true;
  o.fsync = false;
  return o;
}

class OcclusionOutputsTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("posecast_occl_out_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

TEST_F(OcclusionOutputsTest, MasksAmodalLabelsColumnsAndMeta) {
  SequenceInfo info = Info();
  ScenarioOcclusion block;
  block.target.kind = OcclusionTarget::Kind::kUniform;
  block.target.low = 0.2;
  block.target.high = 0.4;
  block.parts = {static_cast<uint8_t>(BodyPart::kLeftUpperLeg),
                 static_cast<uint8_t>(BodyPart::kLeftLowerLeg)};
  block.part_names = {"left_leg"};
  block.kinds = {OccluderKind::kBox, OccluderKind::kWall};
  info.occlusion = block;
  auto w = SequenceWriter::Open(dir_.string(), info, WithOcclusion());
  ASSERT_TRUE(w.ok()) << w.status().ToString();
  for (int i = 0; i < 2; ++i) ASSERT_TRUE((*w)->WriteFrame(MakeFrame(i)).ok());
  ASSERT_TRUE((*w)->Finish().ok());

  // the PNGs hold the values as they are, 8-bit grey
  for (int i = 0; i < 2; ++i) {
    const FrameRecord f = MakeFrame(i);
    auto mask =
        ReadPngGray8((dir_ / "occlusion" / ("00000" + std::to_string(i) + ".png")).string());
    ASSERT_TRUE(mask.ok()) << mask.status().ToString();
    EXPECT_EQ(mask->width, 4);
    EXPECT_EQ(mask->pixels, f.occlusion_mask);
    auto amodal =
        ReadPngGray8((dir_ / "amodal_labels" / ("00000" + std::to_string(i) + ".png")).string());
    ASSERT_TRUE(amodal.ok()) << amodal.status().ToString();
    EXPECT_EQ(amodal->pixels, f.amodal_labels);
  }

  // joints.csv: the old columns first, then occlusion and part_occluded
  const std::vector<std::string> csv = Lines(dir_ / "joints.csv");
  ASSERT_EQ(csv.size(), 1u + 2 * kJointCount);
  EXPECT_EQ(csv[0],
            "frame,time_s,joint,world_x,world_y,world_z,camera_x,camera_y,camera_z,u,v,visible,"
            "occlusion,part_occluded");
  // frame 0: joint j has state j % 4 and share 0.125 (j % 9)
  const std::string names[4] = {"visible", "occluder", "self", "out_of_view"};
  for (int j = 0; j < kJointCount; ++j) {
    const std::string& row = csv[1 + j];
    const std::string tail = std::string(j % 4 == 0 ? ",1," : ",0,") + names[j % 4] + "," +
                             std::to_string(0.125 * (j % 9)).substr(0, 6);
    EXPECT_EQ(row.substr(row.size() - tail.size()), tail) << row;
  }
  // frame 1 joint 2: state 3, share 0.375
  EXPECT_NE(csv[1 + kJointCount + 2].find(",0,out_of_view,0.3750"), std::string::npos);

  // meta.json: per frame target (null without), kind, the parts with pixels; the block
  const json meta = json::parse(Slurp(dir_ / "meta.json"));
  EXPECT_EQ(meta["occlusion_target"], json::parse("[0.3, null]"));
  EXPECT_EQ(meta["occluder_kind"], json::parse(R"(["box", ""])"));
  EXPECT_EQ(meta["part_occluded"][0], json::parse(R"({"torso": 0.4, "head": 0.5})"));
  EXPECT_NEAR(meta["occluded_fraction"][1].get<double>(), 0.31, 1e-12);
  const json& b = meta["occlusion"];
  EXPECT_EQ(b["target"], json::parse(R"({"distribution": "uniform", "low": 0.2, "high": 0.4})"));
  EXPECT_EQ(b["parts"], json::parse(R"(["left_upper_leg", "left_lower_leg"])"));
  EXPECT_EQ(b["parts_as_written"], json::parse(R"(["left_leg"])"));
  EXPECT_EQ(b["kinds"], json::parse(R"(["box", "wall"])"));
  EXPECT_EQ(b["per"], "frame");

  // the records the summary is built from: parts without pixels are NaN
  const std::vector<FrameOcclusion> records = (*w)->FrameOcclusions();
  ASSERT_EQ(records.size(), 2u);
  EXPECT_TRUE(records[0].has_ground_truth);
  EXPECT_EQ(records[0].occluder_kind, "box");
  EXPECT_TRUE(std::isnan(records[1].occlusion_target));
  EXPECT_FLOAT_EQ(records[0].part_occluded[Part(BodyPart::kTorso)], 0.4f);
  EXPECT_TRUE(std::isnan(records[0].part_occluded[Part(BodyPart::kLeftHip)]));
  EXPECT_EQ(records[1].joint_occlusion[2], 3);

  // without an occlusion block meta.json says null
  fs::remove_all(dir_);
  auto plain = SequenceWriter::Open(dir_.string(), Info(), WithOcclusion());
  ASSERT_TRUE(plain.ok());
  ASSERT_TRUE((*plain)->WriteFrame(MakeFrame(0)).ok());
  ASSERT_TRUE((*plain)->Finish().ok());
  EXPECT_TRUE(json::parse(Slurp(dir_ / "meta.json"))["occlusion"].is_null());
}

TEST_F(OcclusionOutputsTest, TheReaderReadsTheColumnsAndTheMetaLists) {
  auto w = SequenceWriter::Open(dir_.string(), Info(), WithOcclusion());
  ASSERT_TRUE(w.ok());
  for (int i = 0; i < 3; ++i) ASSERT_TRUE((*w)->WriteFrame(MakeFrame(i)).ok());
  ASSERT_TRUE((*w)->Finish().ok());
  auto d = Dataset::Open(dir_.string());
  ASSERT_TRUE(d.ok()) << d.status().ToString();
  const DatasetSequence& s = d->sequences()[0];
  ASSERT_EQ(s.joint_occlusion.size(), 3u);
  for (int f = 0; f < 3; ++f) {
    const FrameRecord r = MakeFrame(f);
    EXPECT_EQ(s.joint_occlusion[f], r.joint_occlusion) << f;
    for (int j = 0; j < kJointCount; ++j)
      EXPECT_NEAR(s.joint_part_occluded[f][j], r.joint_part_occluded[j], 5e-5) << f << " " << j;
    EXPECT_DOUBLE_EQ(s.occluded_fraction[f], r.occluded_fraction);
  }
  EXPECT_DOUBLE_EQ(s.occlusion_target[0], 0.3);
  EXPECT_TRUE(std::isnan(s.occlusion_target[1]));
  EXPECT_DOUBLE_EQ(s.occlusion_target[2], 0.3);
}

TEST_F(OcclusionOutputsTest, ADatasetOfAnOlderPosecastReadsAsUnknown) {
  fs::create_directories(dir_);
  {
    std::ofstream(dir_ / "joints.csv")
        << "frame,time_s,joint,world_x,world_y,world_z,camera_x,camera_y,camera_z,u,v,visible\n"
        << "0,0.0,head,0,0,1,0,0,2,1,1,1\n1,0.04,head,0,0,1,0,0,2,1,1,0\n";
    std::ofstream(dir_ / "meta.json") << R"({"action": "walk", "occluded_fraction": [0.25]})";
  }
  auto d = Dataset::Open(dir_.string());
  ASSERT_TRUE(d.ok()) << d.status().ToString();
  const DatasetSequence& s = d->sequences()[0];
  ASSERT_EQ(s.frames.size(), 2u);
  for (int f = 0; f < 2; ++f) {
    for (int j = 0; j < kJointCount; ++j) {
      EXPECT_EQ(s.joint_occlusion[f][j], kJointOcclusionUnknown);
      EXPECT_TRUE(std::isnan(s.joint_part_occluded[f][j]));
    }
    EXPECT_TRUE(std::isnan(s.occlusion_target[f]));
  }
  EXPECT_DOUBLE_EQ(s.occluded_fraction[0], 0.25);
  EXPECT_TRUE(std::isnan(s.occluded_fraction[1]));  // beyond meta.json's list
  // no meta.json at all
  fs::remove(dir_ / "meta.json");
  auto bare = Dataset::Open(dir_.string());
  ASSERT_TRUE(bare.ok());
  EXPECT_TRUE(std::isnan(bare->sequences()[0].occluded_fraction[0]));
}

TEST_F(OcclusionOutputsTest, TheReaderNamesBadCellsAndLists) {
  fs::create_directories(dir_);
  const std::string header =
      "frame,time_s,joint,world_x,world_y,world_z,camera_x,camera_y,camera_z,u,v,visible,"
      "occlusion,part_occluded\n";
  { std::ofstream(dir_ / "joints.csv") << header << "0,0,head,0,0,1,0,0,2,1,1,0,hidden,0.5\n"; }
  auto bad_state = Dataset::Open(dir_.string());
  ASSERT_FALSE(bad_state.ok());
  EXPECT_NE(bad_state.status().message().find(
                "joints.csv:2: column 'occlusion': expected visible, occluder, self, out_of_view "
                "or nothing, got 'hidden'"),
            std::string::npos)
      << bad_state.status().message();
  { std::ofstream(dir_ / "joints.csv") << header << "0,0,head,0,0,1,0,0,2,1,1,0,self,1.5\n"; }
  auto bad_share = Dataset::Open(dir_.string());
  ASSERT_FALSE(bad_share.ok());
  EXPECT_NE(bad_share.status().message().find("joints.csv:2: column 'part_occluded'"),
            std::string::npos)
      << bad_share.status().message();
  { std::ofstream(dir_ / "joints.csv") << header << "0,0,head,0,0,1,0,0,2,1,1,0,self,0.5\n"; }
  { std::ofstream(dir_ / "meta.json") << R"({"occlusion_target": 0.3})"; }
  auto bad_list = Dataset::Open(dir_.string());
  ASSERT_FALSE(bad_list.ok());
  EXPECT_NE(bad_list.status().message().find("meta.json: 'occlusion_target' must be a list"),
            std::string::npos)
      << bad_list.status().message();
  { std::ofstream(dir_ / "meta.json") << R"({"occluded_fraction": ["a"]})"; }
  auto bad_entry = Dataset::Open(dir_.string());
  ASSERT_FALSE(bad_entry.ok());
  EXPECT_NE(bad_entry.status().message().find("'occluded_fraction' entry 0"), std::string::npos)
      << bad_entry.status().message();
}

TEST_F(OcclusionOutputsTest, RefusesFramesWithoutOrWithBadGroundTruth) {
  auto w = SequenceWriter::Open(dir_.string(), Info(), WithOcclusion());
  ASSERT_TRUE(w.ok());
  FrameRecord f = MakeFrame(0);
  f.occlusion_mask.clear();
  const Status no_mask = (*w)->WriteFrame(f);
  EXPECT_NE(no_mask.message().find("occlusion/000000.png: the frame carries no occlusion mask"),
            std::string::npos)
      << no_mask.ToString();
  f = MakeFrame(0);
  f.amodal_labels.pop_back();
  EXPECT_NE((*w)->WriteFrame(f).message().find("'amodal_labels' holds 11 values for 12 pixels"),
            std::string::npos);
  f = MakeFrame(0);
  f.joint_occlusion[3] = 7;
  EXPECT_NE((*w)->WriteFrame(f).message().find("joint 'left_shoulder': 'joint_occlusion' 7"),
            std::string::npos);
  f = MakeFrame(0);
  f.occlusion_target = 1.5;
  EXPECT_NE((*w)->WriteFrame(f).message().find("'occlusion_target' must be in [0, 1]"),
            std::string::npos);
  f = MakeFrame(0);
  f.part_occluded[2] = -0.1f;
  EXPECT_NE((*w)->WriteFrame(f).message().find("part 'head'"), std::string::npos);
  EXPECT_EQ((*w)->frames_done(), 0);
  // with the occlusion outputs off, a frame without a mask is fine
  fs::remove_all(dir_);
  SequenceWriterOptions off;
  off.fsync = false;
  auto plain = SequenceWriter::Open(dir_.string(), Info(), off);
  ASSERT_TRUE(plain.ok());
  f = MakeFrame(0);
  f.occlusion_mask.clear();
  f.amodal_labels.clear();
  EXPECT_TRUE((*plain)->WriteFrame(f).ok());
  EXPECT_FALSE(fs::exists(dir_ / "occlusion"));
}

// a journal of an older posecast (no occlusion keys) resumes: its frames keep their occluded
// fraction and visibility, with empty occlusion cells; new frames carry everything
TEST_F(OcclusionOutputsTest, ResumesAJournalWithoutTheOcclusionKeys) {
  {
    auto w = SequenceWriter::Open(dir_.string(), Info(), WithOcclusion());
    ASSERT_TRUE(w.ok());
    for (int i = 0; i < 2; ++i) ASSERT_TRUE((*w)->WriteFrame(MakeFrame(i)).ok());
  }
  std::string journal;
  for (const std::string& line : Lines(dir_ / "frames.jsonl")) {
    json record = json::parse(line);
    for (const char* key : {"occlusion_target", "occluder_kind", "joint_occlusion",
                            "joint_part_occluded", "part_occluded"})
      record.erase(key);
    journal += record.dump() + "\n";
  }
  { std::ofstream(dir_ / "frames.jsonl", std::ios::binary) << journal; }
  json progress = json::parse(Slurp(dir_ / "progress.json"));
  progress["journal_bytes"] = journal.size();
  // the older posecast that wrote such a journal recorded no checksum of it
  progress.erase("journal_crc32");
  { std::ofstream(dir_ / "progress.json") << progress.dump(2); }

  auto w = SequenceWriter::Open(dir_.string(), Info(), WithOcclusion());
  ASSERT_TRUE(w.ok()) << w.status().ToString();
  EXPECT_EQ((*w)->frames_done(), 2);
  ASSERT_TRUE((*w)->WriteFrame(MakeFrame(2)).ok());
  ASSERT_TRUE((*w)->Finish().ok());
  const std::vector<FrameOcclusion> records = (*w)->FrameOcclusions();
  ASSERT_EQ(records.size(), 3u);
  EXPECT_FALSE(records[0].has_ground_truth);
  EXPECT_DOUBLE_EQ(records[1].occluded_fraction, 0.31);
  EXPECT_TRUE(records[2].has_ground_truth);
  const std::vector<std::string> csv = Lines(dir_ / "joints.csv");
  // frame 0 joint 1 (occluder: not visible) keeps visible = 0 and has empty cells
  EXPECT_EQ(csv[2].substr(csv[2].size() - 4), ",0,,") << csv[2];
  // frame 2 joint 0: state (0 + 2) % 4 = self, share 0.125 * 2
  EXPECT_EQ(csv[1 + 2 * kJointCount].substr(csv[1 + 2 * kJointCount].size() - 14), ",0,self,0.2500")
      << csv[1 + 2 * kJointCount];
}

}  // namespace
}  // namespace posecast
