#include "posecast/estimators/metrics.h"

#include <gtest/gtest.h>

#include <cmath>

namespace posecast {
namespace {

Pose15 Zero() {
  Pose15 p;
  for (auto& j : p) j.setZero();
  return p;
}

// a frame whose joint j is off by errors[j] metres along x
ScoredFrame Frame(const std::string& seq, int frame, const std::array<double, 15>& errors) {
  ScoredFrame f;
  f.sequence = seq;
  f.frame = frame;
  f.truth = Zero();
  f.estimate = Zero();
  for (int j = 0; j < kJointCount; ++j) f.estimate[j].x() = errors[j];
  return f;
}

std::array<double, 15> Fill(double v) {
  std::array<double, 15> a;
  a.fill(v);
  return a;
}

TEST(Metrics, HandComputedZeta1AndStd) {
  // frame 0: every joint 0.1 m off; frame 1: joint 0 is 0.3 m off along a 3-4-5 diagonal,
  // the rest exact
  std::vector<ScoredFrame> frames = {Frame("a", 0, Fill(0.1)), Frame("a", 1, Fill(0.0))};
  frames[1].estimate[0] = Eigen::Vector3d(0.0, 0.18, 0.24);  // norm 0.3
  auto r = EvaluatePoses(frames);
  ASSERT_TRUE(r.ok());
  const ErrorSummary& o = r->overall;
  EXPECT_EQ(o.frames, 2);
  EXPECT_EQ(o.joints, 30);
  // frame means 0.1 and 0.02: zeta_1 = 0.06
  EXPECT_NEAR(o.zeta1_m, 0.06, 1e-12);
  // pooled joint errors: 15 x 0.1, 1 x 0.3, 14 x 0; mean 1.8/30 = 0.06, E[e^2] = (0.15+0.09)/30
  const double var = (15 * 0.01 + 0.09) / 30.0 - 0.06 * 0.06;
  EXPECT_NEAR(o.zeta1_std_m, std::sqrt(var), 1e-12);
  EXPECT_NEAR(o.frame_error_std_m, 0.04, 1e-12);  // |0.1 - 0.06| = |0.02 - 0.06|
  EXPECT_NEAR(o.joint_error_m[0], 0.2, 1e-12);
  EXPECT_NEAR(o.joint_error_m[1], 0.05, 1e-12);
  EXPECT_EQ(o.joint_frames[14], 2);
}

TEST(Metrics, Zeta2CurveIsStrictAndStepsByCentimetres) {
  // worst joint errors per frame: 0.05, 0.2, 0.35 (strict "<": the 0.2 frame fails at d = 0.2)
  std::vector<ScoredFrame> frames = {Frame("a", 0, Fill(0.01)), Frame("a", 1, Fill(0.0)),
                                     Frame("a", 2, Fill(0.0))};
  frames[0].estimate[3].x() = 0.05;
  frames[1].estimate[7].x() = 0.2;
  frames[2].estimate[14].x() = 0.35;
  auto r = EvaluatePoses(frames);
  ASSERT_TRUE(r.ok());
  const auto& z = r->overall.zeta2;
  EXPECT_DOUBLE_EQ(Zeta2Threshold(20), 0.2);
  EXPECT_DOUBLE_EQ(Zeta2Threshold(50), 0.5);
  EXPECT_EQ(z[0], 0.0);
  EXPECT_EQ(z[5], 0.0);  // 0.05 < 0.05 is false
  EXPECT_NEAR(z[6], 1 / 3.0, 1e-12);
  EXPECT_NEAR(z[20], 1 / 3.0, 1e-12);
  EXPECT_NEAR(r->overall.zeta2_at_20cm(), 1 / 3.0, 1e-12);
  EXPECT_NEAR(z[21], 2 / 3.0, 1e-12);
  EXPECT_NEAR(z[35], 2 / 3.0, 1e-12);
  EXPECT_NEAR(z[36], 1.0, 1e-12);
  EXPECT_NEAR(z[50], 1.0, 1e-12);
}

TEST(Metrics, InvalidGroundTruthIsSkipped) {
  std::vector<ScoredFrame> frames = {Frame("a", 0, Fill(0.1)), Frame("b", 0, Fill(0.5)),
                                     Frame("b", 1, Fill(0.2))};
  // frame b/0 has no ground truth at all; in b/1 only joints 0 and 1 are measured
  frames[1].truth_valid.fill(false);
  frames[2].truth_valid.fill(false);
  frames[2].truth_valid[0] = frames[2].truth_valid[1] = true;
  frames[2].estimate[1].x() = 0.4;
  frames[2].estimate[5].x() = std::nan("");                          // not measured: ignored
  frames[0].truth[2].y() = std::numeric_limits<double>::infinity();  // non-finite truth: skipped
  auto r = EvaluatePoses(frames);
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  ASSERT_EQ(r->sequences.size(), 2u);
  const ErrorSummary& b = r->sequences[1];
  EXPECT_EQ(b.sequence, "b");
  EXPECT_EQ(b.frames, 1);
  EXPECT_EQ(b.skipped_frames, 1);
  EXPECT_NEAR(b.zeta1_m, 0.3, 1e-12);  // (0.2 + 0.4) / N_s with N_s = 2
  EXPECT_TRUE(std::isnan(b.joint_error_m[5]));
  EXPECT_EQ(r->sequences[0].joints, 14);
  EXPECT_EQ(r->overall.frames, 2);
  EXPECT_EQ(r->overall.skipped_frames, 1);
  EXPECT_NEAR(r->overall.zeta1_m, (0.1 + 0.3) / 2, 1e-12);
}

TEST(Metrics, NonFiniteEstimateIsAnError) {
  std::vector<ScoredFrame> frames = {Frame("walk", 4, Fill(0.1))};
  frames[0].estimate[6].z() = std::nan("");
  auto r = EvaluatePoses(frames);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("frame 4 joint 'right_wrist'"), std::string::npos)
      << r.status().message();
}

TEST(Metrics, FormatReportNamesTheFigures) {
  auto r = EvaluatePoses({Frame("a", 0, Fill(0.1)), Frame("b", 0, Fill(0.3))});
  ASSERT_TRUE(r.ok());
  const std::string text = FormatReport(*r, true);
  EXPECT_NE(text.find("zeta_1: 0.2000 m (std 0.1000 m"), std::string::npos) << text;
  EXPECT_NE(text.find("zeta_2 at d = 0.20 m: 0.5000"), std::string::npos) << text;
  EXPECT_NE(text.find("left_ankle"), std::string::npos);
  EXPECT_NE(text.find("  0.50 1.0000"), std::string::npos);
}

}  // namespace
}  // namespace posecast
