// Private: the pixel rectangles and per-pixel tests of an adaptive exposure (which pixels can see
// the body, which change during the exposure, which need every sample).
#pragma once

#include <Eigen/Core>

#include "embree_trace.h"
#include "posecast/renderer/renderer.h"

namespace posecast {

/// A pixel rectangle [x0, x1) x [y0, y1); empty when x0 >= x1 or y0 >= y1.
struct PixelRect {
  int x0 = 0, y0 = 0, x1 = 0, y1 = 0;
  bool Contains(int x, int y) const { return x >= x0 && x < x1 && y >= y0 && y < y1; }
};

/// grows `box` (u0, v0, u1, v1) by the projections of `points` (3 x N, world) through `camera`;
/// false when a point lies behind the camera
bool Project(const Eigen::Ref<const Eigen::Matrix3Xf>& points, const Camera& camera,
             Eigen::Vector4f* box);

/// the pixels [floor(u0) - margin, ceil(u1) + 1 + margin) x ... of the image box (u0, v0, u1, v1),
/// clipped to the image; empty for an empty box
PixelRect ToPixels(const Eigen::Vector4f& box, const CameraIntrinsics& k, int margin);

/// the pixels where the scene can change during the exposure, grown by `margin`: every
/// instant's body through that instant's camera and, when the sensor moves, the occluders'
/// bounding-box corners too; the whole image when something lies behind a camera
PixelRect MotionRect(const ExposureRequest& r, const Eigen::Matrix3Xf& occluder_corners,
                     int margin);

/// the smallest rectangle holding both (an empty one holds nothing)
PixelRect Union(const PixelRect& a, const PixelRect& b);

/// `a` inside the image
PixelRect Clip(const PixelRect& a, const CameraIntrinsics& k);

/// the pixels that can see `points` (3 x N, world; their convex hull) through `camera`, grown by
/// `margin`: the whole image when a point lies behind the camera, empty without points
PixelRect ProjectionRect(const Eigen::Ref<const Eigen::Matrix3Xf>& points, const Camera& camera,
                         int margin);

/// traces `pass` only over the tiles meeting `rect`
void SetRect(const PixelRect& rect, PixelPass* pass);

/// whether a 3x3 neighbour of pixel (x, y) inside `rect` hit something else or lies more than
/// `threshold` away in depth
bool EdgeAt(const GeometryFrame& g, const PixelRect& rect, int x, int y, float threshold);

/// whether pixel (x, y) needs every sample: an edge in its window at the middle instant or (with
/// `first` and `last`, traced over `motion`) at the exposure's first or last instant, or the
/// scene there differs between those instants as much
bool NeedsSamples(const GeometryFrame& c, const GeometryFrame* first, const GeometryFrame* last,
                  const PixelRect& motion, int x, int y, float threshold);

}  // namespace posecast
