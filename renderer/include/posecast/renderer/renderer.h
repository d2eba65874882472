// The renderer's front door: ideal (noise-free) per-pixel geometry of a scene seen by a camera.
//
// Two backends implement it: Embree ray casting (the default, exact, used for datasets) and
// OSMesa rasterisation (headless OpenGL, used to cross-check Embree and to draw previews).
// CreateRenderer checks inputs and dispatches; one test suite runs over both backends.
//
// Buffers are row-major, i = row * width + col, row 0 at the top of the image. Distances are
// metres. Camera frame: x right, y down, z forward (see posecast/core/camera.h).
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "posecast/core/camera.h"
#include "posecast/core/status.h"
#include "posecast/core/triangle_mesh.h"

namespace posecast {

/// What a pixel's ray hit first.
enum class HitKind : uint8_t { kNothing = 0, kBody = 1, kOccluder = 2 };

/// Per-pixel ideal geometry of one rendered frame.
struct GeometryFrame {
  int width = 0, height = 0;
  std::vector<float> range_m;         ///< radial distance camera centre -> hit; 0 = no hit
  std::vector<float> depth_m;         ///< camera-frame z of the hit; 0 = no hit
  std::vector<uint8_t> hit_kind;      ///< HitKind values
  std::vector<uint16_t> occluder_id;  ///< index into Scene occluders when kOccluder, else 0
  std::vector<uint8_t> body_part;     ///< BodyPart value when kBody (dominant skin bone), else 0
  std::vector<float>
      normal_camera;  ///< 3 per pixel: unit surface normal, camera frame, facing the camera
  std::vector<float> incidence_cos;  ///< cos of the angle between ray and normal, in [0, 1]

  size_t pixel_count() const { return static_cast<size_t>(width) * height; }
};

/// Which implementation renders.
enum class RendererBackend { kEmbree, kOsMesa };
const char* RendererBackendName(RendererBackend backend);

/// Options of one render call.
struct RenderOptions {
  /// Each pixel is sampled at subsamples x subsamples sub-pixel positions (stratified, centred);
  /// Render() returns the centre sample, RenderSubsamples() returns them all. Used by the ToF
  /// model for mixed pixels.
  int subsamples = 1;
  /// Worker threads; 0 = DefaultThreadCount().
  int threads = 0;
};

/// A renderer holds a scene: one dynamic body mesh, updated every frame, and static occluders.
class DepthRenderer {
 public:
  virtual ~DepthRenderer() = default;
  virtual RendererBackend backend() const = 0;

  /// Replaces the static occluders (each its own id, in order).
  virtual Status SetOccluders(const std::vector<TriangleMesh>& occluders) = 0;
  /// Sets or updates the body. A mesh with the same topology as the previous call is updated in
  /// place (refit); another topology rebuilds. vertex_part gives each hit's body part.
  virtual Status SetBody(const TriangleMesh& body) = 0;

  /// Renders the ideal geometry seen by `camera`: one ray through each pixel centre.
  virtual StatusOr<GeometryFrame> Render(const Camera& camera,
                                         const RenderOptions& options = {}) = 0;

  /// Renders options.subsamples^2 stratified sub-pixel samples per pixel. Returns S*S frames of
  /// the camera's size; frame s = sy * S + sx samples every pixel (u, v) at
  /// (u + SubsampleOffset(sx, S), v + SubsampleOffset(sy, S)). The default implementation calls
  /// Render() once per sample with a shifted principal point; backends may trace them in one
  /// pass.
  virtual StatusOr<std::vector<GeometryFrame>> RenderSubsamples(const Camera& camera,
                                                                const RenderOptions& options);

  /// Render() into a caller-owned frame whose buffers are reused when already of the right
  /// size (a frame loop then allocates nothing). The default implementation calls Render().
  virtual Status RenderInto(const Camera& camera, const RenderOptions& options,
                            GeometryFrame* frame);
  /// RenderSubsamples() into caller-owned frames, reusing their buffers; default calls
  /// RenderSubsamples().
  virtual Status RenderSubsamplesInto(const Camera& camera, const RenderOptions& options,
                                      std::vector<GeometryFrame>* frames);
};

/// Offset in pixels of stratum i of n along one axis: (i + 0.5) / n - 0.5, in (-0.5, 0.5).
inline double SubsampleOffset(int i, int n) { return (i + 0.5) / n - 0.5; }

/// Creates a renderer for a backend; fails with a clear message when the backend cannot start
/// (no OSMesa context, no Embree device).
StatusOr<std::unique_ptr<DepthRenderer>> CreateRenderer(RendererBackend backend);

}  // namespace posecast
