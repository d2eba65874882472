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

/// One return of a pixel: a ray at one sub-pixel position and one instant of the exposure.
struct PixelSample {
  float range_m = 0;        ///< radial distance to the hit; 0 = nothing hit
  float depth_m = 0;        ///< camera-frame z of the hit (of the sample's own camera)
  float incidence_cos = 0;  ///< cos of the angle between ray and normal, in [0, 1]
  uint8_t hit_kind = 0;     ///< HitKind
  uint8_t body_part = 0;    ///< BodyPart when kBody
};

/// Pixel i of a frame as one return.
inline PixelSample SampleOf(const GeometryFrame& g, size_t i) {
  return {g.range_m[i], g.depth_m[i], g.incidence_cos[i], g.hit_kind[i], g.body_part[i]};
}

/// What the pixels of one exposure see: the ideal frame at the exposure's middle instant and
/// each pixel's returns (one, or every sub-pixel and sub-frame sample where it matters).
struct ExposureFrame {
  /// One ray through each pixel centre at the middle instant: the ground-truth geometry.
  GeometryFrame centre;
  /// Pixel i's returns are samples[first[i]] .. samples[first[i + 1] - 1] (pixel_count + 1).
  std::vector<uint32_t> first;
  /// At least first[pixel_count] returns; entries past it are unused (the buffer only grows).
  std::vector<PixelSample> samples;
  /// Pixels traced with every sample (the rest hold their centre ray alone).
  size_t supersampled_pixels = 0;
  /// Body pixels the centre frame would have without the occluders (for the occluded
  /// fraction), or kUnknownCount when the backend does not count them.
  size_t body_pixels_alone = kUnknownCount;
  static constexpr size_t kUnknownCount = static_cast<size_t>(-1);

  size_t pixel_count() const { return centre.pixel_count(); }
};

/// One exposure to render: the body and the camera at K instants inside it, and how densely to
/// sample each pixel. K = 1 is an instantaneous exposure.
struct ExposureRequest {
  /// The body at each instant (K meshes of one topology, with vertex_part), or one body that
  /// stands still through the exposure.
  std::vector<const TriangleMesh*> bodies;
  /// The camera at each instant k = 0 .. K-1 (one intrinsics); instant k lies at (k + 0.5) / K
  /// of the exposure.
  std::vector<Camera> cameras;
  /// The body and camera of the centre frame (the ground truth) at the exposure's middle.
  /// centre_body nullptr: the body of instant K / 2, which is the middle for odd K.
  const TriangleMesh* centre_body = nullptr;
  Camera centre_camera;
  /// Sub-pixel samples per axis S: a supersampled pixel gets S*S*R returns, R = ceil(K / S^2),
  /// sample j at stratum (j % S^2) and instant ExposureSampleInstant(j, S, K).
  int subsamples = 1;
  /// Supersample only where the centre rays show an edge (a neighbour of the 3x3 window hit
  /// something else or lies more than edge_threshold_m away in depth) or where the pixel's
  /// first, middle and last instants differ as much; every other pixel keeps its centre ray
  /// alone. False: every pixel is supersampled.
  bool adaptive = false;
  double edge_threshold_m = 0.05;
  /// Worker threads; 0 = DefaultThreadCount().
  int threads = 0;

  int instants() const { return static_cast<int>(cameras.size()); }
  /// Returns of a supersampled pixel: S*S*R, R = ceil(K / S^2).
  int samples_per_pixel() const {
    const int s2 = subsamples * subsamples;
    return s2 * ((instants() + s2 - 1) / s2);
  }
  /// Checks the bodies, cameras and sampling; the message names the field.
  Status Validate() const;
};

/// The instant (0 .. K-1) of sample j of a supersampled pixel: a Latin square over the S x S
/// strata, shifted so that the centre stratum of an odd S falls on the middle instant.
int ExposureSampleInstant(int j, int subsamples, int instants);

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

  /// Renders one exposure (ExposureRequest) into `out`, reusing its buffers; the request's body
  /// replaces the renderer's body. The Embree backend traces every instant in one motion-blur
  /// BVH. The default implementation renders each instant with SetBody() (vertices moved
  /// linearly) and RenderSubsamplesInto(), supersamples every pixel whatever `adaptive` says,
  /// and leaves body_pixels_alone unknown.
  virtual Status RenderExposure(const ExposureRequest& request, ExposureFrame* out);
};

/// Offset in pixels of stratum i of n along one axis: (i + 0.5) / n - 0.5, in (-0.5, 0.5).
inline double SubsampleOffset(int i, int n) { return (i + 0.5) / n - 0.5; }

/// Creates a renderer for a backend; fails with a clear message when the backend cannot start
/// (no OSMesa context, no Embree device).
StatusOr<std::unique_ptr<DepthRenderer>> CreateRenderer(RendererBackend backend);

}  // namespace posecast
