// Private: the ray work of the Embree backend on a committed scene. Primary rays go in 4x2
// packets (rtcIntersect8); every result is written to memory owned by its pixel or sample, so
// frames do not depend on the thread schedule.
#pragma once

#include <cstdint>
#include <vector>

#include <embree3/rtcore.h>

#include "posecast/renderer/renderer.h"

namespace posecast {

/// What an Embree geometry id stands for.
struct GeometryTag {
  HitKind kind = HitKind::kNothing;
  uint16_t occluder_index = 0;
};

/// The scene as the tracer reads it.
struct EmbreeScene {
  RTCScene scene = nullptr;
  const std::vector<GeometryTag>* tags = nullptr;
  const std::vector<uint8_t>* body_part = nullptr;      ///< per body vertex
  const std::vector<uint32_t>* body_indices = nullptr;  ///< 3 per body triangle

  GeometryTag TagOf(unsigned geom_id) const {
    return geom_id < tags->size() ? (*tags)[geom_id] : GeometryTag{};
  }
  /// The part of the hit triangle's vertex with the largest barycentric weight.
  uint8_t PartAt(unsigned prim, float u, float v) const;
};

/// One ray per pixel of `scene` through (x + du, y + dv) of `camera`, into `frame`.
struct PixelPass {
  const EmbreeScene* scene = nullptr;
  const Camera* camera = nullptr;
  double du = 0, dv = 0;
  GeometryFrame* frame = nullptr;
  /// Only the tiles meeting the pixel rectangle [x0, x1) x [y0, y1); the default is all.
  int x0 = 0, y0 = 0, x1 = 1 << 30, y1 = 1 << 30;
  /// False: only range_m, depth_m and hit_kind are written (the frame's other fields stay).
  bool labels = true;
};

/// Sizes a frame and clears it to "no hit", reusing its buffers.
void ResetGeometryFrame(int width, int height, GeometryFrame* frame);

/// Traces every pass over 8x8-pixel tiles on `threads` workers (0 = default); the frames must
/// have been reset to the camera's size.
void TracePixelPasses(const std::vector<PixelPass>& passes, int threads);

/// Fills out->samples of the pixels in `pixels`, N = samples_per_pixel each, at
/// out->first[pixel]: sample j at stratum j % S^2 and instant k = ExposureSampleInstant(j, S, K),
/// traced in scenes[k] with request.cameras[k]. A sample at the centre of its pixel, in
/// `centre_scene` seen by the centre camera, copies the pixel's ray of out->centre (the same ray).
void TraceExposureSamples(const std::vector<const EmbreeScene*>& scenes,
                          const EmbreeScene* centre_scene, const ExposureRequest& request,
                          const std::vector<uint32_t>& pixels, int samples_per_pixel,
                          ExposureFrame* out);

/// Body pixels of `frame` plus its occluder pixels behind which the body lies: the body pixels of
/// a render without occluders. Follows each occluder pixel's ray past its occluders.
/// Only the pixels of [x0, x1) x [y0, y1) can see the body.
size_t CountBodyPixelsAlone(const EmbreeScene& scene, const Camera& camera,
                            const GeometryFrame& frame, int x0, int y0, int x1, int y1,
                            int threads);

}  // namespace posecast
