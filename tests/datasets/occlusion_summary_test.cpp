// The dataset-level occlusion summary on hand-built frames whose every number is known.
#include "posecast/datasets/occlusion_summary.h"

#include <gtest/gtest.h>

#include <cmath>

#include <nlohmann/json.hpp>

namespace posecast {
namespace {

using json = nlohmann::json;

int Part(BodyPart p) { return static_cast<int>(p); }
int J(Joint j) { return static_cast<int>(j); }

TEST(OcclusionBin, TwentyBinsOfFiveHundredthsWithTheEdgesWhereTheyBelong) {
  EXPECT_EQ(OcclusionBin(0.0), 0);
  EXPECT_EQ(OcclusionBin(0.049), 0);
  EXPECT_EQ(OcclusionBin(0.05), 1);
  EXPECT_EQ(OcclusionBin(0.15), 3);  // 0.15 / 0.05 is 2.9999999999999996 in doubles
  EXPECT_EQ(OcclusionBin(0.1 + 0.2), 6);
  EXPECT_EQ(OcclusionBin(0.999), 19);
  EXPECT_EQ(OcclusionBin(1.0), 19);  // the last bin is closed
}

TEST(Percentile, InterpolatesBetweenOrderStatistics) {
  EXPECT_DOUBLE_EQ(Percentile({0.03, 0.01}, 0.5), 0.02);
  EXPECT_DOUBLE_EQ(Percentile({10, 1, 2, 3, 4, 5, 6, 7, 8, 9}, 0.9), 9.1);
  EXPECT_DOUBLE_EQ(Percentile({4}, 0.9), 4);
  EXPECT_TRUE(std::isnan(Percentile({}, 0.5)));
}

// three frames with ground truth and one record of an older posecast
std::vector<FrameOcclusion> Frames() {
  std::vector<FrameOcclusion> frames(4);
  auto truth = [](FrameOcclusion* f, double measured, double target, const char* kind) {
    f->occluded_fraction = measured;
    f->occlusion_target = target;
    f->occluder_kind = kind;
    f->has_ground_truth = true;
    f->joint_occlusion.fill(0);
    f->joint_part_occluded.fill(0);
  };
  truth(&frames[0], 0.30, 0.30, "box");
  frames[0].joint_occlusion[J(Joint::kHead)] = 1;
  frames[0].part_occluded[Part(BodyPart::kTorso)] = 0.25f;
  frames[0].part_occluded[Part(BodyPart::kHead)] = 0.75f;
  truth(&frames[1], 0.33, 0.30, "box");
  frames[1].joint_occlusion[J(Joint::kHead)] = 2;
  frames[1].part_occluded[Part(BodyPart::kTorso)] = 0.75f;
  frames[1].part_occluded[Part(BodyPart::kHead)] = 1.0f;
  truth(&frames[2], 0.12, 0.10, "wall");
  frames[2].joint_occlusion[J(Joint::kHead)] = 3;
  frames[2].part_occluded[Part(BodyPart::kTorso)] = 0.5f;  // half: not more than half
  frames[3].occluded_fraction = 0.0;                       // no target, no ground truth
  return frames;
}

TEST(OcclusionSummary, CountsEveryFrameIntoItsBinsAndShares) {
  OcclusionSummary summary;
  for (const FrameOcclusion& f : Frames()) summary.Add(f);
  EXPECT_EQ(summary.frames(), 4);
  const json j = json::parse(summary.ToJson());
  EXPECT_EQ(j["format"], "posecast-occlusion-summary");
  EXPECT_EQ(j["frames"], 4);
  EXPECT_EQ(j["frames_with_ground_truth"], 3);

  // measured: 0.30 and 0.33 in bin 6, 0.12 in bin 2, 0 in bin 0
  std::vector<int> measured(20, 0);
  measured[0] = 1;
  measured[2] = 1;
  measured[6] = 2;
  EXPECT_EQ(j["occluded_fraction"]["counts"].get<std::vector<int>>(), measured);
  EXPECT_DOUBLE_EQ(j["occluded_fraction"]["mean"].get<double>(), 0.1875);
  EXPECT_EQ(j["occluded_fraction"]["bins"].size(), 20u);
  EXPECT_DOUBLE_EQ(j["occluded_fraction"]["bins"][3][0].get<double>(), 0.15);
  EXPECT_DOUBLE_EQ(j["occluded_fraction"]["bins"][19][1].get<double>(), 1.0);

  // targets 0.30, 0.30, 0.10; errors 0, 0.03, 0.02
  const json& t = j["target"];
  EXPECT_EQ(t["frames"], 3);
  std::vector<int> targets(20, 0);
  targets[2] = 1;
  targets[6] = 2;
  EXPECT_EQ(t["counts"].get<std::vector<int>>(), targets);
  EXPECT_DOUBLE_EQ(t["mean"].get<double>(), 0.233333);
  EXPECT_DOUBLE_EQ(t["abs_error"]["within_0_01"].get<double>(), 0.333333);
  EXPECT_DOUBLE_EQ(t["abs_error"]["within_0_02"].get<double>(), 0.666667);
  EXPECT_DOUBLE_EQ(t["abs_error"]["within_0_05"].get<double>(), 1.0);
  EXPECT_DOUBLE_EQ(t["abs_error"]["median"].get<double>(), 0.02);
  EXPECT_DOUBLE_EQ(t["abs_error"]["p90"].get<double>(), 0.028);  // 0.02 + 0.8 * 0.01
  EXPECT_DOUBLE_EQ(t["abs_error"]["max"].get<double>(), 0.03);

  // parts: only the frames where the part has pixels count
  const json& torso = j["parts"]["torso"];
  EXPECT_EQ(torso["frames"], 3);
  EXPECT_DOUBLE_EQ(torso["mean_occluded"].get<double>(), 0.5);
  EXPECT_DOUBLE_EQ(torso["more_than_half_hidden"].get<double>(), 0.333333);
  const json& head = j["parts"]["head"];
  EXPECT_EQ(head["frames"], 2);
  EXPECT_DOUBLE_EQ(head["mean_occluded"].get<double>(), 0.875);
  EXPECT_DOUBLE_EQ(head["more_than_half_hidden"].get<double>(), 1.0);
  EXPECT_EQ(j["parts"]["left_shoulder"]["frames"], 0);
  EXPECT_TRUE(j["parts"]["left_shoulder"]["mean_occluded"].is_null());
  EXPECT_EQ(j["parts"].size(), 14u);

  // joints: the head in each state once, the neck always visible
  const json& h = j["joints"]["head"];
  EXPECT_EQ(h["frames"], 3);
  EXPECT_DOUBLE_EQ(h["visible"].get<double>(), 0.0);
  EXPECT_DOUBLE_EQ(h["occluder"].get<double>(), 0.333333);
  EXPECT_DOUBLE_EQ(h["self"].get<double>(), 0.333333);
  EXPECT_DOUBLE_EQ(h["out_of_view"].get<double>(), 0.333333);
  EXPECT_DOUBLE_EQ(j["joints"]["neck"]["visible"].get<double>(), 1.0);
  EXPECT_EQ(j["joints"].size(), 15u);

  EXPECT_EQ(j["occluder_kinds"], json({{"box", 2}, {"none", 1}, {"wall", 1}}));
}

TEST(OcclusionSummary, WithoutTargetsTheTargetIsNullAndTheBytesRepeat) {
  OcclusionSummary a, b;
  std::vector<FrameOcclusion> frames = Frames();
  for (FrameOcclusion& f : frames) f.occlusion_target = std::nan("");
  for (const FrameOcclusion& f : frames) a.Add(f);
  for (const FrameOcclusion& f : frames) b.Add(f);
  EXPECT_TRUE(json::parse(a.ToJson())["target"].is_null());
  EXPECT_EQ(a.ToJson(), b.ToJson());
  // no frames at all: zero counts and nulls, still valid JSON
  const json empty = json::parse(OcclusionSummary().ToJson());
  EXPECT_EQ(empty["frames"], 0);
  EXPECT_TRUE(empty["occluded_fraction"]["mean"].is_null());
  EXPECT_TRUE(empty["joints"]["head"]["visible"].is_null());
}

}  // namespace
}  // namespace posecast
