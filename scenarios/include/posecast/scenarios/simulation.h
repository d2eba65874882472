// A running scenario: bodies posed frame by frame from their clips, seen by the scenario's
// sensors through the Embree renderer and the ToF sensor model, with exact ground truth.
//
// A scenario expands into sequences: every clip on every body it names (all bodies when it
// names none), seen by every sensor. Sequence s, frame f is a pure function of the scenario
// and its seed: rendering it twice, in any order, on any number of threads, gives the same
// bytes. This is what `posecast generate`, the plug-in and the experiments share.
#pragma once

#include <array>
#include <cmath>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "posecast/bodies/body.h"
#include "posecast/core/camera.h"
#include "posecast/core/depth_image.h"
#include "posecast/core/joints.h"
#include "posecast/core/status.h"
#include "posecast/core/triangle_mesh.h"
#include "posecast/renderer/depth_frame.h"
#include "posecast/renderer/renderer.h"
#include "posecast/renderer/sensor_preset.h"
#include "posecast/scenarios/scenario.h"

namespace posecast {

/// One sequence of a scenario: a clip on a body seen by a sensor.
struct SequenceSpec {
  std::string name;     ///< "<body>_<clip file stem>_<sensor>", unique in the scenario
  int body = 0;         ///< index into Scenario::bodies
  int clip = 0;         ///< index into Scenario::clips
  int sensor = 0;       ///< index into Scenario::sensors
  std::string action;   ///< the clip's action label
  double fps = 0;       ///< frames per second of the sequence
  int frame_count = 0;  ///< after the scenario's `frames` cap
};

/// Everything one simulated frame produces.
struct SimulatedFrame {
  int sequence = 0, frame = 0;
  double time_s = 0;  ///< seconds since the sequence's first frame: exposure start
  /// The instant of the ground truth (camera, ideal frame, joints): time_s, or with motion blur
  /// the middle of the exposure, time_s + integration time / 2.
  double truth_time_s = 0;
  Camera camera;                  ///< the sensor's intrinsics and pose at truth_time_s
  DepthFrame depth;               ///< what the sensor reports: noisy z, range, validity, labels
  GeometryFrame ideal;            ///< the noise-free geometry of the frame (pixel centres)
  JointPositions15 joints_world;  ///< ground truth, world metres
  std::array<Eigen::Vector3d, kJointCount> joints_camera;  ///< camera frame, metres
  std::array<Eigen::Vector2d, kJointCount> joints_pixel;   ///< (u, v); NaN behind the camera
  /// A joint is visible when it projects into the image onto a body pixel of the ideal frame
  /// whose surface lies at most kVisibleSurfaceDepthM in front of the joint (no occluder and no
  /// other body part in between): joint_occlusion == JointOcclusion::kVisible.
  std::array<bool, kJointCount> joint_visible{};
  /// Fraction of the body's pixels (rendered without occluders) that occluders hide.
  double occluded_fraction = 0;

  // ---- occlusion ground truth (occlusion.h) ----
  /// The fraction the scenario's occlusion block aimed at; NaN without one.
  double occlusion_target = std::nan("");
  /// The occluder kind placed for the target (OccluderKindName), empty without one or when the
  /// target is 0.
  std::string occluder_kind;
  /// Per pixel (row-major): kMaskNone where no body lies on the pixel's ray, kMaskVisible where
  /// the body is seen, kMaskSelfOccluding where the body is seen and hides another surface of
  /// itself behind it, kMaskOccluderBase + k where occluder k (occluders(sequence) then the frame's
  /// placed ones, in order; capped at 255) hides the body. Self-occluding pixels are found when
  /// the scenario has occluders or an occlusion block or asks for occlusion_png (they need the
  /// body's rays followed through it); otherwise seen body pixels are all kMaskVisible.
  std::vector<uint8_t> occlusion_mask;
  /// Per pixel: the body part the pixel would see without occluders (0 = none): the amodal
  /// labels.
  std::vector<uint8_t> amodal_part;
  /// Per joint: JointOcclusion.
  std::array<uint8_t, kJointCount> joint_occlusion{};
  /// Per joint: the occluded fraction of its body part (JointBodyPart) in this frame.
  std::array<float, kJointCount> joint_part_occluded{};
  /// Per body part (BodyPart value; [0] unused): its pixels without occluders, and the share
  /// of them occluders hide (0 when it has none).
  std::array<int32_t, kBodyPartCount> part_pixels{};
  std::array<float, kBodyPartCount> part_occluded{};
};

/// Values of SimulatedFrame::occlusion_mask.
inline constexpr uint8_t kMaskNone = 0;
inline constexpr uint8_t kMaskVisible = 1;
inline constexpr uint8_t kMaskSelfOccluding = 2;
inline constexpr uint8_t kMaskOccluderBase = 3;

/// Why a joint is or is not seen, decided at the joint's pixel in this order: outside the image
/// or behind the camera is kOutOfView; the body's own surface (occluders aside) more than
/// kVisibleSurfaceDepthM in front of the joint is kSelf, even when an occluder hides it too; an
/// occluder in front of it is kOccluder, also where the body alone shows nothing at the pixel;
/// the body seen there is kVisible; nothing at all there is kOutOfView.
enum class JointOcclusion : uint8_t {
  kVisible = 0,    ///< its body part's surface is seen at its pixel
  kOccluder = 1,   ///< an occluder hides it
  kSelf = 2,       ///< the body's own surface lies more than kVisibleSurfaceDepthM in front
  kOutOfView = 3,  ///< behind the camera, outside the image, or nothing at its pixel
};
/// "visible", "occluder", "self", "out_of_view".
const char* JointOcclusionName(JointOcclusion o);

/// The depth image an estimator reads from a simulated frame: its noisy depth (0 where
/// invalid), its body-part labels and its camera.
DepthImage ToDepthImage(const SimulatedFrame& frame);

/// How far in front of a joint the visible surface may lie: the largest body radius.
inline constexpr double kVisibleSurfaceDepthM = 0.15;

/// Options of a simulation.
struct SimulationOptions {
  int threads = 0;               ///< 0 = DefaultThreadCount()
  std::optional<uint64_t> seed;  ///< overrides the scenario's seed
  RendererBackend backend = RendererBackend::kEmbree;
};

/// The bytes of frame buffers a pixel of a sensor takes while its frame is made (a high
/// estimate: geometry frame, ToF buffers, frame record).
inline constexpr uint64_t kFrameBytesPerPixel = 64;

/// Refuses a scenario whose sensors cannot run in `available` bytes (0 = unknown: passes): a
/// sensor needs kFrameBytesPerPixel x pixels x its motion-blur `subframes` x (threads + 2)
/// frames in flight. The error names the scenario's source, the sensor, the estimate and the
/// limit. Simulation::Create applies it with the machine's MemAvailable (/proc/meminfo).
Status CheckFrameMemory(const Scenario& scenario, const std::vector<SensorPreset>& presets,
                        const std::vector<int>& subframes, int threads, uint64_t available);

/// A scenario ready to render.
class Simulation {
 public:
  /// Loads bodies, clips (retargeted at the sequence rate), presets and occluders. Errors name
  /// the scenario file and the key or file at fault.
  static StatusOr<std::unique_ptr<Simulation>> Create(const Scenario& scenario,
                                                      const SimulationOptions& options = {});
  ~Simulation();
  Simulation(const Simulation&) = delete;
  Simulation& operator=(const Simulation&) = delete;

  const Scenario& scenario() const;
  uint64_t seed() const;
  const std::vector<SequenceSpec>& sequences() const;
  /// The sensor preset (with the scenario's overrides and noise switches) of a sequence.
  const SensorPreset& preset(int sequence) const;
  /// The static occluders of a sequence (the scenario's, plus generated ones), world frame. The
  /// occluder an occlusion block places in each frame is not among them.
  const std::vector<TriangleMesh>& occluders(int sequence) const;

  /// Renders frame `frame` of sequence `sequence` with the sensor on its trajectory.
  StatusOr<SimulatedFrame> RenderFrame(int sequence, int frame);
  /// Renders sequence `sequence` at any time (clamped to the clip) with the sensor at `pose`
  /// (nullptr = on its trajectory). `noise_index` selects the noise stream (use the frame index).
  StatusOr<SimulatedFrame> RenderAt(int sequence, double time_s, const CameraPose* pose,
                                    int noise_index);
  /// RenderFrame() and RenderAt() into a caller-owned frame whose buffers are reused: a frame
  /// loop then allocates nothing.
  Status RenderFrameInto(int sequence, int frame, SimulatedFrame* out);
  Status RenderAtInto(int sequence, double time_s, const CameraPose* pose, int noise_index,
                      SimulatedFrame* out);
  /// The ground-truth joints (world metres) of a sequence at a time (clamped to the clip), as
  /// a frame rendered at that truth instant reports them; nothing is rendered.
  StatusOr<JointPositions15> JointsAt(int sequence, double time_s) const;
  /// The posed body mesh (world metres, with body parts) of a sequence at a time.
  StatusOr<TriangleMesh> PosedBody(int sequence, double time_s) const;

 private:
  struct Impl;
  explicit Simulation(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace posecast
