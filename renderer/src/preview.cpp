#include "posecast/renderer/preview.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "osmesa_context.h"

namespace posecast {
namespace {

// one colour per BodyPart value 1..14, chosen to be far apart (a widely used 20-colour set)
constexpr std::array<Rgb, kBodyPartCount> kPartColours = {{
    {0, 0, 0},        // none
    {230, 25, 75},    // torso: red
    {255, 225, 25},   // head: yellow
    {60, 180, 75},    // left shoulder: green
    {0, 130, 200},    // left upper arm: blue
    {245, 130, 48},   // left lower arm: orange
    {145, 30, 180},   // right shoulder: purple
    {70, 240, 240},   // right upper arm: cyan
    {240, 50, 230},   // right lower arm: magenta
    {210, 245, 60},   // left hip: lime
    {250, 190, 212},  // left upper leg: pink
    {0, 128, 128},    // left lower leg: teal
    {220, 190, 255},  // right hip: lavender
    {170, 110, 40},   // right upper leg: brown
    {255, 250, 200},  // right lower leg: beige
}};
constexpr Rgb kOccluderColour = {128, 128, 128};

Status CheckImage(const char* what, int width, int height, size_t values, int scale) {
  if (width <= 0 || height <= 0) {
    return InvalidArgumentError(std::string(what) + ": image size must be positive, got " +
                                std::to_string(width) + "x" + std::to_string(height));
  }
  if (values != static_cast<size_t>(width) * height) {
    return InvalidArgumentError(std::string(what) + ": expected " +
                                std::to_string(static_cast<size_t>(width) * height) +
                                " pixels for " + std::to_string(width) + "x" +
                                std::to_string(height) + ", got " + std::to_string(values));
  }
  if (scale < 1 || scale > 16) {
    return InvalidArgumentError(std::string(what) + ": 'scale' must be in [1, 16], got " +
                                std::to_string(scale));
  }
  return Status::Ok();
}

bool ValidDepth(float z) { return std::isfinite(z) && z > 0; }

bool IsRight(Joint j) {
  switch (j) {
    case Joint::kRightShoulder:
    case Joint::kRightElbow:
    case Joint::kRightWrist:
    case Joint::kRightHip:
    case Joint::kRightKnee:
    case Joint::kRightAnkle: return true;
    default: return false;
  }
}
bool IsLeft(Joint j) {
  switch (j) {
    case Joint::kLeftShoulder:
    case Joint::kLeftElbow:
    case Joint::kLeftWrist:
    case Joint::kLeftHip:
    case Joint::kLeftKnee:
    case Joint::kLeftAnkle: return true;
    default: return false;
  }
}

// Vertex and colour arrays of one GL draw call, in the observer's camera frame.
struct DrawList {
  std::vector<float> xyz;
  std::vector<uint8_t> rgba;
  void Add(const Eigen::Vector3d& p, const Rgb& c) {
    xyz.insert(xyz.end(),
               {static_cast<float>(p.x()), static_cast<float>(p.y()), static_cast<float>(p.z())});
    rgba.insert(rgba.end(), {c[0], c[1], c[2], 255});
  }
  void Draw(const osmesa::GlApi& gl, GLenum mode) const {
    if (xyz.empty()) return;
    gl.glVertexPointer(3, GL_FLOAT, 0, xyz.data());
    gl.glColorPointer(4, GL_UNSIGNED_BYTE, 0, rgba.data());
    gl.glDrawArrays(mode, 0, static_cast<GLsizei>(xyz.size() / 3));
  }
};

// depth to turbo: near = 0.95 (red), far = 0.1 (blue), keeping clear of turbo's near-black
// ends so that black only ever means "no depth"
Rgb DepthColour(double z, double near_m, double far_m) {
  const double s = std::clamp((z - near_m) / (far_m - near_m), 0.0, 1.0);
  return TurboColour(0.95 - 0.85 * s);
}

}  // namespace

Rgb TurboColour(double t) {
  t = std::clamp(std::isfinite(t) ? t : 0.0, 0.0, 1.0);
  // the sixth-order polynomial fit published with the colormap
  const double r =
      0.13572138 +
      t * (4.61539260 +
           t * (-42.66032258 + t * (132.13108234 + t * (-152.94239396 + t * 59.28637943))));
  const double g =
      0.09140261 +
      t * (2.19418839 + t * (4.84296658 + t * (-14.18503333 + t * (4.27729857 + t * 2.82956604))));
  const double b =
      0.10667330 +
      t * (12.64194608 +
           t * (-60.58204836 + t * (110.36276771 + t * (-89.90310912 + t * 27.34824973))));
  auto byte = [](double x) {
    return static_cast<uint8_t>(std::lround(255.0 * std::clamp(x, 0.0, 1.0)));
  };
  return {byte(r), byte(g), byte(b)};
}

Rgb LabelColour(uint8_t label) {
  if (label == kOccluderLabel) return kOccluderColour;
  if (label < kBodyPartCount) return kPartColours[label];
  return {0, 0, 0};
}

std::vector<uint8_t> PreviewLabels(const GeometryFrame& frame) {
  std::vector<uint8_t> labels(frame.pixel_count(), 0);
  for (size_t i = 0; i < labels.size() && i < frame.hit_kind.size(); ++i) {
    if (frame.hit_kind[i] == static_cast<uint8_t>(HitKind::kOccluder)) {
      labels[i] = kOccluderLabel;
    } else if (frame.hit_kind[i] == static_cast<uint8_t>(HitKind::kBody) &&
               i < frame.body_part.size()) {
      labels[i] = frame.body_part[i];
    }
  }
  return labels;
}

StatusOr<RgbImage> DepthPreview(int width, int height, const std::vector<float>& depth_m,
                                double near_m, double far_m, int scale) {
  POSECAST_RETURN_IF_ERROR(CheckImage("depth preview", width, height, depth_m.size(), scale));
  if (!(far_m > near_m) || !std::isfinite(near_m) || !std::isfinite(far_m)) {
    return InvalidArgumentError("depth preview: the colour range must have far_m > near_m, got " +
                                std::to_string(near_m) + " .. " + std::to_string(far_m));
  }
  RgbImage image(width, height);
  for (size_t i = 0; i < depth_m.size(); ++i) {
    if (!ValidDepth(depth_m[i])) continue;
    const Rgb c = DepthColour(depth_m[i], near_m, far_m);
    std::copy(c.begin(), c.end(), image.rgb.begin() + 3 * i);
  }
  return ScaleNearest(image, scale);
}

StatusOr<RgbImage> BodyPartPreview(int width, int height, const std::vector<uint8_t>& labels,
                                   int scale) {
  POSECAST_RETURN_IF_ERROR(CheckImage("body-part preview", width, height, labels.size(), scale));
  RgbImage image(width, height);
  for (size_t i = 0; i < labels.size(); ++i) {
    const Rgb c = LabelColour(labels[i]);
    std::copy(c.begin(), c.end(), image.rgb.begin() + 3 * i);
  }
  return ScaleNearest(image, scale);
}

StatusOr<RgbImage> PointCloudView(int width, int height, const std::vector<float>& depth_m,
                                  const Camera& sensor,
                                  const std::vector<Eigen::Vector3d>& joints_world,
                                  const Camera& observer, const PointCloudViewOptions& options) {
  POSECAST_RETURN_IF_ERROR(CheckImage("point-cloud view", width, height, depth_m.size(), 1));
  POSECAST_RETURN_IF_ERROR(sensor.intrinsics.Validate().WithContext("point-cloud view: sensor"));
  POSECAST_RETURN_IF_ERROR(
      observer.intrinsics.Validate().WithContext("point-cloud view: observer"));
  if (sensor.intrinsics.width != width || sensor.intrinsics.height != height) {
    return InvalidArgumentError("point-cloud view: the depth image is " + std::to_string(width) +
                                "x" + std::to_string(height) + " but the sensor camera is " +
                                std::to_string(sensor.intrinsics.width) + "x" +
                                std::to_string(sensor.intrinsics.height));
  }
  if (!joints_world.empty() && joints_world.size() != static_cast<size_t>(kJointCount)) {
    return InvalidArgumentError("point-cloud view: expected 15 joints in ITOP order or none, got " +
                                std::to_string(joints_world.size()));
  }

  // points in the world, and the range that colours them
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (float z : depth_m) {
    if (!ValidDepth(z)) continue;
    lo = std::min<double>(lo, z);
    hi = std::max<double>(hi, z);
  }
  if (options.far_m > options.near_m) {
    lo = options.near_m;
    hi = options.far_m;
  }
  if (!(hi > lo)) hi = lo + 1;
  const CameraPose& eye = observer.pose;
  DrawList points, floor, bones, joints;
  Eigen::Vector2d xy_min(std::numeric_limits<double>::infinity(),
                         std::numeric_limits<double>::infinity());
  Eigen::Vector2d xy_max = -xy_min;
  for (int v = 0; v < height; ++v) {
    for (int u = 0; u < width; ++u) {
      const float z = depth_m[static_cast<size_t>(v) * width + u];
      if (!ValidDepth(z)) continue;
      const Eigen::Vector3d world =
          sensor.pose.CameraToWorld(sensor.intrinsics.Unproject(u, v) * static_cast<double>(z));
      xy_min = xy_min.cwiseMin(world.head<2>());
      xy_max = xy_max.cwiseMax(world.head<2>());
      points.Add(eye.WorldToCamera(world), DepthColour(z, lo, hi));
    }
  }
  for (const auto& [a, b] : kSkeletonBones) {
    const Rgb c = IsRight(a) || IsRight(b) ? kRightBoneColour
                  : IsLeft(a) || IsLeft(b) ? kLeftBoneColour
                                           : kCentreBoneColour;
    if (joints_world.empty()) break;
    bones.Add(eye.WorldToCamera(joints_world[static_cast<int>(a)]), c);
    bones.Add(eye.WorldToCamera(joints_world[static_cast<int>(b)]), c);
  }
  for (const Eigen::Vector3d& j : joints_world) {
    joints.Add(eye.WorldToCamera(j), kCentreBoneColour);
    xy_min = xy_min.cwiseMin(j.head<2>());
    xy_max = xy_max.cwiseMax(j.head<2>());
  }
  if (options.draw_floor && options.grid_step_m > 0) {
    if (!(xy_max.x() >= xy_min.x())) {
      xy_min = Eigen::Vector2d(-2, -2);
      xy_max = Eigen::Vector2d(2, 2);
    }
    // a grid a step wider than the content, at most 200 lines a side
    const double step = std::max(options.grid_step_m, (xy_max - xy_min).maxCoeff() / 200);
    const Eigen::Vector2d lo_xy = ((xy_min.array() / step).floor() - 1) * step;
    const Eigen::Vector2d hi_xy = ((xy_max.array() / step).ceil() + 1) * step;
    for (double x = lo_xy.x(); x <= hi_xy.x() + 1e-9; x += step) {
      floor.Add(eye.WorldToCamera({x, lo_xy.y(), 0}), kFloorGridColour);
      floor.Add(eye.WorldToCamera({x, hi_xy.y(), 0}), kFloorGridColour);
    }
    for (double y = lo_xy.y(); y <= hi_xy.y() + 1e-9; y += step) {
      floor.Add(eye.WorldToCamera({lo_xy.x(), y, 0}), kFloorGridColour);
      floor.Add(eye.WorldToCamera({hi_xy.x(), y, 0}), kFloorGridColour);
    }
  }

  POSECAST_ASSIGN_OR_RETURN(std::unique_ptr<osmesa::OffscreenContext> context,
                            osmesa::OffscreenContext::Create());
  const CameraIntrinsics& k = observer.intrinsics;
  const Rgb& bg = options.background;
  POSECAST_RETURN_IF_ERROR(
      context->Begin(k.width, k.height, {bg[0] / 255.f, bg[1] / 255.f, bg[2] / 255.f, 1.f}));
  const osmesa::GlApi& gl = context->gl();
  const std::array<double, 16> projection = osmesa::ReversedZProjection(k, 1e-3);
  gl.glMatrixMode(GL_PROJECTION);
  gl.glLoadMatrixd(projection.data());
  gl.glMatrixMode(GL_MODELVIEW);
  gl.glLoadIdentity();
  gl.glEnableClientState(GL_VERTEX_ARRAY);
  gl.glEnableClientState(GL_COLOR_ARRAY);
  gl.glLineWidth(1);
  floor.Draw(gl, GL_LINES);
  gl.glPointSize(options.point_size_px);
  points.Draw(gl, GL_POINTS);
  // the skeleton stays visible inside the cloud
  gl.glDisable(GL_DEPTH_TEST);
  gl.glLineWidth(options.bone_width_px);
  bones.Draw(gl, GL_LINES);
  gl.glPointSize(2 * options.bone_width_px);
  joints.Draw(gl, GL_POINTS);
  gl.glDisableClientState(GL_COLOR_ARRAY);
  gl.glDisableClientState(GL_VERTEX_ARRAY);
  const std::vector<uint8_t> rgba = context->ReadRgbaTopDown();
  const GLenum error = gl.glGetError();
  context->End();
  if (error != GL_NO_ERROR) {
    return InternalError("point-cloud view: OpenGL error " + std::to_string(error));
  }
  RgbImage image(k.width, k.height);
  for (size_t i = 0; i < image.pixel_count(); ++i) {
    std::copy_n(&rgba[4 * i], 3, &image.rgb[3 * i]);
  }
  return image;
}

Camera OrbitObserver(const Eigen::Vector3d& target, double distance_m, double azimuth_deg,
                     double elevation_deg, int width, int height, double fov_x_deg) {
  const double az = azimuth_deg * M_PI / 180, el = elevation_deg * M_PI / 180;
  const Eigen::Vector3d offset(std::sin(az) * std::cos(el), -std::cos(az) * std::cos(el),
                               std::sin(el));
  Camera camera;
  // square pixels: the vertical field of view follows from the horizontal one
  const double fx = 0.5 * width / std::tan(0.5 * fov_x_deg * M_PI / 180);
  const double fov_y_deg = 2 * std::atan(0.5 * height / fx) * 180 / M_PI;
  camera.intrinsics = CameraIntrinsics::FromFov(width, height, fov_x_deg, fov_y_deg);
  camera.pose = CameraPose::LookAt(target + distance_m * offset, target);
  return camera;
}

RgbImage ScaleNearest(const RgbImage& image, int factor) {
  POSECAST_CHECK(factor >= 1);
  if (factor == 1) return image;
  RgbImage out(image.width * factor, image.height * factor);
  for (int r = 0; r < out.height; ++r) {
    for (int c = 0; c < out.width; ++c) {
      std::copy_n(image.at(c / factor, r / factor), 3, out.at(c, r));
    }
  }
  return out;
}

RgbImage Montage(const std::vector<RgbImage>& tiles, int margin_px, const Rgb& background) {
  margin_px = std::max(0, margin_px);
  int width = margin_px, height = 0;
  for (const RgbImage& t : tiles) {
    width += t.width + margin_px;
    height = std::max(height, t.height);
  }
  RgbImage out(width, height + 2 * margin_px, background[0], background[1], background[2]);
  int x = margin_px;
  for (const RgbImage& t : tiles) {
    for (int r = 0; r < t.height; ++r) {
      std::copy_n(t.at(0, r), 3 * static_cast<size_t>(t.width), out.at(x, margin_px + r));
    }
    x += t.width + margin_px;
  }
  return out;
}

}  // namespace posecast
