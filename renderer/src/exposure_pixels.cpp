#include "exposure_pixels.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace posecast {

// grows `box` (u0, v0, u1, v1) by the projections of `points` (3 x N, world) through `camera`;
// false when a point lies behind the camera
bool Project(const Eigen::Ref<const Eigen::Matrix3Xf>& points, const Camera& camera,
             Eigen::Vector4f* box) {
  const CameraIntrinsics& k = camera.intrinsics;
  const Eigen::Matrix3f R = camera.pose.R.cast<float>();
  const Eigen::Vector3f c = camera.pose.centre.cast<float>();
  const float fx = static_cast<float>(k.fx), fy = static_cast<float>(k.fy);
  const float cx = static_cast<float>(k.cx), cy = static_cast<float>(k.cy);
  const float skew = static_cast<float>(k.skew);
  for (Eigen::Index i = 0; i < points.cols(); ++i) {
    const Eigen::Vector3f p = R * (points.col(i) - c);
    if (!(p.z() > 1e-3f)) return false;
    const float x = p.x() / p.z(), y = p.y() / p.z();
    const float u = fx * x + skew * y + cx, v = fy * y + cy;
    (*box)[0] = std::min((*box)[0], u), (*box)[1] = std::min((*box)[1], v);
    (*box)[2] = std::max((*box)[2], u), (*box)[3] = std::max((*box)[3], v);
  }
  return true;
}

// the pixels [floor(u0) - margin, ceil(u1) + 1 + margin) x ... of the image box (u0, v0, u1, v1),
// clipped to the image; empty for an empty box
PixelRect ToPixels(const Eigen::Vector4f& box, const CameraIntrinsics& k, int margin) {
  if (!(box[0] <= box[2])) return {};
  auto to_pixel = [](float x, int lo, int hi) {
    return static_cast<int>(std::clamp(x, static_cast<float>(lo), static_cast<float>(hi)));
  };
  return {to_pixel(std::floor(box[0]) - margin, 0, k.width),
          to_pixel(std::floor(box[1]) - margin, 0, k.height),
          to_pixel(std::ceil(box[2]) + 1 + margin, 0, k.width),
          to_pixel(std::ceil(box[3]) + 1 + margin, 0, k.height)};
}

// the pixels where the scene can change during the exposure, grown by `margin`: every
// instant's body through that instant's camera and, when the sensor moves, the occluders'
// bounding-box corners too; the whole image when something lies behind a camera
PixelRect MotionRect(const ExposureRequest& r, const Eigen::Matrix3Xf& occluder_corners,
                     int margin) {
  const CameraIntrinsics& k = r.centre_camera.intrinsics;
  const PixelRect all{0, 0, k.width, k.height};
  bool sensor_still = true;
  for (const Camera& cam : r.cameras)
    sensor_still = sensor_still && cam.pose.R == r.centre_camera.pose.R &&
                   cam.pose.centre == r.centre_camera.pose.centre;
  const float inf = std::numeric_limits<float>::infinity();
  Eigen::Vector4f box(inf, inf, -inf, -inf);
  for (int i = 0; i < r.instants(); ++i) {
    const TriangleMesh& body = *r.bodies[std::min<size_t>(i, r.bodies.size() - 1)];
    if (!Project(body.vertices, r.cameras[i], &box)) return all;
    if (!sensor_still && !Project(occluder_corners, r.cameras[i], &box)) return all;
  }
  if (r.centre_body && !Project(r.centre_body->vertices, r.centre_camera, &box)) return all;
  return ToPixels(box, k, margin);
}

PixelRect Union(const PixelRect& a, const PixelRect& b) {
  if (a.x0 >= a.x1 || a.y0 >= a.y1) return b;
  if (b.x0 >= b.x1 || b.y0 >= b.y1) return a;
  return {std::min(a.x0, b.x0), std::min(a.y0, b.y0), std::max(a.x1, b.x1), std::max(a.y1, b.y1)};
}

PixelRect Clip(const PixelRect& a, const CameraIntrinsics& k) {
  return {std::max(a.x0, 0), std::max(a.y0, 0), std::min(a.x1, k.width), std::min(a.y1, k.height)};
}

// the pixels that can see `points` (3 x N, world; their convex hull) through `camera`, grown by
// `margin`: the whole image when a point lies behind the camera, empty without points
PixelRect ProjectionRect(const Eigen::Ref<const Eigen::Matrix3Xf>& points, const Camera& camera,
                         int margin) {
  const CameraIntrinsics& k = camera.intrinsics;
  if (points.cols() == 0) return {};
  const float inf = std::numeric_limits<float>::infinity();
  Eigen::Vector4f box(inf, inf, -inf, -inf);
  if (!Project(points, camera, &box)) return {0, 0, k.width, k.height};
  return ToPixels(box, k, margin);
}

void SetRect(const PixelRect& rect, PixelPass* pass) {
  pass->x0 = rect.x0, pass->y0 = rect.y0, pass->x1 = rect.x1, pass->y1 = rect.y1;
}

// whether a 3x3 neighbour of pixel (x, y) inside `rect` hit something else or lies more than
// `threshold` away in depth
bool EdgeAt(const GeometryFrame& g, const PixelRect& rect, int x, int y, float threshold) {
  const size_t i = static_cast<size_t>(y) * g.width + x;
  const uint8_t kind = g.hit_kind[i];
  const float depth = g.depth_m[i];
  for (int ny = std::max(rect.y0, y - 1); ny <= std::min(rect.y1 - 1, y + 1); ++ny)
    for (int nx = std::max(rect.x0, x - 1); nx <= std::min(rect.x1 - 1, x + 1); ++nx) {
      const size_t j = static_cast<size_t>(ny) * g.width + nx;
      if (g.hit_kind[j] != kind) return true;
      if (kind && std::abs(g.depth_m[j] - depth) > threshold) return true;
    }
  return false;
}

// whether pixel (x, y) needs every sample: an edge in its window at the middle instant or (with
// `first` and `last`, traced over `motion`) at the exposure's first or last instant, or the
// scene there differs between those instants as much
bool NeedsSamples(const GeometryFrame& c, const GeometryFrame* first, const GeometryFrame* last,
                  const PixelRect& motion, int x, int y, float threshold) {
  if (EdgeAt(c, {0, 0, c.width, c.height}, x, y, threshold)) return true;
  const size_t i = static_cast<size_t>(y) * c.width + x;
  for (const GeometryFrame* g : {first, last}) {
    if (!g) continue;
    if (g->hit_kind[i] != c.hit_kind[i]) return true;
    if (c.hit_kind[i] && std::abs(g->range_m[i] - c.range_m[i]) > threshold) return true;
    if (EdgeAt(*g, motion, x, y, threshold)) return true;
  }
  return false;
}

}  // namespace posecast
