// Preview images for people: coloured depth, body-part labels, a 3D view of the point cloud
// with the ground-truth skeleton, and a montage that puts several side by side.
//
// Inputs are plain per-pixel arrays (row-major, i = row * width + col, row 0 at the top), so the
// same functions serve ideal GeometryFrames and noisy sensor frames. Small sensor images are
// enlarged by an integer `scale` with nearest-neighbour sampling (a 176 x 144 frame at scale 3
// is 528 x 432).
#pragma once

#include <array>
#include <cstdint>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "posecast/core/camera.h"
#include "posecast/core/joints.h"
#include "posecast/core/status.h"
#include "posecast/renderer/png_io.h"
#include "posecast/renderer/renderer.h"

namespace posecast {

using Rgb = std::array<uint8_t, 3>;

/// Label value of an occluder pixel in preview label images; 0 is none, 1..14 are BodyPart
/// values.
inline constexpr uint8_t kOccluderLabel = 255;

/// The 14 bones drawn between the 15 ITOP joints: head-neck, neck-shoulders, shoulder-elbow-
/// wrist, neck-hip centre, hip centre-hips, hip-knee-ankle.
inline constexpr std::array<std::pair<Joint, Joint>, 14> kSkeletonBones = {{
    {Joint::kHead, Joint::kNeck},
    {Joint::kNeck, Joint::kRightShoulder},
    {Joint::kNeck, Joint::kLeftShoulder},
    {Joint::kRightShoulder, Joint::kRightElbow},
    {Joint::kRightElbow, Joint::kRightWrist},
    {Joint::kLeftShoulder, Joint::kLeftElbow},
    {Joint::kLeftElbow, Joint::kLeftWrist},
    {Joint::kNeck, Joint::kHipCentre},
    {Joint::kHipCentre, Joint::kRightHip},
    {Joint::kHipCentre, Joint::kLeftHip},
    {Joint::kRightHip, Joint::kRightKnee},
    {Joint::kRightKnee, Joint::kRightAnkle},
    {Joint::kLeftHip, Joint::kLeftKnee},
    {Joint::kLeftKnee, Joint::kLeftAnkle},
}};

/// The turbo colormap (Mikhailov 2019) at t in [0, 1], from dark blue (0) to dark red (1),
/// by its published polynomial fit; t is clamped.
Rgb TurboColour(double t);

/// The fixed colour of a label: a distinct colour per BodyPart value 1..14, black for 0 (none),
/// grey for kOccluderLabel, black for any other value.
Rgb LabelColour(uint8_t label);
/// Colour of bones on the body's right side, left side and centre line in PointCloudView.
inline constexpr Rgb kRightBoneColour = {255, 0, 255};
inline constexpr Rgb kLeftBoneColour = {0, 255, 255};
inline constexpr Rgb kCentreBoneColour = {255, 255, 255};
/// Colour of the floor grid lines in PointCloudView.
inline constexpr Rgb kFloorGridColour = {90, 90, 90};

/// Preview labels of a rendered frame: the body part on body pixels, kOccluderLabel on occluder
/// pixels, 0 elsewhere.
std::vector<uint8_t> PreviewLabels(const GeometryFrame& frame);

/// Coloured depth: turbo over [near_m, far_m] with near red and far blue (turbo 0.95 .. 0.1, so
/// no valid depth is near-black), black where depth is
/// 0 or not finite. Fails when the array size is not width * height, the range is empty or
/// scale is not in [1, 16].
StatusOr<RgbImage> DepthPreview(int width, int height, const std::vector<float>& depth_m,
                                double near_m, double far_m, int scale = 3);

/// Body-part image: LabelColour of each label (see PreviewLabels), enlarged by `scale`.
StatusOr<RgbImage> BodyPartPreview(int width, int height, const std::vector<uint8_t>& labels,
                                   int scale = 3);

/// Options of PointCloudView.
struct PointCloudViewOptions {
  /// Depth range that maps to the turbo colours of the points; 0, 0 = the data's range.
  double near_m = 0, far_m = 0;
  float point_size_px = 2;   ///< side of each point's square, pixels
  float bone_width_px = 3;   ///< width of bone lines, pixels
  bool draw_floor = true;    ///< a grid on the world floor z = 0
  double grid_step_m = 0.5;  ///< spacing of the floor grid, metres
  Rgb background = {20, 20, 28};
};

/// A 3D view from `observer` of the points unprojected from a depth image taken by `sensor`
/// (depth_m is camera-frame z in metres, 0 = none; points are X = R^T z K^-1 (u, v, 1) + C in
/// the world frame, Eq. 2.9 inverted), coloured by depth, with the skeleton's bones drawn over
/// them (joints_world: 15 world positions in ITOP order, metres, or empty for none) and a floor
/// grid. Rendered with OSMesa at the observer's image size. Fails when sizes disagree, a camera
/// is invalid or no OSMesa context can be created.
StatusOr<RgbImage> PointCloudView(int width, int height, const std::vector<float>& depth_m,
                                  const Camera& sensor,
                                  const std::vector<Eigen::Vector3d>& joints_world,
                                  const Camera& observer,
                                  const PointCloudViewOptions& options = {});

/// An observer camera of width x height pixels and horizontal field of view fov_x_deg that
/// looks at `target` (world, metres) from `distance_m` away and `elevation_deg` above the
/// horizontal. Azimuth 0 places it on the -Y side of the target (looking along +Y, like a
/// sensor facing a body); positive azimuth turns it counter-clockwise about world Z (90 = on the
/// +X side).
Camera OrbitObserver(const Eigen::Vector3d& target, double distance_m, double azimuth_deg,
                     double elevation_deg, int width = 640, int height = 480,
                     double fov_x_deg = 50);

/// The image enlarged `factor` times with nearest-neighbour sampling (factor >= 1).
RgbImage ScaleNearest(const RgbImage& image, int factor);

/// Tiles images left to right with `margin_px` pixels of `background` around and between them,
/// top-aligned; the result is as tall as the tallest tile plus margins.
RgbImage Montage(const std::vector<RgbImage>& tiles, int margin_px = 4,
                 const Rgb& background = {40, 40, 40});

}  // namespace posecast
