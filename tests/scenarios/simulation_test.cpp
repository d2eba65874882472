#include "posecast/scenarios/simulation.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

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

TEST(SimulationTest, NoiseFreeFramesMatchTheGeometryAndTheGroundTruth) {
  auto sim = Make(WalkYaml("", /*noise=*/false));
  ASSERT_TRUE(sim);
  ASSERT_EQ(sim->sequences().size(), 1u);
  EXPECT_EQ(sim->sequences()[0].name, "male_131_01_cam");
  EXPECT_EQ(sim->sequences()[0].frame_count, 6);
  EXPECT_DOUBLE_EQ(sim->sequences()[0].fps, 25.0);
  auto f = sim->RenderFrame(0, 3);
  ASSERT_TRUE(f.ok()) << f.status().ToString();
  EXPECT_EQ(f->depth.width, 176);
  EXPECT_EQ(f->depth.height, 144);
  EXPECT_NEAR(f->time_s, 3 / 25.0, 1e-12);
  size_t body = 0;
  for (size_t i = 0; i < f->depth.pixel_count(); ++i) {
    EXPECT_EQ(f->depth.depth_m[i], f->ideal.depth_m[i]);
    body += f->ideal.hit_kind[i] == static_cast<uint8_t>(HitKind::kBody);
  }
  // a 1.8 m person 3 m away fills a good part of a 176 x 144 image
  EXPECT_GT(body, 2500u);
  // the follow sensor keeps the hips in front of it: the hip centre projects near the middle
  const Eigen::Vector2d hip = f->joints_pixel[static_cast<int>(Joint::kHipCentre)];
  EXPECT_NEAR(hip.x(), 87.5, 12);
  EXPECT_NEAR(hip.y(), 71.5, 20);
  // visible joints sit a little behind the surface they project onto
  int visible = 0;
  for (int j = 0; j < kJointCount; ++j) {
    const Eigen::Vector2d uv = f->joints_pixel[j];
    if (!f->joint_visible[j]) continue;
    ++visible;
    const size_t i = static_cast<size_t>(std::lround(uv.y())) * 176 + std::lround(uv.x());
    const double gap = f->joints_camera[j].z() - f->ideal.depth_m[i];
    EXPECT_GE(gap, -0.02) << JointName(static_cast<Joint>(j));
    EXPECT_LE(gap, kVisibleSurfaceDepthM);
    // camera and world coordinates agree
    EXPECT_LT((f->camera.pose.CameraToWorld(f->joints_camera[j]) - f->joints_world[j]).norm(),
              1e-9);
  }
  EXPECT_GE(visible, 10);  // a person facing the sensor shows most joints
}

TEST(SimulationTest, SameSeedSameBytesInAnyOrderOtherSeedOtherNoise) {
  auto a = Make(WalkYaml(""));
  auto b = Make(WalkYaml(""));
  auto c = Make(WalkYaml(""), uint64_t{8});
  ASSERT_TRUE(a && b && c);
  auto a2 = a->RenderFrame(0, 2);
  auto a4 = a->RenderFrame(0, 4);
  auto b4 = b->RenderFrame(0, 4);  // another instance, another order
  auto b2 = b->RenderFrame(0, 2);
  auto c2 = c->RenderFrame(0, 2);
  ASSERT_TRUE(a2.ok() && a4.ok() && b4.ok() && b2.ok() && c2.ok());
  EXPECT_EQ(a2->depth.depth_m, b2->depth.depth_m);
  EXPECT_EQ(a4->depth.depth_m, b4->depth.depth_m);
  EXPECT_EQ(a2->depth.valid, b2->depth.valid);
  EXPECT_NE(a2->depth.depth_m, c2->depth.depth_m);
  EXPECT_EQ(a2->ideal.depth_m, c2->ideal.depth_m);  // the geometry does not depend on the seed
  // the noise is there: valid depths differ from the ideal ones
  int differ = 0;
  for (size_t i = 0; i < a2->depth.pixel_count(); ++i)
    differ += a2->depth.valid[i] && a2->ideal.depth_m[i] > 0 &&
              std::abs(a2->depth.depth_m[i] - a2->ideal.depth_m[i]) > 5e-4f;
  EXPECT_GT(differ, 500);
}

TEST(SimulationTest, MotionBlurTakesTheTruthAtTheExposuresMiddle) {
  auto blurred = Make(WalkYaml("  motion_blur: true\n"));
  auto ideal = Make(WalkYaml("", /*noise=*/false));
  ASSERT_TRUE(blurred && ideal);
  const double exposure = blurred->preset(0).IntegrationTime();
  ASSERT_GT(exposure, 0);
  SimulatedFrame f;
  ASSERT_TRUE(blurred->RenderFrameInto(0, 2, &f).ok());
  EXPECT_NEAR(f.time_s, 2 / 25.0, 1e-12);
  EXPECT_NEAR(f.truth_time_s, f.time_s + exposure / 2, 1e-12);
  // the truth is the noise-free scene at the middle instant: joints, camera and ideal frame
  auto mid = ideal->RenderAt(0, f.truth_time_s, nullptr, 2);
  ASSERT_TRUE(mid.ok()) << mid.status().ToString();
  for (int j = 0; j < kJointCount; ++j)
    EXPECT_LT((f.joints_world[j] - mid->joints_world[j]).norm(), 1e-12);
  EXPECT_LT((f.camera.pose.centre - mid->camera.pose.centre).norm(), 1e-12);
  EXPECT_EQ(f.ideal.hit_kind, mid->ideal.hit_kind);
  // the body moves: the truth differs from the exposure's start
  auto start = ideal->RenderAt(0, f.time_s, nullptr, 2);
  ASSERT_TRUE(start.ok());
  double moved = 0;
  for (int j = 0; j < kJointCount; ++j)
    moved = std::max(moved, (f.joints_world[j] - start->joints_world[j]).norm());
  EXPECT_GT(moved, 1e-3);
  // a reused frame gives the bytes of a fresh one
  auto fresh = blurred->RenderFrame(0, 2);
  ASSERT_TRUE(fresh.ok());
  ASSERT_TRUE(blurred->RenderFrameInto(0, 3, &f).ok());
  ASSERT_TRUE(blurred->RenderFrameInto(0, 2, &f).ok());
  EXPECT_EQ(f.depth.depth_m, fresh->depth.depth_m);
  EXPECT_EQ(f.depth.body_part, fresh->depth.body_part);
  EXPECT_EQ(f.ideal.depth_m, fresh->ideal.depth_m);
}

TEST(SimulationTest, AnOccluderHidesTheBodyAndTheFractionIsMeasured) {
  // a wall panel 1.5 m in front of the person, covering the legs
  auto sim = Make(WalkYaml(R"(occluders:
  - {type: box, position: [0.0, -1.5, 0.4], size_m: [0.1, 1.2, 0.8]}
)",
                           false));
  ASSERT_TRUE(sim);
  auto f = sim->RenderFrame(0, 0);
  ASSERT_TRUE(f.ok()) << f.status().ToString();
  size_t occluder = 0;
  for (uint8_t k : f->ideal.hit_kind) occluder += k == static_cast<uint8_t>(HitKind::kOccluder);
  EXPECT_GT(occluder, 500u);
  // the same body rendered alone: every body pixel the frame lost is an occluder pixel, and the
  // fraction is the share of body pixels lost. The box top (0.8 m at 1.5 m) seen from 1 m
  // height 3 m away cuts the person at 0.6 m: the shins and feet, about an eighth of the body
  auto body = sim->PosedBody(0, 0.0);
  ASSERT_TRUE(body.ok());
  auto alone = CreateRenderer(RendererBackend::kEmbree);
  ASSERT_TRUE(alone.ok());
  ASSERT_TRUE((*alone)->SetBody(*body).ok());
  auto g = (*alone)->Render(f->camera);
  ASSERT_TRUE(g.ok());
  size_t before = 0, lost = 0;
  for (size_t i = 0; i < g->pixel_count(); ++i) {
    if (g->hit_kind[i] != static_cast<uint8_t>(HitKind::kBody)) continue;
    ++before;
    if (f->ideal.hit_kind[i] != static_cast<uint8_t>(HitKind::kBody)) {
      ++lost;
      EXPECT_EQ(f->ideal.hit_kind[i], static_cast<uint8_t>(HitKind::kOccluder));
      EXPECT_LT(f->ideal.depth_m[i], g->depth_m[i]);
    }
  }
  EXPECT_NEAR(f->occluded_fraction, static_cast<double>(lost) / before, 1e-12);
  EXPECT_GT(f->occluded_fraction, 0.08);
  EXPECT_LT(f->occluded_fraction, 0.25);
  // no body pixel above the cut is lost
  for (int v = 0; v < 40; ++v)
    for (int u = 0; u < 176; ++u) {
      const size_t i = static_cast<size_t>(v) * 176 + u;
      if (g->hit_kind[i] == static_cast<uint8_t>(HitKind::kBody)) {
        EXPECT_EQ(f->ideal.hit_kind[i], static_cast<uint8_t>(HitKind::kBody));
      }
    }
  // ankles and knees are behind the panel, the head is not
  EXPECT_FALSE(f->joint_visible[static_cast<int>(Joint::kLeftAnkle)]);
  EXPECT_FALSE(f->joint_visible[static_cast<int>(Joint::kRightKnee)]);
  EXPECT_TRUE(f->joint_visible[static_cast<int>(Joint::kHead)]);
}

TEST(SimulationTest, RandomOccludersApproachTheTargetFraction) {
  auto sim =
      Make(WalkYaml(R"(random_occluders: {count: 3, target_fraction: 0.4, size_range_m: [0.3, 0.6]}
)",
                    false));
  ASSERT_TRUE(sim);
  EXPECT_GE(sim->occluders(0).size(), 1u);
  EXPECT_LE(sim->occluders(0).size(), 3u);
  auto f = sim->RenderFrame(0, 0);
  ASSERT_TRUE(f.ok()) << f.status().ToString();
  EXPECT_GT(f->occluded_fraction, 0.2);
  EXPECT_LT(f->occluded_fraction, 0.7);
}

TEST(SimulationTest, BadRequestsAreErrors) {
  auto sim = Make(WalkYaml("", false));
  ASSERT_TRUE(sim);
  EXPECT_FALSE(sim->RenderFrame(1, 0).ok());
  EXPECT_FALSE(sim->RenderFrame(0, 6).ok());
  EXPECT_FALSE(sim->RenderFrame(0, -1).ok());
  EXPECT_FALSE(sim->RenderAt(0, std::nan(""), nullptr, 0).ok());
  // an unknown noise parameter names the scenario line
  auto scenario = ParseScenario(WalkYaml("  axial: {no_such_parameter: 3}\n"), "bad.yaml");
  ASSERT_TRUE(scenario.ok()) << scenario.status().ToString();
  auto bad = Simulation::Create(*scenario);
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.status().message().find("bad.yaml:"), std::string::npos) << bad.status().message();
  EXPECT_NE(bad.status().message().find("no_such_parameter"), std::string::npos);
}

}  // namespace
}  // namespace posecast

namespace posecast {
namespace {

TEST(ShippedScenariosTest, DefaultAndExamplesLoadAndRender) {
  std::vector<std::pair<std::string, StatusOr<Scenario>>> all;
  all.emplace_back("default", DefaultScenario());
  // the shipped data folder's sibling: the source tree's scenarios/examples
  for (const auto& e : fs::directory_iterator(fs::path(POSECAST_TEST_DATA_DIR).parent_path() /
                                              "scenarios" / "examples"))
    if (e.path().extension() == ".yaml")
      all.emplace_back(e.path().string(), LoadScenario(e.path().string()));
  ASSERT_GE(all.size(), 2u);
  for (auto& [name, scenario] : all) {
    SCOPED_TRACE(name);
    ASSERT_TRUE(scenario.ok()) << scenario.status().ToString();
    auto sim = Simulation::Create(*scenario);
    ASSERT_TRUE(sim.ok()) << sim.status().ToString();
    ASSERT_FALSE((*sim)->sequences().empty());
    auto f = (*sim)->RenderFrame(0, 0);
    ASSERT_TRUE(f.ok()) << f.status().ToString();
    size_t body = 0;
    for (uint8_t k : f->ideal.hit_kind) body += k == static_cast<uint8_t>(HitKind::kBody);
    EXPECT_GT(body, 1000u);  // the person is in view
    // the whole person: head and both ankles project inside the image
    for (Joint j : {Joint::kHead, Joint::kLeftAnkle, Joint::kRightAnkle}) {
      const Eigen::Vector2d uv = f->joints_pixel[static_cast<int>(j)];
      EXPECT_TRUE(uv.x() >= 0 && uv.x() < f->depth.width && uv.y() >= 0 && uv.y() < f->depth.height)
          << JointName(j) << " at " << uv.transpose();
    }
  }
}

}  // namespace
}  // namespace posecast
