// The front door: backend names, dispatch, and the generic sub-pixel sampling.
#include "posecast/renderer/renderer.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "embree_renderer.h"

#if __has_include("osmesa_renderer.h")
#include "osmesa_renderer.h"
#else
namespace posecast {
StatusOr<std::unique_ptr<DepthRenderer>> CreateOsMesaRenderer();
}  // namespace posecast
#define POSECAST_OSMESA_FALLBACK 1
#endif

namespace posecast {

#ifdef POSECAST_OSMESA_FALLBACK
// used only while the OSMesa backend's sources are absent from the build
__attribute__((weak)) StatusOr<std::unique_ptr<DepthRenderer>> CreateOsMesaRenderer() {
  return UnsupportedError("OSMesa backend not built");
}
#endif

const char* RendererBackendName(RendererBackend backend) {
  switch (backend) {
    case RendererBackend::kEmbree: return "embree";
    case RendererBackend::kOsMesa: return "osmesa";
  }
  return "unknown";
}

StatusOr<std::unique_ptr<DepthRenderer>> CreateRenderer(RendererBackend backend) {
  switch (backend) {
    case RendererBackend::kEmbree: return CreateEmbreeRenderer();
    case RendererBackend::kOsMesa: return CreateOsMesaRenderer();
  }
  return InvalidArgumentError("unknown renderer backend " +
                              std::to_string(static_cast<int>(backend)));
}

StatusOr<std::vector<GeometryFrame>> DepthRenderer::RenderSubsamples(const Camera& camera,
                                                                     const RenderOptions& options) {
  const int n = options.subsamples;
  if (n < 1 || n > 16)
    return InvalidArgumentError("'subsamples' must be in [1, 16], got " + std::to_string(n));
  std::vector<GeometryFrame> frames;
  frames.reserve(static_cast<size_t>(n) * n);
  RenderOptions one = options;
  one.subsamples = 1;
  for (int sy = 0; sy < n; ++sy) {
    for (int sx = 0; sx < n; ++sx) {
      // a ray through u + du is the centre ray of a camera whose principal point moved by -du
      Camera shifted = camera;
      shifted.intrinsics.cx -= SubsampleOffset(sx, n);
      shifted.intrinsics.cy -= SubsampleOffset(sy, n);
      POSECAST_ASSIGN_OR_RETURN(GeometryFrame frame, Render(shifted, one));
      frames.push_back(std::move(frame));
    }
  }
  return frames;
}

Status DepthRenderer::RenderInto(const Camera& camera, const RenderOptions& options,
                                 GeometryFrame* frame) {
  POSECAST_CHECK(frame != nullptr);
  POSECAST_ASSIGN_OR_RETURN(*frame, Render(camera, options));
  return Status::Ok();
}

Status DepthRenderer::RenderSubsamplesInto(const Camera& camera, const RenderOptions& options,
                                           std::vector<GeometryFrame>* frames) {
  POSECAST_CHECK(frames != nullptr);
  POSECAST_ASSIGN_OR_RETURN(*frames, RenderSubsamples(camera, options));
  return Status::Ok();
}

int ExposureSampleInstant(int j, int subsamples, int instants) {
  const int s = subsamples, s2 = s * s, k = instants;
  const int repeats = (k + s2 - 1) / s2;
  const int sx = j % s2 % s, sy = j % s2 / s, r = j / s2;
  // the centre stratum (s / 2, s / 2) of repeat 0 lands on instant k / 2
  const int shift = ((k / 2 - 2 * (s / 2)) % k + k) % k;
  return (sx + sy + shift + r * k / repeats) % k;
}

Status ExposureRequest::Validate() const {
  if (cameras.empty() || cameras.size() > 16)
    return InvalidArgumentError("exposure: expected 1 to 16 instants (cameras), got " +
                                std::to_string(cameras.size()));
  if (bodies.size() != 1 && bodies.size() != cameras.size())
    return InvalidArgumentError("exposure: expected 1 body or one per instant (" +
                                std::to_string(cameras.size()) + "), got " +
                                std::to_string(bodies.size()));
  for (size_t k = 0; k < bodies.size() + 1; ++k) {
    const TriangleMesh* b = k < bodies.size() ? bodies[k] : centre_body;
    if (k == bodies.size() && !b) break;
    if (!b) return InvalidArgumentError("exposure: body " + std::to_string(k) + " is missing");
    if (b->vertex_count() != bodies[0]->vertex_count() ||
        b->triangle_count() != bodies[0]->triangle_count())
      return InvalidArgumentError(
          "exposure: " +
          (k < bodies.size() ? "body " + std::to_string(k) : std::string("the centre body")) +
          " has " + std::to_string(b->vertex_count()) + " vertices and " +
          std::to_string(b->triangle_count()) + " triangles, expected body 0's " +
          std::to_string(bodies[0]->vertex_count()) + " and " +
          std::to_string(bodies[0]->triangle_count()));
  }
  POSECAST_RETURN_IF_ERROR(centre_camera.intrinsics.Validate());
  for (const Camera& c : cameras) {
    const CameraIntrinsics& a = c.intrinsics;
    const CameraIntrinsics& b = centre_camera.intrinsics;
    if (a.width != b.width || a.height != b.height || a.fx != b.fx || a.fy != b.fy ||
        a.cx != b.cx || a.cy != b.cy || a.skew != b.skew)
      return InvalidArgumentError(
          "exposure: every instant's camera must have the centre camera's intrinsics");
  }
  if (subsamples < 1 || subsamples > 16)
    return InvalidArgumentError("exposure: 'subsamples' must be in [1, 16], got " +
                                std::to_string(subsamples));
  if (!(edge_threshold_m > 0) || !std::isfinite(edge_threshold_m))
    return InvalidArgumentError("exposure: 'edge_threshold_m' must be a finite number > 0, got " +
                                std::to_string(edge_threshold_m));
  return Status::Ok();
}

Status DepthRenderer::RenderExposure(const ExposureRequest& request, ExposureFrame* out) {
  POSECAST_CHECK(out != nullptr);
  POSECAST_RETURN_IF_ERROR(request.Validate());
  const int s = request.subsamples, k = request.instants();
  const int n = request.samples_per_pixel();
  const auto& bodies = request.bodies;
  RenderOptions options;
  options.threads = request.threads;
  options.subsamples = s;
  std::vector<std::vector<GeometryFrame>> frames(k);
  for (int i = 0; i < k; ++i) {
    POSECAST_RETURN_IF_ERROR(SetBody(*bodies[std::min<size_t>(i, bodies.size() - 1)]));
    POSECAST_RETURN_IF_ERROR(RenderSubsamplesInto(request.cameras[i], options, &frames[i]));
  }
  const TriangleMesh* centre = request.centre_body
                                   ? request.centre_body
                                   : bodies[std::min<size_t>(k / 2, bodies.size() - 1)];
  POSECAST_RETURN_IF_ERROR(SetBody(*centre));
  options.subsamples = 1;
  POSECAST_RETURN_IF_ERROR(RenderInto(request.centre_camera, options, &out->centre));
  const size_t pixels = out->pixel_count();
  out->first.resize(pixels + 1);
  out->samples.resize(pixels * n);
  for (size_t i = 0; i <= pixels; ++i) out->first[i] = static_cast<uint32_t>(i * n);
  for (size_t i = 0; i < pixels; ++i)
    for (int j = 0; j < n; ++j)
      out->samples[i * n + j] = SampleOf(frames[ExposureSampleInstant(j, s, k)][j % (s * s)], i);
  out->supersampled_pixels = pixels;
  out->body_pixels_alone = ExposureFrame::kUnknownCount;
  return Status::Ok();
}

}  // namespace posecast
