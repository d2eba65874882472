#include "posecast/datasets/dataset_writer.h"

#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <csignal>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <gtest/gtest.h>

#include "posecast/core/hash.h"
#include "posecast/renderer/png_io.h"

namespace posecast {
namespace {

namespace fs = std::filesystem;

std::string Slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// a 4 x 3 frame: depth 1 m + 0.25 m per column on row 1, a few invalid pixels, labels = column
FrameRecord MakeFrame(int index) {
  FrameRecord f;
  f.width = 4;
  f.height = 3;
  f.depth_m.assign(12, 2.0f);
  f.depth_m[0] = 0.0f;   // invalid
  f.depth_m[1] = NAN;    // invalid
  f.depth_m[2] = 70.0f;  // beyond 16 bits of millimetres: invalid
  for (int c = 0; c < 4; ++c) f.depth_m[4 + c] = 1.0f + 0.25f * c;
  f.depth_m[11] = 1.234f + 0.001f * index;
  f.labels.resize(12);
  for (int i = 0; i < 12; ++i) f.labels[i] = static_cast<uint8_t>(i % 4);
  f.camera.intrinsics = CameraIntrinsics::FromFov(4, 3, 60, 45);
  f.camera.pose = CameraPose::LookAt({0, -2.5, 1}, {0, 0, 1});
  for (int j = 0; j < kJointCount; ++j) {
    f.joints_world[j] = Eigen::Vector3d(0.01 * j, 0.1 * index, 1.0 + 0.05 * j);
    // every third joint hidden: by an occluder, the body itself or out of view in turn
    f.joint_occlusion[j] = j % 3 != 0 ? 0 : static_cast<uint8_t>(1 + (j / 3) % 3);
  }
  f.joints_world[kJointCount - 1] = Eigen::Vector3d(0, -5, 1);  // behind the camera
  f.occluded_fraction = 0.1 * index;
  f.time_s = index / 25.0;
  return f;
}

SequenceInfo Info(const std::string& hash = "00000000000000aa") {
  SequenceInfo info;
  info.scenario_name = "tiny";
  info.scenario_hash = hash;
  info.seed = 42;
  info.sequence_name = "male_walk_front";
  info.sensor_preset = "sr4000";
  info.action = "walk";
  info.noise = {{"enabled", "true"}, {"axial", "0.5"}};
  return info;
}

class SequenceWriterTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("posecast_seq_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  // files left under temporary names anywhere below dir_
  int TempFiles() const {
    int n = 0;
    for (const auto& e : fs::recursive_directory_iterator(dir_)) {
      n += e.path().filename().string().find(".tmp-") != std::string::npos ||
           e.path().filename().string().find(".partial-") != std::string::npos;
    }
    return n;
  }
  fs::path dir_;
};

TEST_F(SequenceWriterTest, WritesImagesAndRecords) {
  SequenceWriterOptions options;
  options.cloud_pcd = true;
  auto w = SequenceWriter::Open(dir_.string(), Info(), options);
  ASSERT_TRUE(w.ok()) << w.status().ToString();
  EXPECT_FALSE((*w)->resumed());
  for (int i = 0; i < 3; ++i) ASSERT_TRUE((*w)->WriteFrame(MakeFrame(i)).ok());
  ASSERT_TRUE((*w)->Finish().ok());
  EXPECT_EQ(TempFiles(), 0);

  // depth: millimetres, invalid pixels 0
  auto depth = ReadPngGray16((dir_ / "depth" / "000002.png").string());
  ASSERT_TRUE(depth.ok()) << depth.status().ToString();
  ASSERT_EQ(depth->width, 4);
  ASSERT_EQ(depth->height, 3);
  EXPECT_EQ(depth->pixels[0], 0);
  EXPECT_EQ(depth->pixels[1], 0);
  EXPECT_EQ(depth->pixels[2], 0);
  EXPECT_EQ(depth->pixels[3], 2000);
  EXPECT_EQ(depth->pixels[4], 1000);
  EXPECT_EQ(depth->pixels[7], 1750);
  EXPECT_EQ(depth->pixels[11], 1236);  // 1.234 + 0.002 m
  // labels: 8-bit values as given (read back expanded to RGB)
  auto labels = ReadPngRgb8((dir_ / "labels" / "000001.png").string());
  ASSERT_TRUE(labels.ok()) << labels.status().ToString();
  for (int i = 0; i < 12; ++i) EXPECT_EQ(labels->rgb[3 * i], i % 4);

  // joints.csv: header + 3 frames x 15 joints; world -> camera -> pixel consistent
  std::istringstream csv(Slurp(dir_ / "joints.csv"));
  std::string line;
  std::getline(csv, line);
  EXPECT_EQ(line,
            "frame,time_s,joint,world_x,world_y,world_z,camera_x,camera_y,camera_z,u,v,"
            "visible,occlusion,part_occluded");
  int rows = 0;
  std::string head_row, last_row;
  while (std::getline(csv, line)) {
    if (rows == 15) head_row = line;  // frame 1, head
    last_row = line;
    ++rows;
  }
  EXPECT_EQ(rows, 3 * kJointCount);
  // frame 1 head: world (0, 0.1, 1) seen from (0, -2.5, 1) looking +Y: camera (0, 0, 2.6),
  // the principal point (1.5, 1)
  EXPECT_EQ(head_row,
            "1,0.040000,head,0.000000,0.100000,1.000000,0.000000,0.000000,2.600000,1.500,1.000,0,"
            "occluder,0.0000");
  // the joint behind the camera has no pixel
  EXPECT_NE(last_row.find("left_ankle"), std::string::npos);
  EXPECT_NE(last_row.find(",,,1"), std::string::npos) << last_row;
  EXPECT_NE(Slurp(dir_ / "camera.json").find("\"fx\""), std::string::npos);
  const std::string meta = Slurp(dir_ / "meta.json");
  EXPECT_NE(meta.find("\"text_hash\": \"00000000000000aa\""), std::string::npos) << meta;
  EXPECT_NE(meta.find("\"axial\": \"0.5\""), std::string::npos);
  EXPECT_NE(meta.find("\"frame_count\": 3"), std::string::npos);
  EXPECT_NE(meta.find("0.2"), std::string::npos);  // frame 2's occluded fraction
}

TEST_F(SequenceWriterTest, PcdHeaderAndPoints) {
  const FrameRecord f = MakeFrame(0);
  fs::create_directories(dir_);
  const fs::path path = dir_ / "c.pcd";
  ASSERT_TRUE(WriteDepthPcd(path.string(), f).ok());
  const std::string bytes = Slurp(path);
  const std::string header_end = "DATA binary\n";
  const size_t at = bytes.find(header_end);
  ASSERT_NE(at, std::string::npos);
  const std::string header = bytes.substr(0, at);
  EXPECT_NE(header.find("VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\n"),
            std::string::npos);
  EXPECT_NE(header.find("WIDTH 10\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 10\n"),
            std::string::npos)
      << header;
  const size_t data = at + header_end.size();
  // the 70 m pixel has no 16-bit millimetre value but is a valid point
  ASSERT_EQ(bytes.size() - data, 10 * 3 * sizeof(float));
  float p[3];
  // the first valid pixel is (col 2, row 0), depth 70: x = (2 - cx) z / fx
  std::memcpy(p, bytes.data() + data, sizeof(p));
  const CameraIntrinsics& k = f.camera.intrinsics;
  EXPECT_NEAR(p[0], (2 - k.cx) * 70 / k.fx, 1e-4);
  EXPECT_NEAR(p[1], (0 - k.cy) * 70 / k.fy, 1e-4);
  EXPECT_NEAR(p[2], 70, 1e-5);
}

TEST_F(SequenceWriterTest, ResumesAfterLastCompleteFrame) {
  {
    auto w = SequenceWriter::Open(dir_.string(), Info());
    ASSERT_TRUE(w.ok());
    ASSERT_TRUE((*w)->WriteFrame(MakeFrame(0)).ok());
    ASSERT_TRUE((*w)->WriteFrame(MakeFrame(1)).ok());
  }  // "crash" before Finish
  // a half-appended record after the last progress write must be ignored
  { std::ofstream(dir_ / "frames.jsonl", std::ios::app) << "{\"frame\": 2, \"trunc"; }
  auto w = SequenceWriter::Open(dir_.string(), Info());
  ASSERT_TRUE(w.ok()) << w.status().ToString();
  EXPECT_TRUE((*w)->resumed());
  EXPECT_EQ((*w)->frames_done(), 2);
  ASSERT_TRUE((*w)->WriteFrame(MakeFrame(2)).ok());
  ASSERT_TRUE((*w)->Finish().ok());
  std::istringstream csv(Slurp(dir_ / "joints.csv"));
  std::string line;
  int rows = 0;
  while (std::getline(csv, line)) ++rows;
  EXPECT_EQ(rows, 1 + 3 * kJointCount);
  EXPECT_TRUE(fs::exists(dir_ / "depth" / "000002.png"));
  const std::string progress = Slurp(dir_ / "progress.json");
  EXPECT_NE(progress.find("\"frames_done\": 3"), std::string::npos) << progress;
  EXPECT_NE(progress.find("\"finished\": true"), std::string::npos);
}

TEST_F(SequenceWriterTest, FailedJournalAppendLeavesNoPartialRecord) {
  SequenceWriterOptions images_off;
  images_off.depth_png = false;
  images_off.labels_png = false;
  {
    auto w = SequenceWriter::Open(dir_.string(), Info(), images_off);
    ASSERT_TRUE(w.ok());
    ASSERT_TRUE((*w)->WriteFrame(MakeFrame(0)).ok());
    // the file size limit lets only 10 more bytes of the second record reach the journal
    const uintmax_t journal = fs::file_size(dir_ / "frames.jsonl");
    struct rlimit saved;
    ASSERT_EQ(getrlimit(RLIMIT_FSIZE, &saved), 0);
    const auto old_handler = std::signal(SIGXFSZ, SIG_IGN);
    struct rlimit small = saved;
    small.rlim_cur = journal + 10;
    ASSERT_EQ(setrlimit(RLIMIT_FSIZE, &small), 0);
    const Status failed = (*w)->WriteFrame(MakeFrame(1));
    ASSERT_EQ(setrlimit(RLIMIT_FSIZE, &saved), 0);
    std::signal(SIGXFSZ, old_handler);
    EXPECT_EQ(failed.code(), StatusCode::kIoError) << failed.ToString();
    EXPECT_EQ(fs::file_size(dir_ / "frames.jsonl"), journal);
    EXPECT_EQ((*w)->frames_done(), 1);
    // the writer goes on after the failure
    ASSERT_TRUE((*w)->WriteFrame(MakeFrame(1)).ok());
  }
  auto w = SequenceWriter::Open(dir_.string(), Info(), images_off);
  ASSERT_TRUE(w.ok()) << w.status().ToString();
  EXPECT_TRUE((*w)->resumed());
  EXPECT_EQ((*w)->frames_done(), 2);
}

TEST_F(SequenceWriterTest, OtherScenarioNeedsForce) {
  {
    auto w = SequenceWriter::Open(dir_.string(), Info("00000000000000aa"));
    ASSERT_TRUE(w.ok());
    ASSERT_TRUE((*w)->WriteFrame(MakeFrame(0)).ok());
    ASSERT_TRUE((*w)->WriteFrame(MakeFrame(1)).ok());
  }
  auto refused = SequenceWriter::Open(dir_.string(), Info("00000000000000bb"));
  ASSERT_FALSE(refused.ok());
  EXPECT_NE(refused.status().message().find("00000000000000aa"), std::string::npos);
  EXPECT_NE(refused.status().message().find("--force"), std::string::npos);
  EXPECT_TRUE(fs::exists(dir_ / "depth" / "000001.png"));  // nothing was touched
  SequenceWriterOptions force;
  force.force = true;
  auto w = SequenceWriter::Open(dir_.string(), Info("00000000000000bb"), force);
  ASSERT_TRUE(w.ok()) << w.status().ToString();
  EXPECT_FALSE((*w)->resumed());
  EXPECT_EQ((*w)->frames_done(), 0);
  EXPECT_FALSE(fs::exists(dir_ / "depth" / "000001.png"));  // the old frames are gone
}

TEST_F(SequenceWriterTest, RejectsBadFrames) {
  auto w = SequenceWriter::Open(dir_.string(), Info());
  ASSERT_TRUE(w.ok());
  FrameRecord f = MakeFrame(0);
  f.depth_m.pop_back();
  EXPECT_NE((*w)->WriteFrame(f).message().find("'depth_m' holds 11 values"), std::string::npos);
  f = MakeFrame(0);
  f.occluded_fraction = 1.5;
  EXPECT_FALSE((*w)->WriteFrame(f).ok());
  ASSERT_TRUE((*w)->WriteFrame(MakeFrame(0)).ok());
  f = MakeFrame(1);
  f.camera.intrinsics.fx *= 2;
  EXPECT_NE((*w)->WriteFrame(f).message().find("intrinsics differ"), std::string::npos);
  EXPECT_EQ((*w)->frames_done(), 1);
  EXPECT_EQ(TempFiles(), 0);
  SequenceInfo no_hash = Info();
  no_hash.scenario_hash.clear();
  EXPECT_FALSE(SequenceWriter::Open((dir_ / "x").string(), no_hash).ok());
}

// the journal's CRC-32 as progress.json records it
TEST_F(SequenceWriterTest, ProgressRecordsTheJournalsChecksum) {
  {
    auto w = SequenceWriter::Open(dir_.string(), Info());
    ASSERT_TRUE(w.ok());
    for (int f = 0; f < 3; ++f) ASSERT_TRUE((*w)->WriteFrame(MakeFrame(f)).ok());
  }
  const std::string journal = Slurp(dir_ / "frames.jsonl");
  const std::string progress = Slurp(dir_ / "progress.json");
  EXPECT_NE(progress.find("\"journal_crc32\": " +
                          std::to_string(Crc32(journal.data(), journal.size())) + ","),
            std::string::npos)
      << progress;
  // a resumed writer goes on from the recorded value
  {
    auto w = SequenceWriter::Open(dir_.string(), Info());
    ASSERT_TRUE(w.ok()) << w.status().ToString();
    ASSERT_TRUE((*w)->WriteFrame(MakeFrame(3)).ok());
    ASSERT_TRUE((*w)->Finish().ok());
  }
  const std::string longer = Slurp(dir_ / "frames.jsonl");
  EXPECT_NE(Slurp(dir_ / "progress.json")
                .find("\"journal_crc32\": " + std::to_string(Crc32(longer.data(), longer.size()))),
            std::string::npos);
}

TEST_F(SequenceWriterTest, AnEditedJournalIsRefused) {
  {
    auto w = SequenceWriter::Open(dir_.string(), Info());
    ASSERT_TRUE(w.ok());
    for (int f = 0; f < 3; ++f) ASSERT_TRUE((*w)->WriteFrame(MakeFrame(f)).ok());
  }
  // one digit of frame 1's time changed: every record still parses
  std::string journal = Slurp(dir_ / "frames.jsonl");
  const size_t at = journal.find("0.04");
  ASSERT_NE(at, std::string::npos) << journal;
  journal[at + 3] = '5';
  { std::ofstream(dir_ / "frames.jsonl", std::ios::binary | std::ios::trunc) << journal; }
  auto refused = SequenceWriter::Open(dir_.string(), Info());
  ASSERT_FALSE(refused.ok());
  EXPECT_EQ(refused.status().code(), StatusCode::kInvalidArgument);
  const std::string m = refused.status().message();
  EXPECT_NE(m.find((dir_ / "frames.jsonl").string() + ": its CRC-32 is "), std::string::npos) << m;
  EXPECT_NE(m.find("--force"), std::string::npos) << m;
  EXPECT_TRUE(fs::exists(dir_ / "depth" / "000002.png"));  // nothing was touched
  // --force starts the sequence over
  SequenceWriterOptions force;
  force.force = true;
  auto w = SequenceWriter::Open(dir_.string(), Info(), force);
  ASSERT_TRUE(w.ok()) << w.status().ToString();
  EXPECT_FALSE((*w)->resumed());
  EXPECT_EQ((*w)->frames_done(), 0);
  EXPECT_FALSE(fs::exists(dir_ / "depth" / "000002.png"));
}

// the shards' parts assembled: the checksum is the single writer's, and an edited part is refused
TEST_F(SequenceWriterTest, AssembledChecksumIsTheSingleWritersAndPartsAreChecked) {
  auto write = [&](const fs::path& folder, int first, int end) {
    SequenceWriterOptions o;
    o.first_frame = first;
    auto w = SequenceWriter::Open(folder.string(), Info(), o);
    ASSERT_TRUE(w.ok()) << w.status().ToString();
    for (int f = first; f < end; ++f) ASSERT_TRUE((*w)->WriteFrame(MakeFrame(f)).ok());
    ASSERT_TRUE((*w)->Finish().ok());
  };
  write(dir_ / "single", 0, 4);
  write(dir_ / "part0", 0, 2);
  write(dir_ / "part1", 2, 4);
  const std::vector<std::string> parts = {(dir_ / "part0").string(), (dir_ / "part1").string()};
  ASSERT_TRUE(SequenceWriter::Assemble(parts, (dir_ / "merged").string(), {}).ok());
  for (const char* f : {"progress.json", "frames.jsonl", "meta.json", "joints.csv"})
    EXPECT_EQ(Slurp(dir_ / "merged" / f), Slurp(dir_ / "single" / f)) << f;
  EXPECT_NE(Slurp(dir_ / "merged" / "progress.json").find("\"journal_crc32\""), std::string::npos);
  // one digit of part 1's journal changed
  std::string journal = Slurp(dir_ / "part1" / "frames.jsonl");
  const size_t at = journal.find("\"time_s\":0.08");
  ASSERT_NE(at, std::string::npos) << journal;
  journal[at + 13] = '9';
  { std::ofstream(dir_ / "part1" / "frames.jsonl", std::ios::binary | std::ios::trunc) << journal; }
  const Status refused = SequenceWriter::Assemble(parts, (dir_ / "merged2").string(), {});
  ASSERT_FALSE(refused.ok());
  EXPECT_NE(refused.message().find((dir_ / "part1" / "frames.jsonl").string() + ": its CRC-32"),
            std::string::npos)
      << refused.message();
}

TEST_F(SequenceWriterTest, ARecordWithoutAChecksumIsResumed) {
  {
    auto w = SequenceWriter::Open(dir_.string(), Info());
    ASSERT_TRUE(w.ok());
    for (int f = 0; f < 2; ++f) ASSERT_TRUE((*w)->WriteFrame(MakeFrame(f)).ok());
  }
  // an older posecast's record
  std::string progress = Slurp(dir_ / "progress.json");
  const size_t key = progress.find("  \"journal_crc32\"");
  ASSERT_NE(key, std::string::npos);
  progress.erase(key, progress.find('\n', key) + 1 - key);
  { std::ofstream(dir_ / "progress.json", std::ios::trunc) << progress; }
  auto w = SequenceWriter::Open(dir_.string(), Info());
  ASSERT_TRUE(w.ok()) << w.status().ToString();
  EXPECT_EQ((*w)->frames_done(), 2);
}

TEST_F(SequenceWriterTest, OpenRemovesTheTemporariesOfAKilledRun) {
  {
    auto w = SequenceWriter::Open(dir_.string(), Info());
    ASSERT_TRUE(w.ok());
    ASSERT_TRUE((*w)->WriteFrame(MakeFrame(0)).ok());
  }
  // a process that has ended, and the names its writes had when it was killed
  const pid_t child = ::fork();
  if (child == 0) ::_exit(0);
  int status = 0;
  ::waitpid(child, &status, 0);
  const std::string dead = ".tmp-" + std::to_string(child) + "-";
  const std::string mine = ".tmp-" + std::to_string(::getpid()) + "-";
  fs::create_directories(dir_ / "previews");
  for (const std::string& name :
       {"progress.json" + dead + "7", "depth/000001.png" + dead + "8",
        "labels/000001.png" + dead + "9", "previews/000001.png" + dead + "10",
        "depth/000001.png" + mine + "99"}) {
    std::ofstream(dir_ / name) << "partial";
  }
  EXPECT_EQ(TempFiles(), 5);
  auto w = SequenceWriter::Open(dir_.string(), Info());
  ASSERT_TRUE(w.ok()) << w.status().ToString();
  EXPECT_EQ((*w)->frames_done(), 1);
  // this process's own temporary may be a write in progress: kept
  EXPECT_EQ(TempFiles(), 1);
  EXPECT_TRUE(fs::exists(dir_ / ("depth/000001.png" + mine + "99")));
}

TEST_F(SequenceWriterTest, CorruptProgressIsAnError) {
  fs::create_directories(dir_);
  { std::ofstream(dir_ / "progress.json") << "{not json"; }
  auto w = SequenceWriter::Open(dir_.string(), Info());
  ASSERT_FALSE(w.ok());
  EXPECT_NE(w.status().message().find("progress.json"), std::string::npos);
  EXPECT_NE(w.status().message().find("--force"), std::string::npos);
  // as the message says, --force starts over
  SequenceWriterOptions force;
  force.force = true;
  auto over = SequenceWriter::Open(dir_.string(), Info(), force);
  ASSERT_TRUE(over.ok()) << over.status().ToString();
  EXPECT_EQ((*over)->frames_done(), 0);
  EXPECT_FALSE(fs::exists(dir_ / "progress.json"));
  // and so it does for a journal shorter than its record
  ASSERT_TRUE((*over)->WriteFrame(MakeFrame(0)).ok());
  ASSERT_TRUE((*over)->WriteFrame(MakeFrame(1)).ok());
  fs::resize_file(dir_ / "frames.jsonl", 10);
  EXPECT_NE(SequenceWriter::Open(dir_.string(), Info()).status().message().find("shorter than"),
            std::string::npos);
  auto again = SequenceWriter::Open(dir_.string(), Info(), force);
  ASSERT_TRUE(again.ok()) << again.status().ToString();
  EXPECT_EQ((*again)->frames_done(), 0);
}

// the inputs tests/fuzz/corpus/journal/regression-* replay: a record of no frames whose
// journal_bytes is 3e9 had the journal resized to 3 GB and read whole; a count of 1e300 was
// cast to an integer (undefined behaviour)
TEST_F(SequenceWriterTest, DamagedCountsInTheRecordAreRefused) {
  fs::create_directories(dir_);
  const std::string head = "{\"scenario_hash\": \"" + Info().scenario_hash + "\", ";
  { std::ofstream(dir_ / "frames.jsonl") << "{}\n"; }
  {
    std::ofstream(dir_ / "progress.json")
        << head << "\"frames_done\": 0, \"journal_bytes\": 3000000000, \"intrinsics\": null}";
  }
  auto huge = SequenceWriter::Open(dir_.string(), Info());
  ASSERT_FALSE(huge.ok());
  EXPECT_NE(huge.status().message().find("frames.jsonl: shorter than progress.json records "
                                         "(3000000000 bytes)"),
            std::string::npos)
      << huge.status().message();
  EXPECT_EQ(fs::file_size(dir_ / "frames.jsonl"), 3u);
  {
    std::ofstream(dir_ / "progress.json", std::ios::trunc)
        << head << "\"frames_done\": 1e300, \"journal_bytes\": 0, \"intrinsics\": null}";
  }
  auto cast = SequenceWriter::Open(dir_.string(), Info());
  ASSERT_FALSE(cast.ok());
  EXPECT_NE(cast.status().message().find("'frames_done' must be an integer in [0, "),
            std::string::npos)
      << cast.status().message();
}

}  // namespace
}  // namespace posecast
