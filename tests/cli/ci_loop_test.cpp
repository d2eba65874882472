// The CI user's loop through the command line: generate a synthetic sequence, train a model,
// estimate every frame with `estimate --sequence`, and gate on `score --max-zeta1`; frames
// without a person are marked, counted and gated on, and a single frame of nothing exits 3.
#include <gtest/gtest.h>

#include <unistd.h>

#include <sys/wait.h>
#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "posecast/renderer/png_io.h"
#include "posecast/testing/cli_files.h"

namespace {

namespace fs = std::filesystem;
using posecast::testing::ReadAll;

// runs `args` through the CLI; the exit code, with the output in *out
int Posecast(const std::string& args, const fs::path& log, std::string* out = nullptr) {
  return posecast::testing::RunLogged(std::string(POSECAST_CLI) + " " + args, log, out);
}

TEST(CiLoopTest, GenerateEstimateScoreGatesOnTheSequence) {
  const fs::path dir =
      fs::temp_directory_path() / ("posecast_ciloop_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string yaml = R"(schema_version: 1
name: ci-loop
seed: 5
frames: 8
bodies:
  - {name: male, file: bodies/quaternius-human-male.glb}
clips:
  - {file: mocap/cmu-3dsmax/131_01.bvh, action: walk}
  - {file: mocap/cmu-3dsmax/131_02.bvh, action: walk}
sensors:
  - name: cam
    preset: sr4000
    follow: true
    pose: {position: [0.0, -3.0, 1.0], look_at: [0.0, 0.0, 0.95]}
noise: {enabled: true}
outputs: {itop_h5: false}
)";
  { std::ofstream(dir / "s.yaml") << yaml; }
  const std::string plugin = " --plugin " + std::string(POSECAST_PLUGIN_FILE);
  const fs::path data = dir / "data", model = dir / "m.pcmodel", pred = dir / "pred.csv";
  std::string out;
  ASSERT_EQ(Posecast("generate " + (dir / "s.yaml").string() + " --out " + data.string() + plugin,
                     dir / "gen.log", &out),
            0)
      << out;
  ASSERT_EQ(Posecast("train " + data.string() + " --model VISH:knn --out " + model.string(),
                     dir / "train.log", &out),
            0)
      << out;
  // every frame of both sequences, the model loaded once
  ASSERT_EQ(Posecast("estimate --model " + model.string() + " --sequence " + data.string() +
                         " --out " + pred.string(),
                     dir / "est.log", &out),
            0)
      << out;
  EXPECT_NE(out.find("estimated 16 frames of 2 sequences"), std::string::npos) << out;
  EXPECT_NE(out.find("16 with a pose, 0 without a person"), std::string::npos) << out;
  const std::string csv = ReadAll(pred);
  EXPECT_EQ(csv.rfind("sequence,frame,joint,world_x,world_y,world_z,status\n", 0), 0u);
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 1 + 16 * 15);
  // the model was trained on these frames: a tight gate passes, an impossible one fails
  EXPECT_EQ(Posecast("score --truth " + data.string() + " --predictions " + pred.string() +
                         " --max-zeta1 0.05",
                     dir / "score.log", &out),
            0)
      << out;
  EXPECT_NE(out.find("frames scored: 16"), std::string::npos) << out;
  EXPECT_EQ(Posecast("score --truth " + data.string() + " --predictions " + pred.string() +
                         " --max-zeta1 0.0000001",
                     dir / "score2.log", &out),
            1)
      << out;

  // a frame of nothing: marked in the CSV, counted by score, and gated on
  const fs::path seq = data / "male_131_01_cam";
  posecast::Gray16Image zeros;
  zeros.width = 176;
  zeros.height = 144;
  zeros.pixels.assign(zeros.pixel_count(), 0);
  ASSERT_TRUE(posecast::WritePngGray16((seq / "depth" / "000003.png").string(), zeros).ok());
  ASSERT_EQ(Posecast("estimate --model " + model.string() + " --sequence " + data.string() +
                         " --out " + pred.string(),
                     dir / "est2.log", &out),
            0)
      << out;
  EXPECT_NE(out.find("15 with a pose, 1 without a person"), std::string::npos) << out;
  EXPECT_NE(ReadAll(pred).find("male_131_01_cam,3,head,,,,no_person\n"), std::string::npos);
  EXPECT_EQ(Posecast("score --truth " + data.string() + " --predictions " + pred.string(),
                     dir / "score3.log", &out),
            0)
      << out;
  EXPECT_NE(out.find("frames not estimated: 1"), std::string::npos) << out;
  EXPECT_EQ(Posecast("score --truth " + data.string() + " --predictions " + pred.string() +
                         " --max-unestimated 0",
                     dir / "score4.log", &out),
            1)
      << out;
  EXPECT_NE(out.find("1 of 16 frames"), std::string::npos) << out;
  // one frame on its own: "no person found", exit code 3
  EXPECT_EQ(Posecast("estimate --model " + model.string() + " --depth " +
                         (seq / "depth" / "000003.png").string() + " --camera " +
                         (seq / "camera.json").string(),
                     dir / "est3.log", &out),
            3)
      << out;
  EXPECT_NE(out.find("no person found"), std::string::npos) << out;
  // a status score does not know, and a frame both estimated and not, are named with the line
  {
    std::string text = ReadAll(pred);
    const size_t at = text.find(",no_person\n");
    std::string unknown = text;
    unknown.replace(at, 11, ",maybe\n");
    std::ofstream(dir / "unknown.csv") << unknown;
    EXPECT_EQ(Posecast("score --truth " + data.string() + " --predictions " +
                           (dir / "unknown.csv").string(),
                       dir / "score5.log", &out),
              1);
    EXPECT_NE(out.find("expected ok, no_person or error, got 'maybe'"), std::string::npos) << out;
    std::string mixed = text;
    mixed += "male_131_01_cam,3,head,0,0,1,ok\n";
    std::ofstream(dir / "mixed.csv") << mixed;
    EXPECT_EQ(Posecast("score --truth " + data.string() + " --predictions " +
                           (dir / "mixed.csv").string(),
                       dir / "score6.log", &out),
              1);
    EXPECT_NE(out.find("marked not estimated on an earlier row"), std::string::npos) << out;
  }
  // bad combinations are named
  EXPECT_EQ(Posecast("estimate --model " + model.string() + " --sequence " + data.string(),
                     dir / "est4.log", &out),
            1);
  EXPECT_NE(out.find("--sequence needs --out"), std::string::npos) << out;
  fs::remove_all(dir);
}

}  // namespace
