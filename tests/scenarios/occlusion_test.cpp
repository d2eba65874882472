// Controlled occlusion: the occlusion block's parsing, the ground truth of a hand-placed box,
// and the placement's control of the occluded fraction.
#include "posecast/scenarios/occlusion.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "posecast/scenarios/simulation.h"

namespace posecast {
namespace {

// a walk on the male body seen by an SR4000 3 m away, noise-free unless asked; `extra` is
// appended to the YAML
std::string Yaml(const std::string& extra, int frames = 4, bool noise = false) {
  return std::string(R"(schema_version: 1
name: test-occlusion
seed: 11
frames: )") +
         std::to_string(frames) + R"(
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
noise:
  enabled: )" +
         (noise ? "true" : "false") + "\n" + extra;
}

StatusOr<Scenario> Parse(const std::string& extra) {
  return ParseScenario(Yaml(extra), "occ.yaml");
}

std::unique_ptr<Simulation> Make(const std::string& yaml) {
  auto scenario = ParseScenario(yaml, "occ.yaml");
  EXPECT_TRUE(scenario.ok()) << scenario.status().ToString();
  if (!scenario.ok()) return nullptr;
  auto sim = Simulation::Create(*scenario);
  EXPECT_TRUE(sim.ok()) << sim.status().ToString();
  return sim.ok() ? std::move(sim).value() : nullptr;
}

TEST(OcclusionBlockTest, TargetsPartsAndKindsParse) {
  auto s = Parse("occlusion: {target: 0.25, parts: [legs, head], kinds: [box, person]}\n");
  ASSERT_TRUE(s.ok()) << s.status().ToString();
  ASSERT_TRUE(s->occlusion);
  EXPECT_EQ(s->occlusion->target.kind, OcclusionTarget::Kind::kFixed);
  EXPECT_DOUBLE_EQ(s->occlusion->target.value, 0.25);
  EXPECT_EQ(s->occlusion->parts.size(), 7u);  // six leg parts and the head
  EXPECT_EQ(s->occlusion->kinds.size(), 2u);
  EXPECT_TRUE(s->occlusion->per_frame);
  auto range = Parse("occlusion: {target: [0.1, 0.5], per: sequence}\n");
  ASSERT_TRUE(range.ok()) << range.status().ToString();
  EXPECT_EQ(range->occlusion->target.kind, OcclusionTarget::Kind::kUniform);
  EXPECT_FALSE(range->occlusion->per_frame);
  EXPECT_EQ(range->occlusion->kinds, std::vector<OccluderKind>{OccluderKind::kBox});
  auto normal =
      Parse("occlusion: {target: {distribution: normal, mean: 0.3, std: 0.1, high: 0.6}}\n");
  ASSERT_TRUE(normal.ok()) << normal.status().ToString();
  Rng rng(3);
  for (int i = 0; i < 200; ++i) {
    const double t = DrawOcclusionTarget(normal->occlusion->target, rng);
    EXPECT_GE(t, 0.0);
    EXPECT_LE(t, 0.6);
  }
}

TEST(OcclusionBlockTest, BadBlocksNameTheKey) {
  const std::pair<const char*, const char*> cases[] = {
      {"occlusion: {target: 1.5}\n", "'occlusion.target'"},
      {"occlusion: {target: [0.5, 0.1]}\n", "'occlusion.target'"},
      {"occlusion: {target: 0.2, parts: [tail]}\n", "'occlusion.parts[0]'"},
      {"occlusion: {target: 0.2, kinds: [box, sofa]}\n", "'occlusion.kinds[1]'"},
      {"occlusion: {target: 0.2, kinds: [box, box]}\n", "'occlusion.kinds[1]'"},
      {"occlusion: {target: 0.2, per: clip}\n", "'occlusion.per'"},
      {"occlusion: {target: 0.2, person: {body: nobody}}\n", "'occlusion.person.body'"},
      {"occlusion: {target: 0.2, distance_range: [0.9, 0.2]}\n", "'occlusion.distance_range'"},
      {"occlusion: {target: {distribution: beta}}\n", "'occlusion.target.distribution'"},
      {"occlusion: {parts: [legs]}\n", "'occlusion.target' is required"},
      {"random_occluders: {count: 2}\nocclusion: {target: 0.2}\n", "'occlusion'"},
  };
  for (const auto& [yaml, key] : cases) {
    auto s = Parse(yaml);
    ASSERT_FALSE(s.ok()) << yaml;
    EXPECT_NE(s.status().message().find("occ.yaml:"), std::string::npos) << s.status().message();
    EXPECT_NE(s.status().message().find(key), std::string::npos) << s.status().message();
  }
}

TEST(OcclusionBlockTest, PartGroupsExpand) {
  auto legs = ExpandOcclusionParts({"left_leg"});
  ASSERT_TRUE(legs.ok());
  EXPECT_EQ(*legs, (std::vector<uint8_t>{static_cast<uint8_t>(BodyPart::kLeftHip),
                                         static_cast<uint8_t>(BodyPart::kLeftUpperLeg),
                                         static_cast<uint8_t>(BodyPart::kLeftLowerLeg)}));
  auto both = ExpandOcclusionParts({"torso", "upper_body"});
  ASSERT_TRUE(both.ok());
  EXPECT_EQ(both->size(), 8u);  // the torso once
  EXPECT_FALSE(ExpandOcclusionParts({"wings"}).ok());
}

// A box 1.2 m wide standing 1.5 m in front of the person, 0.8 m tall: seen from 1 m height 3 m
// away, the ray over its top meets the person's plane at 1 + 2 (0.8 - 1) = 0.6 m, so it hides
// the shins and the feet, and nothing above the knees' height.
TEST(OcclusionTruthTest, AHandPlacedBoxHidesTheLowerLegs) {
  const std::string box =
      "occluders:\n  - {type: box, position: [0.0, -1.5, 0.4], size_m: [1.2, "
      "0.1, 0.8]}\n";
  auto sim = Make(Yaml(box));
  auto clear = Make(Yaml(""));
  ASSERT_TRUE(sim && clear);
  auto f = sim->RenderFrame(0, 0);
  auto g = clear->RenderFrame(0, 0);
  ASSERT_TRUE(f.ok() && g.ok());
  const size_t n = f->ideal.pixel_count();
  ASSERT_EQ(f->occlusion_mask.size(), n);
  // the mask agrees with rendering the scene with and without the occluder
  size_t hidden = 0, visible = 0, mismatched = 0;
  for (size_t i = 0; i < n; ++i) {
    const bool alone = g->ideal.hit_kind[i] == static_cast<uint8_t>(HitKind::kBody);
    const bool seen = f->ideal.hit_kind[i] == static_cast<uint8_t>(HitKind::kBody);
    const uint8_t m = f->occlusion_mask[i];
    if (seen) {
      EXPECT_TRUE(m == kMaskVisible || m == kMaskSelfOccluding) << i;
      ++visible;
    } else if (alone) {
      EXPECT_EQ(m, kMaskOccluderBase + 0) << i;  // occluder 0, the box
      EXPECT_EQ(f->ideal.hit_kind[i], static_cast<uint8_t>(HitKind::kOccluder));
      ++hidden;
    } else {
      EXPECT_EQ(m, kMaskNone);
    }
    if (alone != (m != kMaskNone)) ++mismatched;
    if (alone) {
      EXPECT_EQ(f->amodal_part[i], g->ideal.body_part[i]);
    }
  }
  EXPECT_EQ(mismatched, 0u);
  EXPECT_GT(hidden, 200u);
  EXPECT_NEAR(f->occluded_fraction, static_cast<double>(hidden) / (hidden + visible), 1e-12);
  // the lower legs are hidden, the upper legs in part, the upper body not at all
  for (BodyPart p : {BodyPart::kLeftLowerLeg, BodyPart::kRightLowerLeg})
    EXPECT_GT(f->part_occluded[static_cast<int>(p)], 0.95f) << static_cast<int>(p);
  for (BodyPart p : {BodyPart::kLeftUpperLeg, BodyPart::kRightUpperLeg}) {
    EXPECT_GT(f->part_occluded[static_cast<int>(p)], 0.05f) << static_cast<int>(p);
    EXPECT_LT(f->part_occluded[static_cast<int>(p)], 0.5f) << static_cast<int>(p);
  }
  for (BodyPart p :
       {BodyPart::kTorso, BodyPart::kHead, BodyPart::kLeftUpperArm, BodyPart::kRightLowerArm})
    EXPECT_EQ(f->part_occluded[static_cast<int>(p)], 0.f) << static_cast<int>(p);
  // flags: ankles and knees behind the box, the upper body not
  for (Joint j : {Joint::kLeftAnkle, Joint::kRightAnkle, Joint::kLeftKnee, Joint::kRightKnee})
    EXPECT_EQ(f->joint_occlusion[static_cast<int>(j)],
              static_cast<uint8_t>(JointOcclusion::kOccluder))
        << JointName(j);
  for (Joint j : {Joint::kHead, Joint::kNeck, Joint::kHipCentre, Joint::kLeftShoulder,
                  Joint::kRightShoulder, Joint::kLeftHip, Joint::kRightHip}) {
    EXPECT_NE(f->joint_occlusion[static_cast<int>(j)],
              static_cast<uint8_t>(JointOcclusion::kOccluder))
        << JointName(j);
  }
  for (int j = 0; j < kJointCount; ++j) {
    EXPECT_EQ(f->joint_visible[j],
              f->joint_occlusion[j] == static_cast<uint8_t>(JointOcclusion::kVisible));
    EXPECT_NEAR(f->joint_part_occluded[j],
                f->part_occluded[static_cast<int>(JointBodyPart(static_cast<Joint>(j)))], 0);
  }
  // the left forearm crosses the torso in this frame: those pixels hide the torso behind them
  size_t self = 0;
  for (size_t i = 0; i < n; ++i)
    if (f->occlusion_mask[i] == kMaskSelfOccluding) {
      ++self;
      EXPECT_NE(f->amodal_part[i], 0);
    }
  EXPECT_GT(self, 20u);
  // no occluders (and no masks asked for): every body pixel visible, nothing hidden
  EXPECT_EQ(g->occluded_fraction, 0.0);
  EXPECT_TRUE(std::isnan(g->occlusion_target));
  for (size_t i = 0; i < n; ++i)
    EXPECT_EQ(g->occlusion_mask[i], g->ideal.hit_kind[i] == 1 ? kMaskVisible : kMaskNone);
}

// The placement hits the target within the tolerance, for every kind; a box aimed at the legs
// hides mostly the legs.
TEST(OcclusionControlTest, EveryKindMeetsTheTarget) {
  for (const char* kind : {"box", "cylinder", "wall", "doorframe", "furniture", "person"}) {
    auto sim =
        Make(Yaml(std::string("occlusion: {target: [0.1, 0.5], kinds: [") + kind + "]}\n", 5));
    ASSERT_TRUE(sim);
    int met = 0;
    for (int f = 0; f < 5; ++f) {
      auto frame = sim->RenderFrame(0, f);
      ASSERT_TRUE(frame.ok()) << kind << ": " << frame.status().ToString();
      EXPECT_GE(frame->occlusion_target, 0.1);
      EXPECT_LE(frame->occlusion_target, 0.5);
      EXPECT_EQ(frame->occluder_kind, kind);
      met += std::abs(frame->occluded_fraction - frame->occlusion_target) <= 0.02;
    }
    EXPECT_GE(met, 4) << kind;
  }
}

TEST(OcclusionControlTest, PartsSteerTheOccluderAndRunsRepeat) {
  const std::string yaml = Yaml("occlusion: {target: 0.2, parts: [legs], kinds: [box]}\n", 3, true);
  auto a = Make(yaml);
  auto b = Make(yaml);
  ASSERT_TRUE(a && b);
  for (int f = 0; f < 3; ++f) {
    auto x = a->RenderFrame(0, f);
    auto y = b->RenderFrame(0, f);
    ASSERT_TRUE(x.ok() && y.ok());
    EXPECT_NEAR(x->occluded_fraction, 0.2, 0.02);
    // hidden pixels are leg pixels
    size_t hidden = 0, legs = 0;
    for (size_t i = 0; i < x->occlusion_mask.size(); ++i) {
      if (x->occlusion_mask[i] < kMaskOccluderBase) continue;
      ++hidden;
      const auto p = static_cast<BodyPart>(x->amodal_part[i]);
      legs += p == BodyPart::kLeftUpperLeg || p == BodyPart::kLeftLowerLeg ||
              p == BodyPart::kRightUpperLeg || p == BodyPart::kRightLowerLeg ||
              p == BodyPart::kLeftHip || p == BodyPart::kRightHip;
    }
    EXPECT_GT(static_cast<double>(legs) / hidden, 0.9);
    // the same seed, the same bytes
    EXPECT_EQ(x->depth.depth_m, y->depth.depth_m);
    EXPECT_EQ(x->occlusion_mask, y->occlusion_mask);
  }
  // a target of 0 places nothing
  auto none = Make(Yaml("occlusion: {target: 0}\n", 1));
  ASSERT_TRUE(none);
  auto f = none->RenderFrame(0, 0);
  ASSERT_TRUE(f.ok());
  EXPECT_EQ(f->occluded_fraction, 0.0);
  EXPECT_EQ(f->occluder_kind, "");
}

// An occluder on waypoints passes between the sensor and the person: beside the person at first,
// in front of the legs 0.2 s later; the mask follows it.
TEST(OcclusionTruthTest, MovingOccludersMove) {
  // the sensor follows the person, the box does not: it is placed against the person's start
  auto first = Make(Yaml(""));
  ASSERT_TRUE(first);
  auto hips = first->JointsAt(0, 0.2);
  ASSERT_TRUE(hips.ok());
  const Eigen::Vector3d at = (*hips)[static_cast<int>(Joint::kHipCentre)];
  char yaml[512];
  std::snprintf(yaml, sizeof yaml,
                "occluders:\n  - type: box\n    size_m: [0.6, 0.1, 0.8]\n    motion:\n"
                "      waypoints:\n        - {time_s: 0, position: [%.3f, %.3f, 0.4]}\n"
                "        - {time_s: 0.2, position: [%.3f, %.3f, 0.4]}\n",
                at.x() - 3.0, at.y() - 1.5, at.x(), at.y() - 1.5);
  auto sim = Make(Yaml(yaml, 6));
  ASSERT_TRUE(sim);
  auto start = sim->RenderFrame(0, 0);
  auto end = sim->RenderFrame(0, 5);
  ASSERT_TRUE(start.ok() && end.ok());
  EXPECT_EQ(start->occluded_fraction, 0.0);
  EXPECT_GT(end->occluded_fraction, 0.05);
  size_t hidden = 0;
  for (size_t i = 0; i < end->occlusion_mask.size(); ++i) {
    if (end->occlusion_mask[i] != kMaskOccluderBase) continue;
    ++hidden;
    EXPECT_EQ(end->ideal.hit_kind[i], static_cast<uint8_t>(HitKind::kOccluder));
  }
  EXPECT_GT(hidden, 100u);
  // the occluder list of the sequence keeps the box where it starts
  ASSERT_EQ(sim->occluders(0).size(), 1u);
}

}  // namespace
}  // namespace posecast
