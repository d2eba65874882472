// Nothing lost, nothing left over, same bytes: two runs of a seed write the same bytes in every
// file, a killed run resumes into the uninterrupted run's files and leaves no temporary behind,
// and an output that cannot be written fails before any work.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <thread>
#include "posecast/testing/cli_files.h"

namespace posecast {
namespace {

namespace fs = std::filesystem;
using posecast::testing::Files;
using posecast::testing::ReadAll;

// the same files with the same bytes; names the first difference
void ExpectSameFiles(const fs::path& a, const fs::path& b) {
  const auto fa = Files(a), fb = Files(b);
  ASSERT_FALSE(fa.empty());
  for (const auto& [name, bytes] : fa) {
    auto it = fb.find(name);
    ASSERT_NE(it, fb.end()) << name << " is missing from " << b;
    EXPECT_TRUE(it->second == bytes) << name << " differs between " << a << " and " << b;
  }
  EXPECT_EQ(fa.size(), fb.size());
}

int TempFilesUnder(const fs::path& root) {
  int n = 0;
  for (const auto& e : fs::recursive_directory_iterator(root))
    n += e.path().filename().string().find(".tmp-") != std::string::npos;
  return n;
}

class OutputsCliTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("posecast_outputs_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    Scenario(3);
  }
  void TearDown() override { fs::remove_all(dir_); }

  // the scenario s.yaml: one sequence of `frames` frames with an occluder
  void Scenario(int frames) {
    std::ofstream(dir_ / "s.yaml")
        << "schema_version: 1\nname: outputs\nseed: 5\nframes: " << frames << R"(
bodies:
  - {name: female, file: bodies/quaternius-human-female.glb}
clips:
  - {file: mocap/cmu-iclone/002_01.bvh, action: walk}
sensors:
  - name: cam
    preset: sr4000
    follow: true
    pose: {position: [1.0, -2.8, 1.1], look_at: [0.0, 0.0, 0.9]}
occluders:
  - {type: box, position: [0.3, -1.4, 0.4], size_m: [0.3, 0.6, 0.8]}
)";
  }
  // runs `posecast ARGS`, its output in *log; returns the exit code
  int Posecast(const std::string& args, std::string* log) {
    return testing::RunLogged(std::string(POSECAST_CLI) + " " + args, dir_ / "log.txt", log);
  }
  std::string Generate(const fs::path& out) {
    return "generate " + (dir_ / "s.yaml").string() + " --out " + out.string() +
           " --previews 2 --plugin " + POSECAST_PLUGIN_FILE;
  }
  fs::path dir_;
};

TEST_F(OutputsCliTest, TwoRunsOfASeedWriteTheSameBytesInEveryFile) {
  std::string log;
  ASSERT_EQ(Posecast(Generate(dir_ / "one"), &log), 0) << log;
  // a second later: no file may hold a time
  std::this_thread::sleep_for(std::chrono::milliseconds(1100));
  ASSERT_EQ(Posecast(Generate(dir_ / "two"), &log), 0) << log;
  const auto files = Files(dir_ / "one");
  // the ITOP pair, previews, the occlusion summary and figure are among them
  for (const char* f : {"itop/outputs_depth_map.h5", "itop/outputs_labels.h5",
                        "occlusion_summary.json", "occlusion_histogram.png",
                        "female_002_01_cam/previews/000000.png", "female_002_01_cam/meta.json"})
    EXPECT_EQ(files.count(f), 1u) << f;
  ExpectSameFiles(dir_ / "one", dir_ / "two");
  // model files: k-NN and an SVM (libsvm says nothing on stderr)
  for (const char* model : {"VISH:knn", "VFH:svm"}) {
    const std::string train = "train " + (dir_ / "s.yaml").string() + " --model " + model;
    ASSERT_EQ(Posecast(train + " --out " + (dir_ / "m1.bin").string(), &log), 0) << log;
    EXPECT_EQ(log.find("optimization"), std::string::npos) << log;
    std::this_thread::sleep_for(std::chrono::milliseconds(1100));
    ASSERT_EQ(Posecast(train + " --out " + (dir_ / "m2.bin").string(), &log), 0) << log;
    const std::string m1 = ReadAll(dir_ / "m1.bin");
    EXPECT_GT(m1.size(), 100u);
    EXPECT_TRUE(m1 == ReadAll(dir_ / "m2.bin")) << model;
  }
}

TEST_F(OutputsCliTest, EvaluateWritesTheSameBytesTwice) {
  // two clips of 6 frames: the 10 frames an experiment needs at least
  std::ofstream(dir_ / "two.yaml") << R"(schema_version: 1
name: two-walks
seed: 11
frames: 6
bodies:
  - {name: female, file: bodies/quaternius-human-female.glb}
clips:
  - {file: mocap/cmu-iclone/002_01.bvh, action: walk}
  - {file: mocap/cmu-3dsmax/131_01.bvh, action: walk2}
sensors:
  - name: cam
    preset: sr4000
    follow: true
    pose: {position: [1.0, -2.8, 1.1], look_at: [0.0, 0.0, 0.9]}
)";
  const std::string evaluate =
      "evaluate " + (dir_ / "two.yaml").string() + " --features VISH --no-cv --no-svm --out ";
  std::string log;
  ASSERT_EQ(Posecast(evaluate + (dir_ / "one").string(), &log), 0) << log;
  std::this_thread::sleep_for(std::chrono::milliseconds(1100));
  ASSERT_EQ(Posecast(evaluate + (dir_ / "two").string(), &log), 0) << log;
  // the feature cache, results.json and the figures
  const auto files = Files(dir_ / "one");
  EXPECT_EQ(files.count("results.json"), 1u);
  int features = 0;
  for (const auto& [name, bytes] : files) features += name.rfind("cache/", 0) == 0;
  EXPECT_GE(features, 1);
  ExpectSameFiles(dir_ / "one", dir_ / "two");
}

TEST_F(OutputsCliTest, AKilledRunResumesIntoTheSameBytesAndLeavesNoTemporary) {
  Scenario(60);
  const fs::path killed = dir_ / "killed";
  const pid_t child = ::fork();
  if (child == 0) {
    // the child: posecast generate, quiet
    const std::string yaml = (dir_ / "s.yaml").string(), out = killed.string();
    std::freopen("/dev/null", "w", stdout);
    std::freopen("/dev/null", "w", stderr);
    ::execl(POSECAST_CLI, POSECAST_CLI, "generate", yaml.c_str(), "--out", out.c_str(),
            "--previews", "2", "--plugin", POSECAST_PLUGIN_FILE, static_cast<char*>(nullptr));
    ::_exit(127);
  }
  ASSERT_GT(child, 0);
  // kill it once a few frames are written, in the middle of the sequence and the ITOP pair
  const fs::path progress = killed / "female_002_01_cam" / "progress.json";
  bool mid_run = false;
  for (int i = 0; i < 12000 && !mid_run; ++i) {
    const std::string p = ReadAll(progress);
    const size_t key = p.find("\"frames_done\": ");
    mid_run = key != std::string::npos && std::atoi(p.c_str() + key + 15) >= 4;
    if (!mid_run) std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  ::kill(child, SIGKILL);
  int status = 0;
  ::waitpid(child, &status, 0);
  ASSERT_TRUE(mid_run) << "the run never reached frame 4";
  ASSERT_TRUE(WIFSIGNALED(status)) << "the run ended before it was killed";
  // what the killed run was writing: at least the ITOP pair's temporaries
  EXPECT_GE(TempFilesUnder(killed), 2);
  std::string log;
  ASSERT_EQ(Posecast(Generate(killed), &log), 0) << log;
  EXPECT_EQ(TempFilesUnder(killed), 0);
  ASSERT_EQ(Posecast(Generate(dir_ / "whole"), &log), 0) << log;
  ExpectSameFiles(dir_ / "whole", killed);
}

TEST_F(OutputsCliTest, AnUnwritableOutputFailsBeforeAnyWork) {
  { std::ofstream(dir_ / "plain") << "a file, not a folder"; }
  const std::string under_file = (dir_ / "plain" / "out").string();
  const std::string yaml = (dir_ / "s.yaml").string();
  std::string log;
  // train: no frame is rendered when the model file cannot be written
  EXPECT_EQ(Posecast("train " + yaml + " --model VISH:knn --out /proc/posecast-model.bin", &log),
            1);
  EXPECT_NE(log.find("posecast train: --out: /proc/posecast-model.bin: cannot write in /proc"),
            std::string::npos)
      << log;
  EXPECT_EQ(log.find("rendered"), std::string::npos) << log;
  EXPECT_EQ(Posecast("train " + yaml + " --model VISH:knn --out " + under_file, &log), 1);
  EXPECT_NE(log.find("is not a folder"), std::string::npos) << log;
  EXPECT_EQ(Posecast("train " + yaml + " --model VISH:knn --out " + dir_.string(), &log), 1);
  EXPECT_NE(log.find("is a folder, not a file"), std::string::npos) << log;
  // the folder outputs
  for (const std::string& cmd :
       {Generate(under_file), "evaluate " + yaml + " --out " + under_file,
        "merge " + dir_.string() + " --out " + under_file,
        "viewpoint evaluate " + yaml + " --viewmodel none.bin --out " + under_file,
        "viewpoint train " + yaml + " --model none.bin --out " + under_file}) {
    EXPECT_EQ(Posecast(cmd, &log), 1) << cmd;
    EXPECT_NE(log.find(": --out: " + under_file), std::string::npos) << cmd << "\n" << log;
    EXPECT_NE(log.find("is not a folder"), std::string::npos) << cmd << "\n" << log;
  }
  EXPECT_FALSE(fs::exists(dir_ / "female_002_01_cam"));
}

TEST_F(OutputsCliTest, FoldersGivenAsFilesAreNamed) {
  std::string log;
  EXPECT_EQ(Posecast("mocap info " + dir_.string(), &log), 1);
  EXPECT_NE(log.find(dir_.string() + ": is a directory, not a BVH file"), std::string::npos) << log;
  EXPECT_EQ(log.find("9223372036854775807"), std::string::npos) << log;
  EXPECT_EQ(Posecast("generate " + dir_.string() + " --out " + (dir_ / "o").string(), &log), 1);
  EXPECT_NE(log.find(dir_.string() + ": is a directory, expected a regular scenario file"),
            std::string::npos)
      << log;
  EXPECT_EQ(log.find("null"), std::string::npos) << log;
}

}  // namespace
}  // namespace posecast
