#include "posecast/experiments/score.h"

#include <gtest/gtest.h>
#include <hdf5.h>

#include <filesystem>
#include <fstream>

namespace posecast {
namespace {

namespace fs = std::filesystem;

// camera = world shifted by (0, 0, 3) with y flipped: camera_y = -world_y
std::string JointsCsv(int frames, bool hole = false) {
  std::string s =
      "frame,time_s,joint,world_x,world_y,world_z,camera_x,camera_y,camera_z,u,v,visible\n";
  for (int f = 0; f < frames; ++f)
    for (int j = 0; j < kJointCount; ++j) {
      const double x = 0.1 * j, y = 0.05 * f, z = 1.0;
      char line[256];
      if (hole && f == 1 && j == 2) {
        std::snprintf(line, sizeof line, "%d,%.3f,%s,,,,,,,,,0\n", f, f * 0.04,
                      std::string(kJointNames[j]).c_str());
      } else {
        std::snprintf(line, sizeof line, "%d,%.3f,%s,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,10,20,1\n", f,
                      f * 0.04, std::string(kJointNames[j]).c_str(), x, y, z, x, -y, z + 3);
      }
      s += line;
    }
  return s;
}

// predictions off by `dx` metres along x; `columns` reorders the header
std::string PredCsv(int frames, double dx, const std::string& sequence = "", int skip_frame = -1,
                    int skip_joint = -1) {
  std::string s = sequence.empty() ? "joint,world_z,world_y,world_x,frame\n"
                                   : "sequence,joint,world_z,world_y,world_x,frame\n";
  for (int f = 0; f < frames; ++f)
    for (int j = 0; j < kJointCount; ++j) {
      if (f == skip_frame && (skip_joint < 0 || j == skip_joint)) continue;
      char line[256];
      std::snprintf(line, sizeof line, "%s%s,%.6f,%.6f,%.6f,%d\n",
                    sequence.empty() ? "" : (sequence + ",").c_str(),
                    std::string(kJointNames[j]).c_str(), 1.0, 0.05 * f, 0.1 * j + dx, f);
      s += line;
    }
  return s;
}

class ScoreTest : public ::testing::Test {
 protected:
  void SetUp() override {
    root_ = fs::temp_directory_path() /
            ("posecast_score_test_" +
             std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
    fs::remove_all(root_);
    fs::create_directories(root_);
  }
  void TearDown() override { fs::remove_all(root_); }
  std::string Write(const std::string& rel, const std::string& text) {
    const fs::path p = root_ / rel;
    fs::create_directories(p.parent_path());
    std::ofstream(p, std::ios::binary) << text;
    return p.string();
  }
  fs::path root_;
};

TEST_F(ScoreTest, CsvPredictionsInAnyColumnOrder) {
  Write("seq/joints.csv", JointsCsv(4));
  const std::string pred = Write("pred.csv", PredCsv(4, 0.05));
  auto r = ScorePredictions((root_ / "seq").string(), pred);
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  EXPECT_EQ(r->overall.frames, 4);
  EXPECT_NEAR(r->overall.zeta1_m, 0.05, 1e-6);
  EXPECT_NEAR(r->overall.zeta1_std_m, 0.0, 1e-6);
  EXPECT_EQ(r->overall.zeta2_at_20cm(), 1.0);
  EXPECT_EQ(r->overall.zeta2[5], 0.0);  // 0.05 < 0.05 fails (up to print rounding)
  EXPECT_EQ(r->overall.zeta2[6], 1.0);
}

TEST_F(ScoreTest, InvalidTruthJointsAreSkipped) {
  Write("seq/joints.csv", JointsCsv(3, /*hole=*/true));
  // the prediction may leave out the joint that has no ground truth
  auto r = ScorePredictions((root_ / "seq").string(), Write("p.csv", PredCsv(3, 0.1, "", 1, 2)));
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  EXPECT_EQ(r->overall.joints, 44);
  EXPECT_EQ(r->overall.joint_frames[2], 2);
}

TEST_F(ScoreTest, MissingFramesAndJointsAreNamed) {
  Write("seq/joints.csv", JointsCsv(4));
  auto frame = ScorePredictions((root_ / "seq").string(), Write("a.csv", PredCsv(4, 0, "", 2)));
  ASSERT_FALSE(frame.ok());
  EXPECT_NE(frame.status().message().find("missing predictions for 1 item(s): seq frame 2"),
            std::string::npos)
      << frame.status().message();
  auto joint = ScorePredictions((root_ / "seq").string(), Write("b.csv", PredCsv(4, 0, "", 3, 7)));
  ASSERT_FALSE(joint.ok());
  EXPECT_NE(joint.status().message().find("seq frame 3 joint 'left_wrist'"), std::string::npos)
      << joint.status().message();
  auto extra = ScorePredictions((root_ / "seq").string(), Write("c.csv", PredCsv(5, 0)));
  ASSERT_FALSE(extra.ok());
  EXPECT_NE(extra.status().message().find("frames the truth does not have: frame 4"),
            std::string::npos)
      << extra.status().message();
}

TEST_F(ScoreTest, MalformedCsvNamesLineAndColumn) {
  Write("seq/joints.csv", JointsCsv(2));
  std::string text = PredCsv(2, 0);
  text.replace(text.find("1.000000"), 8, "one");
  auto r = ScorePredictions((root_ / "seq").string(), Write("p.csv", text));
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("p.csv:2: column 'world_z': expected a number, got 'one'"),
            std::string::npos)
      << r.status().message();
  auto nojoint =
      ScorePredictions((root_ / "seq").string(), Write("q.csv", "frame,joint,world_x\n"));
  EXPECT_NE(nojoint.status().message().find("missing column 'world_y'"), std::string::npos);
  auto badjoint =
      LoadPredictions(Write("r.csv", "frame,joint,world_x,world_y,world_z\n0,nose,1,2,3\n"));
  EXPECT_NE(badjoint.status().message().find("r.csv:2: unknown joint 'nose'"), std::string::npos);
}

TEST_F(ScoreTest, FolderOfSequencesNeedsASequenceColumn) {
  Write("all/b_seq/joints.csv", JointsCsv(2));
  Write("all/a_seq/joints.csv", JointsCsv(3));
  auto truth = Dataset::Open((root_ / "all").string());
  ASSERT_TRUE(truth.ok());
  ASSERT_EQ(truth->sequences().size(), 2u);
  EXPECT_EQ(truth->sequences()[0].name, "a_seq");
  EXPECT_EQ(truth->frame_count(), 5u);
  EXPECT_FALSE(ScorePredictions((root_ / "all").string(), Write("p.csv", PredCsv(3, 0))).ok());
  std::string both = PredCsv(3, 0.02, "a_seq");
  const std::string b = PredCsv(2, 0.2, "b_seq");
  both += b.substr(b.find('\n') + 1);
  auto r = ScorePredictions((root_ / "all").string(), Write("both.csv", both));
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  ASSERT_EQ(r->sequences.size(), 2u);
  EXPECT_NEAR(r->sequences[0].zeta1_m, 0.02, 1e-6);
  EXPECT_NEAR(r->sequences[1].zeta1_m, 0.2, 1e-6);
  EXPECT_NEAR(r->overall.zeta1_m, (3 * 0.02 + 2 * 0.2) / 5, 1e-6);
  EXPECT_NEAR(r->overall.zeta2_at_20cm(), 3 / 5.0, 1e-12);
}

void WriteItop(const std::string& path, const std::vector<float>& values, hsize_t n) {
  const hid_t file = H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
  const hsize_t dims[3] = {n, 15, 3};
  const hid_t space = H5Screate_simple(3, dims, nullptr);
  const hid_t ds = H5Dcreate2(file, "real_world_coordinates", H5T_IEEE_F32LE, space, H5P_DEFAULT,
                              H5P_DEFAULT, H5P_DEFAULT);
  H5Dwrite(ds, H5T_NATIVE_FLOAT, H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data());
  H5Dclose(ds);
  H5Sclose(space);
  H5Fclose(file);
}

TEST_F(ScoreTest, ItopHdf5ComparesInTheCameraFrameWithYUp) {
  Write("seq/joints.csv", JointsCsv(3));
  // ITOP: x right, y up, z forward = camera (x, -y, z); truth camera = (0.1 j, -0.05 f, 4).
  // ITOP's joint 8 is the torso, halfway between the neck (x 0.1) and the hip centre (x 0.8)
  auto rows_with_joint8_x = [](double x8) {
    std::vector<float> v;
    for (int f = 0; f < 3; ++f)
      for (int j = 0; j < kJointCount; ++j) {
        v.push_back(static_cast<float>(j == 8 ? x8 : 0.1 * j));
        v.push_back(static_cast<float>(0.05 * f));
        v.push_back(static_cast<float>(4.0 + 0.03));  // 3 cm too far
      }
    return v;
  };
  const std::string h5 = (root_ / "pred_labels.h5").string();
  WriteItop(h5, rows_with_joint8_x(0.45), 3);
  auto r = ScorePredictions((root_ / "seq").string(), h5);
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  EXPECT_NEAR(r->overall.zeta1_m, 0.03, 1e-6);
  EXPECT_NEAR(r->overall.joint_error_m[8], 0.03, 1e-6);
  // and the report's table says which point joint 8 was
  const std::string table = FormatReport(*r);
  EXPECT_NE(table.find("  torso (ITOP)    0.0300"), std::string::npos) << table;
  EXPECT_EQ(table.find("hip_centre"), std::string::npos) << table;
  // an ITOP file holding the hip centre at 8 is 0.35 m off the torso there
  WriteItop(h5, rows_with_joint8_x(0.8), 3);
  auto hip = ScorePredictions((root_ / "seq").string(), h5);
  ASSERT_TRUE(hip.ok()) << hip.status().ToString();
  EXPECT_NEAR(hip->overall.joint_error_m[8], std::hypot(0.35, 0.03), 1e-6);
  // a y sign error would cost 2 * 0.05 f per joint
  WriteItop(h5, std::vector<float>(2 * 45, 0.0f), 2);
  auto rows = ScorePredictions((root_ / "seq").string(), h5);
  ASSERT_FALSE(rows.ok());
  EXPECT_NE(rows.status().message().find("2 rows in real_world_coordinates, the truth has 3"),
            std::string::npos)
      << rows.status().message();
}

TEST_F(ScoreTest, MissingInputs) {
  EXPECT_EQ(Dataset::Open((root_ / "nope").string()).status().code(), StatusCode::kNotFound);
  EXPECT_EQ(Dataset::Open(root_.string()).status().code(), StatusCode::kNotFound);
  EXPECT_EQ(LoadPredictions((root_ / "none.csv").string()).status().code(), StatusCode::kNotFound);
}

}  // namespace
}  // namespace posecast
