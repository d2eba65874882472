#include "posecast/bodies/bvh.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

namespace posecast {
namespace {

constexpr double kEps = 1e-9;

std::string ReadText(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::string MocapPath(const std::string& relative) {
  return std::string(POSECAST_TEST_DATA_DIR) + "/mocap/" + relative;
}

// the line number N of a message "source:N: ...", or -1
int MessageLine(const Status& s, const std::string& source) {
  const std::string& m = s.message();
  if (m.compare(0, source.size() + 1, source + ":") != 0) return -1;
  size_t end = 0;
  const std::string rest = m.substr(source.size() + 1);
  const int line = std::stoi(rest, &end);
  if (end == 0 || rest.compare(end, 2, ": ") != 0) return -1;
  return line;
}

// a parse that must fail at `line` with a message containing `expected`
void ExpectErrorAt(const std::string& text, int line, const std::string& expected) {
  const StatusOr<BvhClip> clip = ParseBvh(text, "bad.bvh");
  ASSERT_FALSE(clip.ok()) << "parsed although malformed:\n" << text;
  EXPECT_EQ(clip.status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(MessageLine(clip.status(), "bad.bvh"), line) << clip.status().message();
  EXPECT_NE(clip.status().message().find(expected), std::string::npos) << clip.status().message();
}

// a root at the origin with a child 10 units up Y; the root turns 90 degrees about Z
constexpr char kChain[] = R"(HIERARCHY
ROOT Hips
{
  OFFSET 0 0 0
  CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation
  JOINT Chest
  {
    OFFSET 0 10 0
    CHANNELS 3 Zrotation Xrotation Yrotation
    End Site
    {
      OFFSET 0 5 0
    }
  }
}
MOTION
Frames: 2
Frame Time: .0083333
1 2 3 90 0 0 0 0 0
1 2 3 0 0 0 0 0 0
)";

TEST(BvhParse, ChainHierarchyAndMotion) {
  const StatusOr<BvhClip> clip = ParseBvh(kChain, "chain.bvh");
  ASSERT_TRUE(clip.ok()) << clip.status().ToString();
  ASSERT_EQ(clip->joints.size(), 2u);
  EXPECT_EQ(clip->joints[0].name, "Hips");
  EXPECT_EQ(clip->joints[0].parent, -1);
  EXPECT_EQ(clip->joints[0].line, 2);
  EXPECT_EQ(clip->joints[1].name, "Chest");
  EXPECT_EQ(clip->joints[1].parent, 0);
  EXPECT_EQ(clip->joints[1].first_channel, 6);
  EXPECT_EQ(clip->joints[1].line, 6);
  EXPECT_FALSE(clip->joints[0].has_end_site);
  EXPECT_TRUE(clip->joints[1].has_end_site);
  EXPECT_TRUE(clip->joints[1].end_site.isApprox(Eigen::Vector3d(0, 5, 0)));
  EXPECT_EQ(clip->channel_count, 9);
  EXPECT_EQ(clip->frame_count(), 2);
  EXPECT_DOUBLE_EQ(clip->frame_time_s, 0.0083333);
  EXPECT_EQ(clip->JointIndex("Chest"), 1);
  EXPECT_EQ(clip->JointIndex("chest"), -1);
  EXPECT_FALSE(clip->has_reference_frame);
}

TEST(BvhPose, NinetyDegreesAboutZMovesTheChildToMinusX) {
  const StatusOr<BvhClip> clip = ParseBvh(kChain, "chain.bvh");
  ASSERT_TRUE(clip.ok()) << clip.status().ToString();
  const std::vector<Eigen::Isometry3d> g = clip->GlobalTransforms(clip->FramePose(0));
  // root at (1, 2, 3); Rz(90) takes the child offset (0, 10, 0) to (-10, 0, 0)
  EXPECT_TRUE(g[0].translation().isApprox(Eigen::Vector3d(1, 2, 3), kEps));
  EXPECT_NEAR((g[1].translation() - Eigen::Vector3d(-9, 2, 3)).norm(), 0, kEps);
  // the end site, 5 further along the child's Y
  EXPECT_NEAR((g[1] * clip->joints[1].end_site - Eigen::Vector3d(-14, 2, 3)).norm(), 0, kEps);
  // frame 1 is unrotated
  const std::vector<Eigen::Isometry3d> g1 = clip->GlobalTransforms(clip->FramePose(1));
  EXPECT_NEAR((g1[1].translation() - Eigen::Vector3d(1, 12, 3)).norm(), 0, kEps);
}

// one joint with three rotation channels in the given order and the given angles
std::string OneJoint(const std::string& order, const std::string& values) {
  return "HIERARCHY\nROOT A\n{\n OFFSET 0 0 0\n CHANNELS 3 " + order +
         "\n JOINT B\n {\n  OFFSET 1 0 0\n  CHANNELS 1 Xrotation\n }\n}\nMOTION\nFrames: 1\n"
         "Frame Time: 0.01\n" +
         values + " 0\n";
}

TEST(BvhPose, ChannelOrderIsTheRotationOrder) {
  // values 90 30 0: ZXY gives Rz(90) * Rx(30), XYZ gives Rx(90) * Ry(30)
  const double c = std::sqrt(3.0) / 2, s = 0.5;
  const StatusOr<BvhClip> a =
      ParseBvh(OneJoint("Zrotation Xrotation Yrotation", "90 30 0"), "a.bvh");
  const StatusOr<BvhClip> b =
      ParseBvh(OneJoint("Xrotation Yrotation Zrotation", "90 30 0"), "b.bvh");
  ASSERT_TRUE(a.ok() && b.ok());
  Eigen::Matrix3d rz90_rx30;  // columns: images of x, y, z
  rz90_rx30 << 0, -c, s,      //
      1, 0, 0,                //
      0, s, c;
  Eigen::Matrix3d rx90_ry30;
  rx90_ry30 << c, 0, s,  //
      s, 0, -c,          //
      0, 1, 0;
  EXPECT_TRUE(a->FramePose(0).rotation[0].toRotationMatrix().isApprox(rz90_rx30, 1e-12))
      << a->FramePose(0).rotation[0].toRotationMatrix();
  EXPECT_TRUE(b->FramePose(0).rotation[0].toRotationMatrix().isApprox(rx90_ry30, 1e-12))
      << b->FramePose(0).rotation[0].toRotationMatrix();
  // the child at offset (1, 0, 0) ends where the first column says
  EXPECT_NEAR(
      (a->GlobalTransforms(a->FramePose(0))[1].translation() - Eigen::Vector3d(0, 1, 0)).norm(), 0,
      1e-12);
  EXPECT_NEAR(
      (b->GlobalTransforms(b->FramePose(0))[1].translation() - Eigen::Vector3d(c, s, 0)).norm(), 0,
      1e-12);
}

TEST(BvhPose, PositionChannelOnANonRootJointMovesIt) {
  const std::string text = R"(HIERARCHY
ROOT Root
{
	OFFSET 0 0 0
	CHANNELS 1 Yrotation
	JOINT Slider
	{
		OFFSET 2 0 0
		CHANNELS 4 Zrotation Zposition Xposition Yrotation
	}
}
MOTION
Frames: 1
Frame Time: 0.5
0 0 4 0.5 0
)";
  const StatusOr<BvhClip> clip = ParseBvh(text, "slider.bvh");
  ASSERT_TRUE(clip.ok()) << clip.status().ToString();
  EXPECT_EQ(clip->joints[1].channels[1], BvhChannel::kZposition);
  const BvhPose pose = clip->FramePose(0);
  // offset + channels: (2 + 0.5, 0, 0 + 4)
  EXPECT_TRUE(pose.translation[1].isApprox(Eigen::Vector3d(2.5, 0, 4), kEps));
  EXPECT_TRUE(
      clip->GlobalTransforms(pose)[1].translation().isApprox(Eigen::Vector3d(2.5, 0, 4), kEps));
  // the zero pose puts it back at its offset
  EXPECT_TRUE(clip->GlobalTransforms(clip->ZeroPose())[1].translation().isApprox(
      Eigen::Vector3d(2, 0, 0), kEps));
}

TEST(BvhParse, CrlfTabsWrappedRowsAndSpacedLabels) {
  // CRLF endings, tabs, a motion row wrapped over three lines, "Frames :" with a space
  const std::string text =
      "HIERARCHY\r\nROOT\tHips\r\n{\r\n\tOFFSET\t0 0 0\r\n\tCHANNELS 3 Xrotation Yrotation "
      "Zrotation\r\n\tEnd Site\r\n\t{\r\n\t\tOFFSET 0 1 0\r\n\t}\r\n}\r\nMOTION\r\n"
      "Frames :\t2\r\nFrame Time:\t.5\r\n1\r\n2 3 4\r\n5\r\n\r\n6\r\n";
  const StatusOr<BvhClip> clip = ParseBvh(text, "crlf.bvh");
  ASSERT_TRUE(clip.ok()) << clip.status().ToString();
  EXPECT_EQ(clip->frame_count(), 2);
  EXPECT_DOUBLE_EQ(clip->frame_time_s, 0.5);
  Eigen::MatrixXd expected(2, 3);
  expected << 1, 2, 3, 4, 5, 6;
  EXPECT_EQ(clip->motion, expected);

  // old Mac CR-only endings count lines too: the bad value is on line 16
  std::string cr_only = text;
  cr_only.erase(std::remove(cr_only.begin(), cr_only.end(), '\n'), cr_only.end());
  ASSERT_TRUE(ParseBvh(cr_only, "cr.bvh").ok());
  const size_t five = cr_only.rfind("5\r");
  const StatusOr<BvhClip> bad = ParseBvh(cr_only.replace(five, 1, "x"), "cr.bvh");
  ASSERT_FALSE(bad.ok());
  EXPECT_EQ(MessageLine(bad.status(), "cr.bvh"), 16) << bad.status().message();
}

TEST(BvhPose, SamplePoseInterpolatesAndClamps) {
  const std::string text = R"(HIERARCHY
ROOT R
{
  OFFSET 0 0 0
  CHANNELS 4 Xposition Yposition Zposition Zrotation
}
MOTION
Frames: 3
Frame Time: 0.5
0 0 0 0
2 0 0 90
2 4 0 170
)";
  BvhParseOptions keep;
  keep.reference_frame = BvhParseOptions::ReferenceFrame::kKeep;
  const StatusOr<BvhClip> clip = ParseBvh(text, "sample.bvh", keep);
  ASSERT_TRUE(clip.ok()) << clip.status().ToString();
  EXPECT_DOUBLE_EQ(clip->duration_s(), 1.0);
  const auto angle_z = [](const Eigen::Quaterniond& q) {
    return std::atan2(q.toRotationMatrix()(1, 0), q.toRotationMatrix()(0, 0)) * 180 / M_PI;
  };
  const BvhPose quarter = clip->SamplePose(0.125);
  EXPECT_TRUE(quarter.translation[0].isApprox(Eigen::Vector3d(0.5, 0, 0), kEps));
  EXPECT_NEAR(angle_z(quarter.rotation[0]), 22.5, 1e-9);
  const BvhPose mid = clip->SamplePose(0.75);
  EXPECT_TRUE(mid.translation[0].isApprox(Eigen::Vector3d(2, 2, 0), kEps));
  EXPECT_NEAR(angle_z(mid.rotation[0]), 130, 1e-9);
  // clamped at both ends
  EXPECT_TRUE(clip->SamplePose(-3).translation[0].isApprox(Eigen::Vector3d(0, 0, 0), kEps));
  EXPECT_TRUE(clip->SamplePose(1e9).translation[0].isApprox(Eigen::Vector3d(2, 4, 0), kEps));
  EXPECT_NEAR(angle_z(clip->SamplePose(7).rotation[0]), 170, 1e-9);

  // skipping frame 0 shifts time zero to frame 1
  BvhParseOptions skip;
  skip.reference_frame = BvhParseOptions::ReferenceFrame::kSkip;
  const StatusOr<BvhClip> skipped = ParseBvh(text, "sample.bvh", skip);
  ASSERT_TRUE(skipped.ok());
  EXPECT_EQ(skipped->first_frame(), 1);
  EXPECT_DOUBLE_EQ(skipped->duration_s(), 0.5);
  EXPECT_TRUE(skipped->SamplePose(0).translation[0].isApprox(Eigen::Vector3d(2, 0, 0), kEps));
  EXPECT_TRUE(skipped->SamplePose(0.25).translation[0].isApprox(Eigen::Vector3d(2, 2, 0), kEps));
}

TEST(BvhPose, SlerpTakesTheShortWayAcross180) {
  const std::string text = R"(HIERARCHY
ROOT R
{
  OFFSET 0 0 0
  CHANNELS 1 Zrotation
}
MOTION
Frames: 2
Frame Time: 1
170
-170
)";
  BvhParseOptions keep;
  keep.reference_frame = BvhParseOptions::ReferenceFrame::kKeep;
  const StatusOr<BvhClip> clip = ParseBvh(text, "wrap.bvh", keep);
  ASSERT_TRUE(clip.ok());
  // halfway from 170 to -170 the short way is 180, not 0
  const Eigen::Matrix3d r = clip->SamplePose(0.5).rotation[0].toRotationMatrix();
  EXPECT_NEAR(r(0, 0), -1, 1e-9);
}

// kChain with one piece of text replaced (the piece must be there)
std::string ChainWith(const std::string& from, const std::string& to) {
  std::string text = kChain;
  const size_t at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  if (at != std::string::npos) text.replace(at, from.size(), to);
  return text;
}

// kChain's lines: 2 ROOT, 5 root CHANNELS, 6 JOINT Chest, 9 its CHANNELS, 10 End Site,
// 15 the root's '}', 16 MOTION, 17 Frames, 18 Frame Time, 19 and 20 the two frames
TEST(BvhMalformed, ChainIsValid) { ASSERT_TRUE(ParseBvh(kChain, "bad.bvh").ok()); }

TEST(BvhMalformed, EmptyFile) {
  ExpectErrorAt("", 1, "expected 'HIERARCHY'");
  ExpectErrorAt("\n\n  \n", 4, "expected 'HIERARCHY'");
}

TEST(BvhMalformed, MissingHierarchy) {
  ExpectErrorAt(ChainWith("HIERARCHY\n", "\n"), 2, "expected 'HIERARCHY'");
}

TEST(BvhMalformed, MissingRoot) {
  ExpectErrorAt(ChainWith("ROOT Hips", "Hips"), 2, "expected 'ROOT'");
}

TEST(BvhMalformed, MissingMotion) {
  ExpectErrorAt(ChainWith("MOTION\n", "\n"), 17, "expected 'MOTION'");
  const std::string text = kChain;
  ExpectErrorAt(text.substr(0, text.find("MOTION")), 16, "expected 'MOTION'");
}

TEST(BvhMalformed, MissingJointName) {
  ExpectErrorAt(ChainWith("JOINT Chest", "JOINT"), 6, "expected a joint name");
}

TEST(BvhMalformed, TruncatedMotionBlock) {
  // the second frame stops after 4 of its 9 values
  ExpectErrorAt(ChainWith("1 2 3 0 0 0 0 0 0\n", "1 2 3 0\n"), 20,
                "value 5 of 9 in frame 2 of 2, found end of file");
  // Frames says 3, only 2 are there
  ExpectErrorAt(ChainWith("Frames: 2", "Frames: 3"), 20, "in frame 3 of 3");
}

TEST(BvhMalformed, ExtraNumbersAfterTheMotionBlock) {
  // part of a frame, or words, after the promised frames
  ExpectErrorAt(std::string(kChain) + "\n7 8\n", 22, "not a whole number of frames");
  ExpectErrorAt(std::string(kChain) + "\nMOTION\n", 22, "expected the end of the file");
}

// more whole rows than 'Frames:' promises (seen in the wild): the promised ones are read, as
// Blender reads them, and the clip says so
TEST(BvhMalformed, MoreRowsThanFramesSaysAreReadAsPromisedWithAWarning) {
  const StatusOr<BvhClip> clip = ParseBvh(ChainWith("Frames: 2", "Frames: 1"), "chain.bvh");
  ASSERT_TRUE(clip.ok()) << clip.status().ToString();
  EXPECT_EQ(clip->frame_count(), 1);
  ASSERT_EQ(clip->warnings.size(), 1u);
  EXPECT_EQ(clip->warnings[0],
            "chain.bvh:20: 1 motion rows after the 1 that 'Frames:' promises are not read (as "
            "Blender reads the file)");
  // the promised frame is the file's first row
  const StatusOr<BvhClip> full = ParseBvh(kChain, "chain.bvh");
  ASSERT_TRUE(full.ok());
  EXPECT_TRUE(clip->motion.row(0).isApprox(full->motion.row(0)));
  EXPECT_TRUE(full->warnings.empty());
}

TEST(BvhMalformed, WrongChannelCount) {
  // fewer names than the count: reported at the CHANNELS line
  ExpectErrorAt(
      ChainWith("CHANNELS 3 Zrotation Xrotation Yrotation", "CHANNELS 3 Zrotation Xrotation"), 9,
      "expected 3 channel names");
  // more names than the count: reported at the first extra one
  ExpectErrorAt(ChainWith("CHANNELS 3 Zrotation Xrotation Yrotation",
                          "CHANNELS 2 Zrotation Xrotation\n    Yrotation"),
                10, "expected 2 channel names as CHANNELS of joint 'Chest' says");
  // a name that is no channel
  ExpectErrorAt(ChainWith("CHANNELS 3 Zrotation Xrotation Yrotation",
                          "CHANNELS 3 Zrotation Xrotation Wrotation"),
                9, "found 2 and then 'Wrotation'");
  // counts outside 1..6
  ExpectErrorAt(ChainWith("CHANNELS 3", "CHANNELS 7"), 9, "a channel count from 1 to 6");
  ExpectErrorAt(ChainWith("CHANNELS 3", "CHANNELS 0"), 9, "a channel count from 1 to 6");
  ExpectErrorAt(ChainWith("CHANNELS 3", "CHANNELS -3"), 9, "a channel count from 1 to 6");
  ExpectErrorAt(ChainWith("CHANNELS 3", "CHANNELS three"), 9, "a channel count from 1 to 6");
  // a channel twice
  ExpectErrorAt(ChainWith("CHANNELS 3 Zrotation Xrotation Yrotation",
                          "CHANNELS 3 Zrotation Xrotation Zrotation"),
                9, "each channel once");
}

TEST(BvhMalformed, NonNumbers) {
  ExpectErrorAt(ChainWith("1 2 3 0 0 0", "1 2 x3 0 0 0"), 20, "expected a number as value 3");
  ExpectErrorAt(ChainWith("1 2 3 0 0 0", "1 2 3.0.1 0 0 0"), 20, "found '3.0.1'");
  ExpectErrorAt(ChainWith("1 2 3 0 0 0", "1 2 3 0 0 --0"), 20, "found '--0'");
  ExpectErrorAt(ChainWith("OFFSET 0 10 0", "OFFSET 0 ten 0"), 8, "OFFSET of joint 'Chest'");
  ExpectErrorAt(ChainWith("OFFSET 0 10 0", "OFFSET 0 10"), 9, "Z component of the OFFSET");
}

TEST(BvhMalformed, NanAndInfinity) {
  ExpectErrorAt(ChainWith("1 2 3 0 0 0", "1 2 3 nan 0 0"), 20, "expected a finite number");
  ExpectErrorAt(ChainWith("1 2 3 0 0 0", "1 2 3 -inf 0 0"), 20, "expected a finite number");
  ExpectErrorAt(ChainWith("1 2 3 0 0 0", "1 2 3 1e999 0 0"), 20, "expected a finite number");
  ExpectErrorAt(ChainWith("OFFSET 0 5 0", "OFFSET 0 5 NaN"), 12, "expected a finite number");
}

TEST(BvhMalformed, FramesLine) {
  ExpectErrorAt(ChainWith("Frames: 2\n", ""), 17, "expected 'Frames:'");
  ExpectErrorAt(ChainWith("Frames: 2", "Frames: 0"), 17, "expected at least one frame");
  ExpectErrorAt(ChainWith("Frames: 2", "Frames: -4"), 17, "expected at least one frame");
  ExpectErrorAt(ChainWith("Frames: 2", "Frames: 2.5"), 17, "a whole number of frames");
  ExpectErrorAt(ChainWith("Frames: 2", "Frames:"), 18, "a whole number of frames");
}

TEST(BvhMalformed, AbsurdFrameCountIsRefusedBeforeAllocating) {
  // 10^12 frames of 9 values would be 72 TB
  ExpectErrorAt(ChainWith("Frames: 2", "Frames: 1000000000000"), 17,
                "expected at most 10000000 frames");
  // a million frames would fit the cap but not the text: reported as the truncation it is
  ExpectErrorAt(ChainWith("Frames: 2", "Frames: 1000000"), 20,
                "value 1 of 9 in frame 3 of 1000000, found end of file");
  ExpectErrorAt(ChainWith("Frames: 2", "Frames: 99999999999999999999999"), 17,
                "a whole number of frames");
}

TEST(BvhMalformed, FrameTime) {
  ExpectErrorAt(ChainWith("Frame Time: .0083333\n", ""), 18, "expected 'Frame Time:'");
  ExpectErrorAt(ChainWith("Frame Time: .0083333", "Frame Time: 0"), 18, "a positive frame time");
  ExpectErrorAt(ChainWith("Frame Time: .0083333", "Frame Time: -0.01"), 18,
                "a positive frame time");
  ExpectErrorAt(ChainWith("Frame Time: .0083333", "Frame Time: inf"), 18, "a positive frame time");
}

TEST(BvhMalformed, DuplicateJointNames) {
  // a second joint named like the root: the only way to spell a cycle in BVH's nesting
  ExpectErrorAt(ChainWith("JOINT Chest", "JOINT Hips"), 6,
                "'Hips' is already the name of the joint at line 2");
}

TEST(BvhMalformed, UnbalancedBraces) {
  // the root's '}' missing: the file ends inside it
  ExpectErrorAt(ChainWith("  }\n}\nMOTION", "  }\nMOTION"), 15,
                "expected '}' closing joint 'Hips' (line 2), found 'MOTION'");
  // nothing closed at all
  const std::string text = kChain;
  ExpectErrorAt(text.substr(0, text.find("  JOINT Chest")), 6,
                "expected '}' closing joint 'Hips' (line 2), found end of file");
  // one '}' too many
  ExpectErrorAt(ChainWith("}\nMOTION", "}\n}\nMOTION"), 16, "expected 'MOTION' or another");
  // a missing '{'
  ExpectErrorAt(ChainWith("  JOINT Chest\n  {", "  JOINT Chest\n"), 8, "expected '{'");
  ExpectErrorAt(ChainWith("    End Site\n    {", "    End Site\n"), 12, "expected '{'");
}

TEST(BvhMalformed, MissingOffsetAndStrayWords) {
  ExpectErrorAt(ChainWith("    OFFSET 0 10 0\n", ""), 13, "expected an OFFSET in joint 'Chest'");
  ExpectErrorAt(ChainWith("    OFFSET 0 10 0\n", "    OFFSET 0 10 0\n    OFFSET 0 1 0\n"), 9,
                "expected one OFFSET");
  ExpectErrorAt(ChainWith("    End Site", "    End Sight"), 10, "expected 'Site'");
  ExpectErrorAt(ChainWith("    End Site", "    Edn Site"), 10,
                "expected OFFSET, CHANNELS, JOINT, End Site or '}'");
}

TEST(BvhMalformed, NoChannelsAtAll) {
  const std::string text =
      "HIERARCHY\nROOT A\n{\n OFFSET 0 0 0\n}\nMOTION\nFrames: 1\nFrame Time: 1\n";
  ExpectErrorAt(text, 6, "at least one channel");
}

TEST(BvhMalformed, TooManyJoints) {
  std::string text = "HIERARCHY\nROOT R\n{\nOFFSET 0 0 0\nCHANNELS 1 Xrotation\n";
  for (int j = 0; j < 10000; ++j) text += "JOINT J" + std::to_string(j) + " { OFFSET 0 0 0 }\n";
  text += "}\nMOTION\nFrames: 1\nFrame Time: 1\n0\n";
  // joint 10001 (J9999) is on line 5 + 10000
  ExpectErrorAt(text, 10005, "expected at most 10000 joints");
}

TEST(BvhMalformed, SkipNeedsASecondFrame) {
  BvhParseOptions skip;
  skip.reference_frame = BvhParseOptions::ReferenceFrame::kSkip;
  const StatusOr<BvhClip> clip = ParseBvh(
      ChainWith("Frames: 2", "Frames: 1").substr(0, std::string(kChain).find("1 2 3 0 0 0")),
      "bad.bvh", skip);
  ASSERT_FALSE(clip.ok());
  EXPECT_EQ(MessageLine(clip.status(), "bad.bvh"), 17) << clip.status().message();
}

TEST(BvhLoad, FileErrorsNameTheFile) {
  const std::string path = std::string(POSECAST_TESTDATA_DIR) + "/bvh_truncated.bvh";
  const StatusOr<BvhClip> clip = LoadBvh(path);
  ASSERT_FALSE(clip.ok());
  EXPECT_EQ(MessageLine(clip.status(), path), 15) << clip.status().message();
  const StatusOr<BvhClip> missing = LoadBvh(path + ".nonexistent");
  ASSERT_FALSE(missing.ok());
  EXPECT_EQ(missing.status().code(), StatusCode::kNotFound);
}

TEST(BvhLoad, AFolderIsRefusedByName) {
  // a folder opens as a stream whose end lies at the largest offset: no size in the message
  const std::string folder = std::string(POSECAST_TESTDATA_DIR);
  const StatusOr<BvhClip> clip = LoadBvh(folder);
  ASSERT_FALSE(clip.ok());
  EXPECT_EQ(clip.status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(clip.status().message(), folder + ": is a directory, not a BVH file");
}

TEST(BvhParse, MultipleRootsNamesWithSpacesAndBracesOnTheNameLine) {
  const std::string text = R"(HIERARCHY
ROOT Left Hand {
  OFFSET 1 0 0
  CHANNELS 1 Zrotation
}
ROOT Prop
{
  OFFSET 0 0 2
  CHANNELS 3 Xposition Yposition Zposition
  End Site { OFFSET 0 0 1 }
}
MOTION
Frames: 1
Frame Time: 0.04
90 5 0 0
)";
  const StatusOr<BvhClip> clip = ParseBvh(text, "two.bvh");
  ASSERT_TRUE(clip.ok()) << clip.status().ToString();
  ASSERT_EQ(clip->joints.size(), 2u);
  EXPECT_EQ(clip->joints[0].name, "Left Hand");
  EXPECT_EQ(clip->joints[1].parent, -1);
  EXPECT_EQ(clip->joints[1].first_channel, 1);
  const std::vector<Eigen::Isometry3d> g = clip->GlobalTransforms(clip->FramePose(0));
  EXPECT_TRUE(g[1].translation().isApprox(Eigen::Vector3d(5, 0, 2), kEps));
}

// every outcome of parsing damaged text is a clip with consistent sizes or an error that
// starts "<source>:<line>: " with a line inside the text
bool ExpectCleanOutcome(const std::string& text, const std::string& source) {
  const StatusOr<BvhClip> clip = ParseBvh(text, source);
  if (clip.ok()) {
    EXPECT_GE(clip->frame_count(), 1);
    EXPECT_EQ(clip->motion.cols(), clip->channel_count);
    EXPECT_TRUE(clip->motion.allFinite());
    EXPECT_GT(clip->frame_time_s, 0);
    if (clip->frame_count() > clip->first_frame()) {
      const BvhPose pose = clip->SamplePose(0.5 * clip->duration_s());
      EXPECT_EQ(clip->GlobalTransforms(pose).size(), clip->joints.size());
    }
    return true;
  }
  const int lines = static_cast<int>(std::count(text.begin(), text.end(), '\n')) + 1;
  const int line = MessageLine(clip.status(), source);
  EXPECT_GE(line, 1) << clip.status().message();
  EXPECT_LE(line, lines + 1) << clip.status().message();
  return false;
}

// the hierarchy of a shipped clip and its first `frames` frames, with Frames: fixed up
std::string ShortClip(const std::string& text, int frames) {
  const size_t frames_at = text.find("Frames:");
  const size_t time_at = text.find("Frame Time:");
  size_t end = text.find('\n', time_at) + 1;
  for (int f = 0; f < frames; ++f) end = text.find('\n', end) + 1;
  return text.substr(0, frames_at) + "Frames: " + std::to_string(frames) + "\n" +
         text.substr(time_at, end - time_at);
}

TEST(BvhRobustness, TruncatedAndMutatedClipsNeverCrash) {
  const std::string full = ReadText(MocapPath("cmu-3dsmax/131_01.bvh"));
  ASSERT_GT(full.size(), 100000u);
  const std::string small = ShortClip(full, 12);
  ASSERT_TRUE(ParseBvh(small, "small.bvh").ok());

  // the real clip cut at 40 places, and the short one at every 13th byte
  int cut_ok = 0;
  for (size_t k = 1; k <= 40; ++k) {
    const std::string cut = full.substr(0, full.size() * k / 41);
    ExpectCleanOutcome(cut, "cut.bvh");
  }
  for (size_t n = 0; n < small.size(); n += 13) {
    cut_ok += ExpectCleanOutcome(small.substr(0, n), "cut.bvh");
  }
  // only a cut inside the trailing line break can still parse
  EXPECT_LE(cut_ok, 1);

  // seeded random damage: 1 to 4 bytes replaced by bytes BVH cares about or by any byte
  std::mt19937 rng(20240611);
  static const char kAlphabet[] = "0123456789.-+eE{}: \t\r\nnaifINF\0\xff#JOINTEndSite";
  const std::string alphabet(kAlphabet, sizeof(kAlphabet) - 1);
  int failures = 0;
  const int kMutations = 3000;
  for (int m = 0; m < kMutations; ++m) {
    std::string text = small;
    const int edits = 1 + static_cast<int>(rng() % 4);
    for (int e = 0; e < edits; ++e) {
      const size_t at = rng() % text.size();
      const unsigned r = rng() % 3;
      if (r == 0) {
        text[at] = alphabet[rng() % alphabet.size()];
      } else if (r == 1) {
        text[at] = static_cast<char>(rng() % 256);
      } else {
        text.erase(at, 1 + rng() % 8);
        if (text.empty()) text = "x";
      }
    }
    failures += !ExpectCleanOutcome(text, "mutated.bvh");
  }
  // most damage is caught; some (a digit changed in a value) leaves a valid file
  EXPECT_GT(failures, kMutations / 4);
  EXPECT_LT(failures, kMutations);
}

// a 3-joint clip: frame 0 given, then 60 frames of smooth non-round motion
std::string SmoothClip(const std::string& frame0) {
  std::string text = R"(HIERARCHY
ROOT A
{
  OFFSET 0 0 0
  CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation
  JOINT B
  {
    OFFSET 0 1 0
    CHANNELS 3 Zrotation Xrotation Yrotation
    JOINT C
    {
      OFFSET 0 1 0
      CHANNELS 3 Zrotation Xrotation Yrotation
    }
  }
}
MOTION
Frames: 61
Frame Time: 0.01
)";
  text += frame0 + "\n";
  char value[32];
  for (int f = 1; f <= 60; ++f) {
    for (int c = 0; c < 12; ++c) {
      std::snprintf(value, sizeof(value), "%.4f ", 30 * std::sin(0.05 * f + c) + 0.1234);
      text += value;
    }
    text += "\n";
  }
  return text;
}

TEST(BvhReferenceFrame, DetectsARoundOutlyingFrameZeroOnly) {
  // frame 0 all zero: far from the motion and round
  const StatusOr<BvhClip> tpose = ParseBvh(SmoothClip("0 0 0 0 0 0 0 0 0 0 0 0"), "t.bvh");
  ASSERT_TRUE(tpose.ok()) << tpose.status().ToString();
  EXPECT_TRUE(tpose->has_reference_frame);
  EXPECT_EQ(tpose->first_frame(), 1);
  EXPECT_NEAR(tpose->duration_s(), 0.59, 1e-12);

  // frame 0 continuing the motion (the formula at f = 0)
  std::string smooth0;
  char value[32];
  for (int c = 0; c < 12; ++c) {
    std::snprintf(value, sizeof(value), "%.4f ", 30 * std::sin(c) + 0.1234);
    smooth0 += value;
  }
  const StatusOr<BvhClip> capture = ParseBvh(SmoothClip(smooth0), "c.bvh");
  ASSERT_TRUE(capture.ok()) << capture.status().ToString();
  EXPECT_FALSE(capture->has_reference_frame);

  // far away but not round: a glitch, not an added pose
  const StatusOr<BvhClip> glitch = ParseBvh(
      SmoothClip("0.3 0.2 0.1 80.5 -70.25 60.125 55.5 44.75 -33.1 22.3 11.7 -66.6"), "g.bvh");
  ASSERT_TRUE(glitch.ok());
  EXPECT_FALSE(glitch->has_reference_frame);

  // round but part of the motion: integer-valued frame 0 right next to frame 1
  std::string near0;
  for (int c = 0; c < 12; ++c) {
    near0 += std::to_string(static_cast<int>(std::round(30 * std::sin(0.05 + c)))) + " ";
  }
  const StatusOr<BvhClip> rounded = ParseBvh(SmoothClip(near0), "r.bvh");
  ASSERT_TRUE(rounded.ok());
  EXPECT_FALSE(rounded->has_reference_frame);

  // kKeep never skips
  BvhParseOptions keep;
  keep.reference_frame = BvhParseOptions::ReferenceFrame::kKeep;
  EXPECT_FALSE(ParseBvh(SmoothClip("0 0 0 0 0 0 0 0 0 0 0 0"), "t.bvh", keep)->has_reference_frame);
}

// every clip posecast ships, with its frame count, frame time and whether frame 0 is the
// cgspeed conversions' added T-pose (MotionBuilder and Daz releases add it; the 3ds Max
// release and the iClone clips start with the capture)
struct ShippedClip {
  const char* path;
  int frames;
  double frame_time_s;
  bool reference_frame;
};

constexpr ShippedClip kShippedClips[] = {
    {"cmu-motionbuilder/01_01.bvh", 2752, 0.0083333, true},
    {"cmu-daz/01_01.bvh", 2752, 0.00833333, true},
    {"cmu-3dsmax/131_01.bvh", 994, 0.0083333, false},
    {"cmu-3dsmax/131_02.bvh", 1247, 0.0083333, false},
    {"cmu-3dsmax/131_03.bvh", 1102, 0.0083333, false},
    {"cmu-iclone/001_08.bvh", 1305, 0.016667, false},
    {"cmu-iclone/002_01.bvh", 171, 0.016667, false},
    {"cmu-iclone/002_03.bvh", 86, 0.016667, false},
    {"cmu-iclone/002_04.bvh", 241, 0.016667, false},
    {"cmu-iclone/002_06.bvh", 1118, 0.016667, false},
    {"cmu-iclone/006_10.bvh", 557, 0.016667, false},
    {"cmu-iclone/007_01.bvh", 157, 0.016667, false},
};

class ShippedClipTest : public ::testing::TestWithParam<ShippedClip> {};

TEST_P(ShippedClipTest, ParsesWithHeaderFramesAndDetectsTheReferenceFrame) {
  const ShippedClip& expected = GetParam();
  const StatusOr<BvhClip> clip = LoadBvh(MocapPath(expected.path));
  ASSERT_TRUE(clip.ok()) << clip.status().ToString();
  EXPECT_EQ(clip->frame_count(), expected.frames);
  EXPECT_DOUBLE_EQ(clip->frame_time_s, expected.frame_time_s);
  EXPECT_EQ(clip->motion.cols(), clip->channel_count);
  EXPECT_TRUE(clip->motion.allFinite());
  const ReferenceFrameEvidence e = MeasureReferenceFrame(*clip);
  std::printf("%-28s jump %7.2f median %6.2f max %7.2f round0 %.2f round_max %.2f\n", expected.path,
              e.first_change_deg, e.median_change_deg, e.max_change_deg, e.first_round_share,
              e.max_round_share);
  EXPECT_EQ(clip->has_reference_frame, expected.reference_frame);
  EXPECT_EQ(clip->first_frame(), expected.reference_frame ? 1 : 0);
  // the joints are parents first, every joint has 3 or 6 channels, the columns tile the row
  int column = 0;
  for (size_t j = 0; j < clip->joints.size(); ++j) {
    EXPECT_LT(clip->joints[j].parent, static_cast<int>(j));
    EXPECT_EQ(clip->joints[j].first_channel, column);
    column += static_cast<int>(clip->joints[j].channels.size());
  }
  EXPECT_EQ(column, clip->channel_count);
}

// the lowest any joint or end site gets over a clip (every 5th frame), in file units along Y;
// iClone's RL_BoneRoot is a floor-level helper, not part of the body, and is left out
double LowestBodyPointY(const BvhClip& clip) {
  double lowest = 1e300;
  for (int f = 0; f < clip.frame_count(); f += 5) {
    const std::vector<Eigen::Isometry3d> g = clip.GlobalTransforms(clip.FramePose(f));
    for (size_t j = 0; j < g.size(); ++j) {
      if (clip.joints[j].name == "RL_BoneRoot") continue;
      lowest = std::min(lowest, g[j].translation().y());
      if (clip.joints[j].has_end_site) {
        lowest = std::min(lowest, (g[j] * clip.joints[j].end_site).y());
      }
    }
  }
  return lowest;
}

TEST(BvhConvention, OffsetPlusChannelsPutsTheIcloneToesOnTheFloor) {
  // 002_06 animates CC_Base_Hip, whose OFFSET is 105 cm up Y, with Yposition values of a few
  // centimetres. 002_01 is the same character under an RL_BoneRoot whose OFFSET is zero, where
  // adding and replacing agree. Adding puts 002_06's toes as low as 002_01's (a few cm above
  // the floor); replacing the offset would sink them about a metre below it.
  const StatusOr<BvhClip> hip_rooted = LoadBvh(MocapPath("cmu-iclone/002_06.bvh"));
  const StatusOr<BvhClip> bone_rooted = LoadBvh(MocapPath("cmu-iclone/002_01.bvh"));
  ASSERT_TRUE(hip_rooted.ok()) << hip_rooted.status().ToString();
  ASSERT_TRUE(bone_rooted.ok()) << bone_rooted.status().ToString();
  ASSERT_EQ(hip_rooted->joints[0].name, "CC_Base_Hip");
  ASSERT_GT(hip_rooted->joints[0].offset.y(), 100);
  ASSERT_TRUE(bone_rooted->joints[0].offset.isZero());
  const double hip_floor = LowestBodyPointY(*hip_rooted);
  const double bone_floor = LowestBodyPointY(*bone_rooted);
  EXPECT_GT(bone_floor, 0);
  EXPECT_LT(bone_floor, 15);
  EXPECT_NEAR(hip_floor, bone_floor, 5);
  const std::vector<Eigen::Isometry3d> g = hip_rooted->GlobalTransforms(hip_rooted->FramePose(0));
  EXPECT_GT(g[0].translation().y(), 95);
}

INSTANTIATE_TEST_SUITE_P(AllShipped, ShippedClipTest, ::testing::ValuesIn(kShippedClips),
                         [](const ::testing::TestParamInfo<ShippedClip>& info) {
                           std::string name = info.param.path;
                           for (char& c : name) {
                             if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
                           }
                           return name;
                         });

}  // namespace
}  // namespace posecast
