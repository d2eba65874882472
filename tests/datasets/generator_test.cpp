#include "posecast/datasets/generator.h"

#include <unistd.h>

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "posecast/datasets/dataset.h"
#include "posecast/datasets/itop_reader.h"

namespace posecast {
namespace {

namespace fs = std::filesystem;

// a walk on the male body seen by an SR4000 3 m away; `extra` is appended to the YAML
std::string WalkYaml(const std::string& extra, bool noise = true) {
  return std::string(R"(schema_version: 1
name: test-walk
seed: 7
frames: 6
bodies:
  - {name: male, file: bodies/quaternius-human-male.glb}
clips:
  - {file: mocap/cmu-3dsmax/131_01.bvh, action: walk}
sensors:
  - name: cam
    preset: sr4000
    follow: true
    pose: {position: [0.0, -3.0, 1.0], look_at: [0.0, 0.0, 0.95]}
noise:
  enabled: )") +
         (noise ? "true" : "false") + "\n" + extra;
}

std::unique_ptr<Simulation> Make(const std::string& yaml, std::optional<uint64_t> seed = {}) {
  auto scenario = ParseScenario(yaml, "test.yaml");
  EXPECT_TRUE(scenario.ok()) << scenario.status().ToString();
  if (!scenario.ok()) return nullptr;
  SimulationOptions o;
  o.seed = seed;
  auto sim = Simulation::Create(*scenario, o);
  EXPECT_TRUE(sim.ok()) << sim.status().ToString();
  return sim.ok() ? std::move(sim).value() : nullptr;
}

std::string ReadAll(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

TEST(GeneratorTest, WritesDatasetsResumesAndRepeatsBytes) {
  const fs::path dir = fs::temp_directory_path() / ("posecast_gen_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  auto sim = Make(WalkYaml(R"(outputs: {previews: true}
)"));
  ASSERT_TRUE(sim);
  GenerateOptions o;
  o.out_dir = (dir / "a").string();
  o.frames = 4;
  o.preview_every = 2;
  auto r = Generate(*sim, o);
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  EXPECT_EQ(r->frames_written, 4);
  EXPECT_EQ(r->previews, 2);
  const fs::path seq = dir / "a" / "male_131_01_cam";
  for (const char* f : {"depth/000000.png", "depth/000003.png", "labels/000003.png", "joints.csv",
                        "camera.json", "meta.json", "previews/000002.png"})
    EXPECT_TRUE(fs::exists(seq / f)) << f;
  EXPECT_TRUE(fs::exists(dir / "a" / "itop" / "test-walk_depth_map.h5"));
  EXPECT_TRUE(fs::exists(dir / "a" / "itop" / "test-walk_labels.h5"));
  for (const auto& e : fs::recursive_directory_iterator(dir))
    EXPECT_EQ(e.path().string().find(".tmp-"), std::string::npos) << e.path();

  // a second run into the same folder finds everything done and changes no byte
  const std::string depth3 = ReadAll(seq / "depth/000003.png");
  auto again = Generate(*sim, o);
  ASSERT_TRUE(again.ok()) << again.status().ToString();
  EXPECT_EQ(again->frames_written, 0);
  EXPECT_EQ(again->frames_resumed, 4);
  EXPECT_EQ(ReadAll(seq / "depth/000003.png"), depth3);

  // a fresh simulation with the same seed writes the same bytes elsewhere; another seed differs
  auto same = Make(WalkYaml(R"(outputs: {previews: true}
)"));
  o.out_dir = (dir / "b").string();
  ASSERT_TRUE(Generate(*same, o).ok());
  EXPECT_EQ(ReadAll(dir / "b" / "male_131_01_cam" / "depth/000003.png"), depth3);
  // the ITOP pair too, byte for byte (no creation times in the HDF5 object headers)
  EXPECT_EQ(ReadAll(dir / "b" / "itop" / "test-walk_depth_map.h5"),
            ReadAll(dir / "a" / "itop" / "test-walk_depth_map.h5"));
  EXPECT_EQ(ReadAll(dir / "b" / "itop" / "test-walk_labels.h5"),
            ReadAll(dir / "a" / "itop" / "test-walk_labels.h5"));
  auto other = Make(WalkYaml(R"(outputs: {previews: true}
)"),
                    uint64_t{99});
  o.out_dir = (dir / "c").string();
  ASSERT_TRUE(Generate(*other, o).ok());
  EXPECT_NE(ReadAll(dir / "c" / "male_131_01_cam" / "depth/000003.png"), depth3);

  // the ITOP pair holds the frames of the sequence folder, in ITOP's layout
  auto pair = ReadItopPair((dir / "a" / "itop" / "test-walk_depth_map.h5").string(),
                           (dir / "a" / "itop" / "test-walk_labels.h5").string());
  ASSERT_TRUE(pair.ok()) << pair.status().ToString();
  EXPECT_EQ(pair->frames, 4);
  EXPECT_EQ(pair->width, 176);
  EXPECT_EQ(pair->height, 144);
  auto dataset = Dataset::Open((dir / "a").string());
  ASSERT_TRUE(dataset.ok()) << dataset.status().ToString();
  auto frame3 = dataset->ReadFrame(0, 3);
  ASSERT_TRUE(frame3.ok()) << frame3.status().ToString();
  const size_t n = 176 * 144;
  for (size_t i = 0; i < n; ++i)  // the PNG holds millimetres, the HDF5 metres
    ASSERT_NEAR(pair->depth_m[3 * n + i], frame3->depth_m[i], 0.0005 + 1e-6) << i;
  const auto& camera3 = dataset->sequences()[0].camera[3];
  for (int j = 0; j < kJointCount; ++j) {
    // ITOP's y points up, posecast's camera y down; ITOP's joint 8 is the torso, halfway
    // between joints.csv's neck and hip centre
    const Eigen::Vector3d c =
        j == 8 ? Eigen::Vector3d(0.5 * (camera3[1] + camera3[8])) : camera3[j];
    for (int k = 0; k < 3; ++k)
      EXPECT_NEAR(pair->real_world_coordinates[(3 * 15 + j) * 3 + k], k == 1 ? -c.y() : c[k], 2e-6)
          << j << " " << k;
  }
  // the torso is not the hip centre: at least 20 cm above it
  EXPECT_GT((camera3[1] - camera3[8]).norm(), 0.4);
  EXPECT_EQ(pair->joint_8, "torso: midpoint of neck and hip_centre");
  // the person of the ids is the sequence's body (index 0), the frame that person's
  EXPECT_EQ(pair->ids, (std::vector<std::string>{"00_00000", "00_00001", "00_00002", "00_00003"}));
  // the sensor's camera is recorded: SR4000, 176 x 144, not ITOP's
  ASSERT_TRUE(pair->camera.has_value());
  EXPECT_EQ(pair->camera->sensor, "sr4000");
  EXPECT_EQ(pair->camera->resampled_from, "");
  EXPECT_EQ(pair->camera->intrinsics.width, 176);
  EXPECT_EQ(pair->camera->intrinsics.height, 144);
  EXPECT_DOUBLE_EQ(pair->camera->intrinsics.fx, (*same).preset(0).intrinsics.fx);
  EXPECT_DOUBLE_EQ(pair->camera->intrinsics.cy, (*same).preset(0).intrinsics.cy);
  fs::remove_all(dir);
}

// every file under `root`, relative path -> bytes
std::map<std::string, std::string> Tree(const fs::path& root) {
  std::map<std::string, std::string> files;
  for (const auto& e : fs::recursive_directory_iterator(root))
    if (e.is_regular_file()) files[fs::relative(e.path(), root).string()] = ReadAll(e.path());
  return files;
}

// `yaml` with a second clip, so the writer crosses a sequence boundary
std::string TwoClips(std::string yaml) {
  const std::string clip = "  - {file: mocap/cmu-3dsmax/131_01.bvh, action: walk}\n";
  yaml.replace(yaml.find(clip), clip.size(),
               clip + "  - {file: mocap/cmu-3dsmax/131_03.bvh, action: hop}\n");
  return yaml;
}

// Two bodies seen by an SR4000 and resampled into ITOP's camera: one 320 x 240 pair whose ids
// carry each body's person number, whose attributes name the SR4000, and whose depths are the
// sequence folder's, moved to ITOP's pixels.
TEST(GeneratorTest, ItopPairResampledAndNumberedByBody) {
  const fs::path dir =
      fs::temp_directory_path() / ("posecast_gen_rs_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  std::string yaml = WalkYaml("outputs: {itop_resample: true, depth_png: true}\n", false);
  yaml.replace(yaml.find("frames: 6"), 9, "frames: 2");
  yaml.replace(yaml.find("bodies:\n"), 8,
               "bodies:\n  - {name: female, file: bodies/quaternius-human-female.glb}\n");
  auto sim = Make(yaml);
  ASSERT_NE(sim, nullptr);
  ASSERT_EQ(sim->sequences().size(), 2u);
  GenerateOptions o;
  o.out_dir = dir.string();
  o.fsync = false;
  ASSERT_TRUE(Generate(*sim, o).ok());
  auto pair = ReadItopPair((dir / "itop" / "test-walk_depth_map.h5").string(),
                           (dir / "itop" / "test-walk_labels.h5").string());
  ASSERT_TRUE(pair.ok()) << pair.status().ToString();
  EXPECT_EQ(pair->width, 320);
  EXPECT_EQ(pair->height, 240);
  // bodies in scenario order: female = person 00, male = person 01
  EXPECT_EQ(sim->sequences()[0].body, 0);
  EXPECT_EQ(pair->ids, (std::vector<std::string>{"00_00000", "00_00001", "01_00000", "01_00001"}));
  ASSERT_TRUE(pair->camera.has_value());
  EXPECT_EQ(pair->camera->sensor, "sr4000");
  EXPECT_EQ(pair->camera->resampled_from, "sr4000");
  EXPECT_EQ(pair->camera->intrinsics.fx, 285.71);
  // frame 1 of the second sequence: every ITOP reading is the PNG's reading at the SR4000 pixel
  // its ray meets (millimetres in the PNG)
  auto dataset = Dataset::Open(dir.string());
  ASSERT_TRUE(dataset.ok()) << dataset.status().ToString();
  auto frame = dataset->ReadFrame(1, 1);
  ASSERT_TRUE(frame.ok()) << frame.status().ToString();
  const CameraIntrinsics from = sim->preset(1).intrinsics, to = ItopIntrinsics();
  const size_t n = 320 * 240;
  int readings = 0;
  for (int v = 0; v < 240; ++v)
    for (int u = 0; u < 320; ++u) {
      const float d = pair->depth_m[3 * n + static_cast<size_t>(v) * 320 + u];
      const Eigen::Vector2d p = from.Project(to.Unproject(u, v));
      const int c = static_cast<int>(std::floor(p.x() + 0.5));
      const int r = static_cast<int>(std::floor(p.y() + 0.5));
      if (c < 0 || c >= from.width || r < 0 || r >= from.height) {
        ASSERT_EQ(d, 0.0f) << u << " " << v;
        continue;
      }
      ASSERT_NEAR(d, frame->depth_m[static_cast<size_t>(r) * from.width + c], 0.0005 + 1e-6)
          << u << " " << v;
      readings += d > 0;
    }
  EXPECT_GT(readings, 1000);
  fs::remove_all(dir);
}

TEST(GeneratorTest, WriterThreadWritesTheSerialBytes) {
  const fs::path dir = fs::temp_directory_path() / ("posecast_pipe_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  std::map<std::string, std::string> trees[2];
  for (int threads : {0, 1}) {
    // every output on
    auto sim = Make(TwoClips(WalkYaml(R"(outputs: {previews: true, cloud_pcd: true}
)")));
    ASSERT_TRUE(sim);
    GenerateOptions o;
    o.out_dir = (dir / std::to_string(threads)).string();
    o.frames = 5;
    o.preview_every = 2;
    o.writer_threads = threads;
    o.queue_frames = 2;
    std::vector<int64_t> progress;
    o.progress = [&](int64_t done, int64_t total) {
      progress.push_back(done);
      EXPECT_EQ(total, 10);
    };
    auto r = Generate(*sim, o);
    ASSERT_TRUE(r.ok()) << r.status().ToString();
    EXPECT_EQ(r->sequences, 2);
    EXPECT_EQ(r->frames_written, 10);
    EXPECT_EQ(r->previews, 6);
    EXPECT_EQ(progress, (std::vector<int64_t>{1, 2, 3, 4, 5, 6, 7, 8, 9, 10}));
    EXPECT_GT(r->times.render_s, 0);
    EXPECT_GT(r->times.write_s, 0);
    trees[threads] = Tree(o.out_dir);
  }
  // the same files with the same bytes: images, clouds, previews, records, journal, ITOP pair
  ASSERT_EQ(trees[0].size(), trees[1].size());
  EXPECT_TRUE(trees[0].count("male_131_03_cam/cloud/000004.pcd"));
  EXPECT_TRUE(trees[0].count("male_131_01_cam/previews/000004.png"));
  EXPECT_TRUE(trees[0].count("itop/test-walk_labels.h5"));
  for (const auto& [name, bytes] : trees[0]) {
    ASSERT_TRUE(trees[1].count(name)) << name;
    EXPECT_EQ(bytes, trees[1][name]) << name;
  }
  fs::remove_all(dir);
}

// a frame source that fails at one frame, as a renderer error would
class FailingSource final : public FrameSource {
 public:
  FailingSource(Simulation& sim, int fail_at) : inner_(sim), fail_at_(fail_at) {}
  const Scenario& scenario() const override { return inner_.scenario(); }
  uint64_t seed() const override { return inner_.seed(); }
  const std::vector<SequenceSpec>& sequences() const override { return inner_.sequences(); }
  const SensorPreset& preset(int s) const override { return inner_.preset(s); }
  StatusOr<SimulatedFrame> Render(int s, int f) override {
    if (f == fail_at_) return InternalError("render failed at frame " + std::to_string(f));
    return inner_.Render(s, f);
  }

 private:
  SimulationFrameSource inner_;
  int fail_at_;
};

// what a failed run must leave: frames before the failure complete and resumable, nothing
// half-written, no ITOP pair, the sequence not finished
void ExpectStoppedAfter(const fs::path& out, int frames_done) {
  const fs::path seq = out / "male_131_01_cam";
  for (const auto& e : fs::recursive_directory_iterator(out))
    EXPECT_EQ(e.path().string().find(".tmp-"), std::string::npos) << e.path();
  EXPECT_TRUE(fs::is_empty(out / "itop"));
  EXPECT_FALSE(fs::exists(seq / "joints.csv"));
  EXPECT_FALSE(fs::exists(seq / "meta.json"));
  const std::string progress = ReadAll(seq / "progress.json");
  EXPECT_NE(progress.find("\"frames_done\": " + std::to_string(frames_done)), std::string::npos)
      << progress;
  EXPECT_NE(progress.find("\"finished\": false"), std::string::npos) << progress;
  for (int f = 0; f < 6; ++f) {
    char name[32];
    std::snprintf(name, sizeof name, "depth/%06d.png", f);
    EXPECT_EQ(fs::is_regular_file(seq / name), f < frames_done) << name;
  }
}

TEST(GeneratorTest, WriterErrorNamesTheFileAndStopsTheRun) {
  const fs::path dir = fs::temp_directory_path() / ("posecast_werr_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  for (int threads : {0, 1}) {
    auto sim = Make(WalkYaml(""));
    ASSERT_TRUE(sim);
    const fs::path out = dir / std::to_string(threads);
    // a folder where frame 2's depth image goes: renaming the finished PNG onto it fails
    // (a permission bit would not stop a test run as root)
    fs::create_directories(out / "male_131_01_cam" / "depth" / "000002.png" / "x");
    GenerateOptions o;
    o.out_dir = out.string();
    o.writer_threads = threads;
    o.queue_frames = 3;
    auto r = Generate(*sim, o);
    ASSERT_FALSE(r.ok());
    EXPECT_NE(r.status().message().find("male_131_01_cam/depth/000002.png"), std::string::npos)
        << r.status().ToString();
    fs::remove_all(out / "male_131_01_cam" / "depth" / "000002.png");
    ExpectStoppedAfter(out, 2);
    // the next run resumes after the frames that were complete and finishes the sequence
    auto again = Generate(*sim, o);
    ASSERT_TRUE(again.ok()) << again.status().ToString();
    EXPECT_EQ(again->frames_resumed, 2);
    EXPECT_EQ(again->frames_written, 4);
  }
  fs::remove_all(dir);
}

TEST(GeneratorTest, FinishErrorNamesTheFileAndLeavesNoItopPair) {
  const fs::path dir = fs::temp_directory_path() / ("posecast_ferr_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  for (int threads : {0, 1}) {
    auto sim = Make(TwoClips(WalkYaml("")));
    ASSERT_TRUE(sim);
    const fs::path out = dir / std::to_string(threads);
    // the first sequence's joints.csv cannot be renamed into place: its finish fails, which
    // with a writer thread happens beside the writing of the second sequence
    fs::create_directories(out / "male_131_01_cam" / "joints.csv" / "x");
    GenerateOptions o;
    o.out_dir = out.string();
    o.frames = 3;
    o.writer_threads = threads;
    auto r = Generate(*sim, o);
    ASSERT_FALSE(r.ok());
    EXPECT_NE(r.status().message().find("male_131_01_cam/joints.csv"), std::string::npos)
        << r.status().ToString();
    for (const auto& e : fs::recursive_directory_iterator(out))
      EXPECT_EQ(e.path().string().find(".tmp-"), std::string::npos) << e.path();
    EXPECT_TRUE(fs::is_empty(out / "itop"));
    const std::string progress = ReadAll(out / "male_131_01_cam" / "progress.json");
    EXPECT_NE(progress.find("\"finished\": false"), std::string::npos) << progress;
  }
  fs::remove_all(dir);
}

TEST(GeneratorTest, RenderErrorWritesTheFramesBeforeItAndNoMore) {
  const fs::path dir = fs::temp_directory_path() / ("posecast_rerr_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  for (int threads : {0, 1}) {
    auto sim = Make(WalkYaml(""));
    ASSERT_TRUE(sim);
    FailingSource source(*sim, 3);
    GenerateOptions o;
    o.out_dir = (dir / std::to_string(threads)).string();
    o.writer_threads = threads;
    auto r = Generate(source, o);
    ASSERT_FALSE(r.ok());
    EXPECT_NE(r.status().message().find("render failed at frame 3"), std::string::npos)
        << r.status().ToString();
    ExpectStoppedAfter(dir / std::to_string(threads), 3);
  }
  fs::remove_all(dir);
}

TEST(GeneratorTest, RefusesBadWriterOptions) {
  auto sim = Make(WalkYaml(""));
  ASSERT_TRUE(sim);
  GenerateOptions o;
  o.out_dir = (fs::temp_directory_path() / "posecast_badopt_unused").string();
  o.writer_threads = 2;
  auto r = Generate(*sim, o);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("'writer_threads' must be 0 (serial) or 1, got 2"),
            std::string::npos);
  o.writer_threads = 1;
  o.png.level = 10;
  r = Generate(*sim, o);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("'level' must be in [0, 9], got 10"), std::string::npos);
  EXPECT_FALSE(fs::exists(o.out_dir));
}

}  // namespace
}  // namespace posecast
