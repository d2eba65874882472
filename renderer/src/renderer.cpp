// The front door: backend names, dispatch, and the generic sub-pixel sampling.
#include "posecast/renderer/renderer.h"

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

}  // namespace posecast
