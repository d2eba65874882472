// ABI 1.5: the occlusion ground truth appended to posecast_frame (mask, per-joint occlusion and
// part shares, the target, amodal parts, the occluder kind, per-part pixels and shares) equals
// the Simulation's, and a host of ABI 1.4 whose frame ends at occluded_fraction renders as
// before with nothing written past its struct.
#include "posecast/plugin/posecast_plugin.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <string>
#include <vector>

#include "posecast/plugin/loader.h"
#include "posecast/scenarios/scenario.h"
#include "posecast/scenarios/simulation.h"

namespace posecast {
namespace {

// a 1.4 host's struct ends at occluded_fraction, with no padding before 1.5's first field: its
// sizeof is the offset of occlusion_mask
static_assert(offsetof(posecast_frame, occluded_fraction) + sizeof(double) ==
              offsetof(posecast_frame, occlusion_mask));
constexpr size_t kFrame14Size = offsetof(posecast_frame, occlusion_mask);

constexpr const char* kYaml = R"(schema_version: 1
name: occlusion-abi
seed: 5
frames: 4
bodies:
  - {name: male, file: bodies/quaternius-human-male.glb}
clips:
  - {file: mocap/cmu-3dsmax/131_01.bvh, action: walk}
sensors:
  - name: front
    preset: sr4000
    pose: {position: [0, -2.5, 1.0], look_at: [0, 0, 0.95]}
occluders:
  - {type: box, position: [0, -1.3, 0.4], size_m: [0.8, 0.3, 0.8]}
)";
constexpr size_t kPixels = 176 * 144;

class OcclusionAbi : public ::testing::Test {
 protected:
  void SetUp() override {
    char message[4096];
    ASSERT_EQ(posecast_plugin_load(POSECAST_PLUGIN_FILE, nullptr, POSECAST_PLUGIN_ABI_VERSION,
                                   &loaded_, message, sizeof(message)),
              POSECAST_OK)
        << message;
    api_ = loaded_.api;
    posecast_kv config[] = {{"scenario_yaml", kYaml}};
    ASSERT_EQ(api_->create(config, 1, &sim_, message, sizeof message), POSECAST_OK) << message;
  }
  void TearDown() override {
    api_->destroy(sim_);
    posecast_plugin_unload(&loaded_);
  }
  std::string Error() const { return api_->last_error(sim_); }

  posecast_loaded_plugin loaded_{};
  const posecast_plugin* api_ = nullptr;
  posecast_instance* sim_ = nullptr;
};

TEST_F(OcclusionAbi, TheFrameCarriesTheSimulationsOcclusionGroundTruth) {
  EXPECT_EQ(POSECAST_ABI_MINOR_OF(api_->abi_version), 5u);
  auto scenario = ParseScenario(kYaml, "scenario_yaml");
  ASSERT_TRUE(scenario.ok()) << scenario.status().ToString();
  auto direct = Simulation::Create(*scenario);
  ASSERT_TRUE(direct.ok()) << direct.status().ToString();
  std::vector<uint8_t> mask(kPixels, 0xEE), amodal(kPixels, 0xEE);
  for (int f : {0, 3}) {
    posecast_frame frame;
    std::memset(&frame, 0, sizeof frame);
    frame.struct_size = sizeof frame;
    frame.pixel_capacity = kPixels;
    frame.occlusion_mask = mask.data();
    frame.amodal_part = amodal.data();
    ASSERT_EQ(api_->set_frame(sim_, f), POSECAST_OK);
    ASSERT_EQ(api_->render(sim_, &frame), POSECAST_OK) << Error();
    auto d = (*direct)->RenderFrame(0, f);
    ASSERT_TRUE(d.ok()) << d.status().ToString();
    // a buffer the simulation leaves empty reads as zeros, as the other buffers do
    std::vector<uint8_t> want_mask = d->occlusion_mask, want_amodal = d->amodal_part;
    want_mask.resize(kPixels, 0);
    want_amodal.resize(kPixels, 0);
    EXPECT_EQ(mask, want_mask) << f;
    EXPECT_EQ(amodal, want_amodal) << f;
    for (int j = 0; j < POSECAST_JOINT_COUNT; ++j) {
      EXPECT_EQ(frame.joint_occlusion[j], d->joint_occlusion[j]) << j;
      EXPECT_EQ(frame.joint_part_occluded[j], d->joint_part_occluded[j]) << j;
      // one definition: joint_visible is joint_occlusion == POSECAST_JOINT_VISIBLE
      EXPECT_EQ(frame.joint_visible[j], frame.joint_occlusion[j] == POSECAST_JOINT_VISIBLE ? 1 : 0)
          << "frame " << f << " joint " << j;
    }
    // a static box and no occlusion block: no target, no placed occluder
    EXPECT_TRUE(std::isnan(frame.occlusion_target));
    EXPECT_TRUE(std::isnan(d->occlusion_target));
    ASSERT_NE(frame.occluder_kind, nullptr);
    EXPECT_STREQ(frame.occluder_kind, d->occluder_kind.c_str());
    for (int p = 0; p < POSECAST_BODY_PART_COUNT; ++p) {
      EXPECT_EQ(frame.part_pixels[p], d->part_pixels[p]) << p;
      EXPECT_EQ(frame.part_occluded[p], d->part_occluded[p]) << p;
    }
    EXPECT_EQ(frame.occluded_fraction, d->occluded_fraction);
  }
  // the mask's buffer counts for the capacity check like any other
  posecast_frame small;
  std::memset(&small, 0, sizeof small);
  small.struct_size = sizeof small;
  small.pixel_capacity = kPixels - 1;
  small.occlusion_mask = mask.data();
  mask[kPixels - 1] = 0x42;
  EXPECT_EQ(api_->render(sim_, &small), POSECAST_ERROR_BUFFER_TOO_SMALL);
  EXPECT_EQ(mask[kPixels - 1], 0x42);  // nothing written
  small.occlusion_mask = nullptr;
  small.amodal_part = amodal.data();
  EXPECT_EQ(api_->render(sim_, &small), POSECAST_ERROR_BUFFER_TOO_SMALL);
}

TEST_F(OcclusionAbi, AOneFourHostsFrameIsRenderedWithNothingWrittenPastIt) {
  posecast_frame full;
  std::memset(&full, 0, sizeof full);
  full.struct_size = sizeof full;
  ASSERT_EQ(api_->set_frame(sim_, 2), POSECAST_OK);
  ASSERT_EQ(api_->render(sim_, &full), POSECAST_OK) << Error();

  // the 1.4 struct inside a larger buffer; the bytes where 1.5's fields would be are garbage
  // (as a 1.4 host's stack would be), including a "pointer" that must not be used
  std::vector<unsigned char> bytes(sizeof(posecast_frame) + 32, 0xAB);
  std::memset(bytes.data(), 0, kFrame14Size);
  auto* old = reinterpret_cast<posecast_frame*>(bytes.data());
  old->struct_size = static_cast<uint32_t>(kFrame14Size);
  old->pixel_capacity = 0;  // no buffers: the garbage mask pointer would fail the capacity check
  ASSERT_EQ(api_->render(sim_, old), POSECAST_OK) << Error();
  for (size_t i = kFrame14Size; i < bytes.size(); ++i) ASSERT_EQ(bytes[i], 0xAB) << "byte " << i;
  EXPECT_EQ(std::memcmp(old->joints_world_m, full.joints_world_m, sizeof full.joints_world_m), 0);
  EXPECT_EQ(std::memcmp(old->joint_visible, full.joint_visible, sizeof full.joint_visible), 0);
  EXPECT_EQ(old->occluded_fraction, full.occluded_fraction);

  // a struct that ends inside 1.5's fields gets the fields it holds, and no more
  std::fill(bytes.begin(), bytes.end(), 0xAB);
  std::memset(bytes.data(), 0, offsetof(posecast_frame, joint_part_occluded));
  old->struct_size = static_cast<uint32_t>(offsetof(posecast_frame, joint_part_occluded));
  ASSERT_EQ(api_->render(sim_, old), POSECAST_OK) << Error();
  EXPECT_EQ(std::memcmp(old->joint_occlusion, full.joint_occlusion, sizeof full.joint_occlusion),
            0);
  for (size_t i = offsetof(posecast_frame, joint_part_occluded); i < bytes.size(); ++i)
    ASSERT_EQ(bytes[i], 0xAB) << "byte " << i;

  // shorter than ABI 1.0's frame is refused, naming the size
  old->struct_size = static_cast<uint32_t>(kFrame14Size - 8);
  EXPECT_EQ(api_->render(sim_, old), POSECAST_ERROR_INVALID_ARGUMENT);
  EXPECT_NE(Error().find("expected at least " + std::to_string(kFrame14Size) + " (ABI 1.0)"),
            std::string::npos)
      << Error();
}

}  // namespace
}  // namespace posecast
