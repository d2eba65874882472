#include "posecast/datasets/shards.h"

#include <unistd.h>

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <random>
#include <sstream>

#include "posecast/datasets/generator.h"
#include "posecast/scenarios/scenario.h"

namespace posecast {
namespace {

namespace fs = std::filesystem;

TEST(ShardsTest, ParsesShardsAndNamesWhatIsWrong) {
  auto s = ParseShard("3/7");
  ASSERT_TRUE(s.ok()) << s.status().ToString();
  EXPECT_EQ(s->index, 3);
  EXPECT_EQ(s->count, 7);
  EXPECT_TRUE(ParseShard("0/1").ok());
  for (const char* bad :
       {"", "3", "3/", "/7", "7/7", "-1/4", "1/0", "a/b", "1/4x", "1 /4", "0/100001"}) {
    auto r = ParseShard(bad);
    ASSERT_FALSE(r.ok()) << bad;
    EXPECT_NE(r.status().message().find("--shard"), std::string::npos) << r.status().ToString();
  }
  EXPECT_NE(ParseShard("4/4").status().message().find("[0, 3]"), std::string::npos);
}

// every frame of the run in exactly one shard, in run order, each shard floor or ceil(T / N)
TEST(ShardsTest, PartitionCoversEveryFrameOnceAndIsBalanced) {
  std::mt19937 rng(5);
  for (int trial = 0; trial < 200; ++trial) {
    std::vector<int> frames(1 + rng() % 9);
    int64_t total = 0;
    for (int& f : frames) total += (f = static_cast<int>(rng() % 40));
    const int count = 1 + static_cast<int>(rng() % 15);
    std::vector<std::pair<int, int>> seen;  // (sequence, frame) in shard order
    int64_t most = 0;
    for (int i = 0; i < count; ++i) {
      int64_t n = 0;
      for (const ShardRange& r : ShardRanges(frames, {i, count})) {
        ASSERT_LT(r.first, r.end);
        ASSERT_LE(r.end, frames[r.sequence]);
        for (int f = r.first; f < r.end; ++f) seen.emplace_back(r.sequence, f);
        n += r.frames();
      }
      EXPECT_GE(n, total / count);
      EXPECT_LE(n, (total + count - 1) / count);
      most = std::max(most, n);
    }
    std::vector<std::pair<int, int>> want;
    for (size_t s = 0; s < frames.size(); ++s)
      for (int f = 0; f < frames[s]; ++f) want.emplace_back(static_cast<int>(s), f);
    EXPECT_EQ(seen, want);
    if (total > 0) {
      EXPECT_DOUBLE_EQ(ShardBalance(frames, count), double(most) * count / total);
    }
  }
  // more shards than frames: the extra shards are empty
  EXPECT_TRUE(ShardRanges({2}, {0, 3}).empty());
  EXPECT_EQ(ShardRanges({2}, {1, 3}).size(), 1u);
  // 10 + 5 frames in 4 shards: 3, 4, 4, 4 frames, the second shard across the boundary
  const std::vector<ShardRange> second = ShardRanges({10, 5}, {1, 4});
  ASSERT_EQ(second.size(), 1u);
  EXPECT_EQ(second[0], (ShardRange{0, 3, 7}));
  const std::vector<ShardRange> third = ShardRanges({10, 5}, {2, 4});
  ASSERT_EQ(third.size(), 2u);
  EXPECT_EQ(third[0], (ShardRange{0, 7, 10}));
  EXPECT_EQ(third[1], (ShardRange{1, 0, 1}));
}

// two sequences of five frames with every per-frame output: depth, labels, clouds, previews,
// occlusion masks and amodal labels under a controlled occluder, and the ITOP pair
std::string RunYaml(int seed) {
  return R"(schema_version: 1
name: shard-test
seed: )" +
         std::to_string(seed) +
         R"(
frames: 5
bodies:
  - {name: male, file: bodies/quaternius-human-male.glb}
clips:
  - {file: mocap/cmu-3dsmax/131_01.bvh, action: walk}
  - {file: mocap/cmu-iclone/002_04.bvh, action: jump}
sensors:
  - name: cam
    preset: sr4000
    follow: true
    pose: {position: [0.0, -3.0, 1.0], look_at: [0.0, 0.0, 0.95]}
noise:
  enabled: true
occlusion:
  target: [0.1, 0.5]
  parts: [legs]
  kinds: [box, wall]
outputs: {cloud_pcd: true, previews: true}
)";
}

class ShardMergeTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("posecast_shards_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  std::unique_ptr<Simulation> Make(int seed = 11) {
    auto scenario = ParseScenario(RunYaml(seed), "shard-test.yaml");
    EXPECT_TRUE(scenario.ok()) << scenario.status().ToString();
    if (!scenario.ok()) return nullptr;
    auto sim = Simulation::Create(*scenario);
    EXPECT_TRUE(sim.ok()) << sim.status().ToString();
    return sim.ok() ? std::move(sim).value() : nullptr;
  }

  // generates into dir_/name, the whole run or one shard
  void Run(Simulation& sim, const std::string& name, std::optional<Shard> shard = {}) {
    GenerateOptions o;
    o.out_dir = (dir_ / name).string();
    o.fsync = false;
    o.preview_every = 2;
    o.shard = shard;
    auto r = Generate(sim, o);
    ASSERT_TRUE(r.ok()) << r.status().ToString();
  }

  // relative path -> bytes of every file under `root`
  static std::map<std::string, std::string> Files(const fs::path& root) {
    std::map<std::string, std::string> files;
    for (const auto& e : fs::recursive_directory_iterator(root)) {
      if (!e.is_regular_file()) continue;
      std::ifstream in(e.path(), std::ios::binary);
      std::stringstream ss;
      ss << in.rdbuf();
      files[fs::relative(e.path(), root).string()] = ss.str();
    }
    return files;
  }

  std::vector<std::string> Parts(const std::string& stem, int count) const {
    std::vector<std::string> parts;
    for (int i = 0; i < count; ++i) parts.push_back((dir_ / (stem + std::to_string(i))).string());
    return parts;
  }

  fs::path dir_;
};

TEST_F(ShardMergeTest, MergedFolderIsTheSingleRunByteForByte) {
  auto sim = Make();
  ASSERT_TRUE(sim);
  Run(*sim, "single");
  const auto single = Files(dir_ / "single");
  // every kind of file is there to compare
  for (const char* f :
       {"male_131_01_cam/depth/000004.png", "male_131_01_cam/cloud/000004.pcd",
        "male_131_01_cam/occlusion/000004.png", "male_131_01_cam/amodal_labels/000004.png",
        "male_002_04_cam/previews/000004.png", "male_002_04_cam/joints.csv",
        "male_002_04_cam/meta.json", "male_002_04_cam/camera.json", "male_002_04_cam/frames.jsonl",
        "male_002_04_cam/progress.json", "itop/shard-test_depth_map.h5",
        "itop/shard-test_labels.h5", "occlusion_summary.json"})
    EXPECT_TRUE(single.count(f)) << f;
  // 1, 2, 4 and 7 shards; with 7, a sequence is split in three and one shard spans both
  for (int count : {1, 2, 4, 7}) {
    SCOPED_TRACE(count);
    const std::string stem = "part" + std::to_string(count) + "_";
    // the shards in reverse order, as a cluster may finish them
    for (int i = count - 1; i >= 0; --i) Run(*sim, stem + std::to_string(i), Shard{i, count});
    const fs::path out = dir_ / ("merged" + std::to_string(count));
    auto report = MergeShards(Parts(stem, count), out.string(), {false});
    ASSERT_TRUE(report.ok()) << report.status().ToString();
    EXPECT_EQ(report->shards, count);
    EXPECT_EQ(report->sequences, 2);
    EXPECT_EQ(report->frames, 10);
    EXPECT_EQ(report->itop_pairs, 1);
    const auto merged = Files(out);
    ASSERT_EQ(merged.size(), single.size());
    for (const auto& [name, bytes] : single) {
      auto it = merged.find(name);
      ASSERT_NE(it, merged.end()) << name;
      EXPECT_TRUE(it->second == bytes) << name << " differs";
    }
    EXPECT_FALSE(fs::exists(dir_ / ("merged" + std::to_string(count) + ".merging")));
  }
}

TEST_F(ShardMergeTest, MissingDuplicateForeignAndIncompletePartsAreNamedAndWriteNothing) {
  auto sim = Make();
  ASSERT_TRUE(sim);
  for (int i = 0; i < 4; ++i) Run(*sim, "p" + std::to_string(i), Shard{i, 4});
  const std::vector<std::string> parts = Parts("p", 4);
  const std::string out = (dir_ / "out").string();
  auto expect_error = [&](const std::vector<std::string>& given, const std::string& words) {
    auto r = MergeShards(given, out, {false});
    ASSERT_FALSE(r.ok()) << words;
    EXPECT_NE(r.status().message().find(words), std::string::npos) << r.status().ToString();
    EXPECT_FALSE(fs::exists(out)) << "a failed merge left " << out;
    EXPECT_FALSE(fs::exists(out + ".merging"));
  };
  expect_error({parts[0], parts[1], parts[3]}, "missing: 2/4");
  expect_error({parts[0], parts[1], parts[2], parts[3], parts[1]}, "shard 1/4 is given twice");
  expect_error({}, "no part folders");
  // another run: another seed
  auto other = Make(12);
  ASSERT_TRUE(other);
  Run(*other, "q2", Shard{2, 4});
  expect_error({parts[0], parts[1], (dir_ / "q2").string(), parts[3]}, "another run");
  // a shard that did not finish has no manifest
  fs::remove(dir_ / "p2" / kShardManifestFile);
  expect_error(parts, (dir_ / "p2" / kShardManifestFile).string() + ": missing");
  // it is rerun alone, and resumes: its frames are all on disk
  Run(*sim, "p2", Shard{2, 4});
  // a manifest whose ranges are not the shard's is refused
  {
    std::ifstream in(dir_ / "p3" / kShardManifestFile);
    std::stringstream ss;
    ss << in.rdbuf();
    std::string text = ss.str();
    const size_t at = text.find("\"end\": ");
    ASSERT_NE(at, std::string::npos);
    text.replace(at, 8, "\"end\": 1");
    fs::copy(dir_ / "p3", dir_ / "p3x", fs::copy_options::recursive);
    std::ofstream(dir_ / "p3x" / kShardManifestFile) << text;
    expect_error({parts[0], parts[1], parts[2], (dir_ / "p3x").string()}, "'ranges'");
  }
  // a frame file missing from a part is named
  fs::remove(dir_ / "p1" / "male_131_01_cam" / "depth" / "000002.png");
  expect_error(parts, "000002.png");
  // an output folder that is not empty is refused before any work
  fs::create_directories(out);
  std::ofstream(fs::path(out) / "keep.txt") << "mine";
  auto r = MergeShards(parts, out, {false});
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("not an empty folder"), std::string::npos);
  EXPECT_TRUE(fs::exists(fs::path(out) / "keep.txt"));
}

TEST_F(ShardMergeTest, AShardFolderIsResumedOnlyByTheSameShard) {
  auto sim = Make();
  ASSERT_TRUE(sim);
  Run(*sim, "p", Shard{1, 3});
  GenerateOptions o;
  o.out_dir = (dir_ / "p").string();
  o.fsync = false;
  o.shard = Shard{2, 3};
  auto r = Generate(*sim, o);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("holds shard 1/3"), std::string::npos)
      << r.status().ToString();
  // with --force the folder becomes shard 2/3
  o.force = true;
  r = Generate(*sim, o);
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  std::ifstream in(dir_ / "p" / kShardManifestFile);
  std::stringstream ss;
  ss << in.rdbuf();
  EXPECT_NE(ss.str().find("\"shard\": 2"), std::string::npos);
}

}  // namespace
}  // namespace posecast
