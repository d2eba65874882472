#include "osmesa_renderer.h"

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "osmesa_context.h"
#include "posecast/core/joints.h"
#include "posecast/core/parallel.h"

namespace posecast {
namespace {

// the visibility buffer stores triangle index + 1 in 24 bits of RGB; 0 means no triangle
constexpr uint32_t kMaxTriangles = (1u << 24) - 2;

Status ValidateMesh(const TriangleMesh& mesh, const std::string& what) {
  const int n = mesh.vertex_count();
  if (!mesh.vertices.allFinite()) {
    return InvalidArgumentError(what + ": vertex positions must be finite");
  }
  for (int t = 0; t < mesh.triangle_count(); ++t) {
    for (int k = 0; k < 3; ++k) {
      if (mesh.triangles(k, t) >= static_cast<uint32_t>(n)) {
        return InvalidArgumentError(what + ": triangle " + std::to_string(t) +
                                    " refers to vertex " + std::to_string(mesh.triangles(k, t)) +
                                    ", expected an index below the vertex count " +
                                    std::to_string(n));
      }
    }
  }
  if (!mesh.vertex_part.empty() && mesh.vertex_part.size() != static_cast<size_t>(n)) {
    return InvalidArgumentError(what +
                                ": 'vertex_part' must be empty or have one entry per "
                                "vertex (" +
                                std::to_string(n) + "), got " +
                                std::to_string(mesh.vertex_part.size()));
  }
  for (size_t i = 0; i < mesh.vertex_part.size(); ++i) {
    if (mesh.vertex_part[i] >= kBodyPartCount) {
      return InvalidArgumentError(what + ": vertex_part[" + std::to_string(i) +
                                  "] = " + std::to_string(mesh.vertex_part[i]) +
                                  " is not a BodyPart value (0.." +
                                  std::to_string(kBodyPartCount - 1) + ")");
    }
  }
  return Status::Ok();
}

// One triangle the rasteriser draws, in the camera frame, with where it came from.
struct CameraTriangle {
  Eigen::Vector3d a, b, c;
  HitKind kind;
  uint16_t occluder_id;
  uint8_t part[3];  // body part of a, b, c
};

class OsMesaRenderer final : public DepthRenderer {
 public:
  explicit OsMesaRenderer(std::unique_ptr<osmesa::OffscreenContext> context)
      : context_(std::move(context)) {}

  RendererBackend backend() const override { return RendererBackend::kOsMesa; }

  Status SetOccluders(const std::vector<TriangleMesh>& occluders) override {
    if (occluders.size() > 65535) {
      return InvalidArgumentError("at most 65535 occluders are supported, got " +
                                  std::to_string(occluders.size()));
    }
    for (size_t i = 0; i < occluders.size(); ++i) {
      POSECAST_RETURN_IF_ERROR(ValidateMesh(occluders[i], "occluder " + std::to_string(i)));
    }
    occluders_ = occluders;
    return Status::Ok();
  }

  Status SetBody(const TriangleMesh& body) override {
    POSECAST_RETURN_IF_ERROR(ValidateMesh(body, "body"));
    body_ = body;
    return Status::Ok();
  }

  StatusOr<GeometryFrame> Render(const Camera& camera, const RenderOptions& options) override;

 private:
  void Collect(const TriangleMesh& mesh, HitKind kind, uint16_t occluder_id, const CameraPose& pose,
               std::vector<CameraTriangle>* out) const;

  std::unique_ptr<osmesa::OffscreenContext> context_;
  TriangleMesh body_;
  std::vector<TriangleMesh> occluders_;
};

void OsMesaRenderer::Collect(const TriangleMesh& mesh, HitKind kind, uint16_t occluder_id,
                             const CameraPose& pose, std::vector<CameraTriangle>* out) const {
  // vertices to the camera frame in double, once per vertex
  std::vector<Eigen::Vector3d> v(mesh.vertex_count());
  for (int i = 0; i < mesh.vertex_count(); ++i) {
    v[i] = pose.WorldToCamera(mesh.vertices.col(i).cast<double>());
  }
  for (int t = 0; t < mesh.triangle_count(); ++t) {
    CameraTriangle tri;
    const uint32_t ia = mesh.triangles(0, t), ib = mesh.triangles(1, t), ic = mesh.triangles(2, t);
    tri.a = v[ia];
    tri.b = v[ib];
    tri.c = v[ic];
    // degenerate triangles have no plane and cover no pixel
    const Eigen::Vector3d e1 = tri.b - tri.a, e2 = tri.c - tri.a;
    const double scale = std::max(e1.squaredNorm(), e2.squaredNorm());
    if (!(e1.cross(e2).squaredNorm() > 1e-24 * scale * scale)) continue;
    tri.kind = kind;
    tri.occluder_id = occluder_id;
    const bool parts = kind == HitKind::kBody && !mesh.vertex_part.empty();
    tri.part[0] = parts ? mesh.vertex_part[ia] : 0;
    tri.part[1] = parts ? mesh.vertex_part[ib] : 0;
    tri.part[2] = parts ? mesh.vertex_part[ic] : 0;
    out->push_back(tri);
  }
}

// Fills pixel i of `frame` from the exact intersection of the ray through (u, v) with `tri`'s
// plane; leaves the pixel empty when the ray is parallel to it or the hit is behind the camera.
void ShadePixel(const CameraIntrinsics& k, int u, int v, const CameraTriangle& tri,
                GeometryFrame* frame) {
  const Eigen::Vector3d ray = k.Unproject(u, v);  // z = 1
  const Eigen::Vector3d n = (tri.b - tri.a).cross(tri.c - tri.a);
  const double denom = n.dot(ray);
  if (denom == 0) return;
  const double t = n.dot(tri.a) / denom;
  if (!(t > 0) || !std::isfinite(t)) return;
  const size_t i = static_cast<size_t>(v) * frame->width + u;
  const double ray_length = ray.norm();
  frame->depth_m[i] = static_cast<float>(t);
  frame->range_m[i] = static_cast<float>(t * ray_length);
  frame->hit_kind[i] = static_cast<uint8_t>(tri.kind);
  Eigen::Vector3d normal = n.normalized();
  if (normal.dot(ray) > 0) normal = -normal;  // facing the camera
  for (int c = 0; c < 3; ++c) frame->normal_camera[3 * i + c] = static_cast<float>(normal[c]);
  frame->incidence_cos[i] = static_cast<float>(std::clamp(-normal.dot(ray) / ray_length, 0.0, 1.0));
  if (tri.kind == HitKind::kOccluder) {
    frame->occluder_id[i] = tri.occluder_id;
    return;
  }
  // the body part of the vertex with the largest barycentric weight
  const Eigen::Vector3d p = t * ray;
  const double n2 = n.squaredNorm();
  const double wa = (tri.b - p).cross(tri.c - p).dot(n) / n2;
  const double wb = (tri.c - p).cross(tri.a - p).dot(n) / n2;
  const double wc = 1.0 - wa - wb;
  const int best = (wa >= wb && wa >= wc) ? 0 : (wb >= wc ? 1 : 2);
  frame->body_part[i] = tri.part[best];
}

StatusOr<GeometryFrame> OsMesaRenderer::Render(const Camera& camera, const RenderOptions& options) {
  const CameraIntrinsics& k = camera.intrinsics;
  POSECAST_RETURN_IF_ERROR(k.Validate());
  if (options.subsamples < 1) {
    return InvalidArgumentError("'subsamples' must be at least 1, got " +
                                std::to_string(options.subsamples));
  }
  if (options.threads < 0) {
    return InvalidArgumentError("'threads' must be 0 (default) or positive, got " +
                                std::to_string(options.threads));
  }
  GeometryFrame frame;
  frame.width = k.width;
  frame.height = k.height;
  const size_t pixels = frame.pixel_count();
  frame.range_m.assign(pixels, 0.f);
  frame.depth_m.assign(pixels, 0.f);
  frame.hit_kind.assign(pixels, static_cast<uint8_t>(HitKind::kNothing));
  frame.occluder_id.assign(pixels, 0);
  frame.body_part.assign(pixels, 0);
  frame.normal_camera.assign(3 * pixels, 0.f);
  frame.incidence_cos.assign(pixels, 0.f);

  std::vector<CameraTriangle> triangles;
  Collect(body_, HitKind::kBody, 0, camera.pose, &triangles);
  for (size_t o = 0; o < occluders_.size(); ++o) {
    Collect(occluders_[o], HitKind::kOccluder, static_cast<uint16_t>(o), camera.pose, &triangles);
  }
  if (triangles.size() > kMaxTriangles) {
    return UnsupportedError("the OSMesa renderer handles at most " + std::to_string(kMaxTriangles) +
                            " triangles, the scene has " + std::to_string(triangles.size()));
  }
  // near plane from the scene bounds: a tiny fraction of the farthest vertex; with float
  // reversed z the near plane costs no precision, it only has to be in front of all geometry
  double far_z = 0;
  for (const CameraTriangle& t : triangles) {
    far_z = std::max({far_z, t.a.z(), t.b.z(), t.c.z()});
  }
  if (!(far_z > 0)) return frame;  // everything is behind the camera
  const double near_z = std::max(1e-6, 1e-6 * far_z);

  // the visibility buffer: each triangle a flat colour encoding its index + 1
  std::vector<float> positions(9 * triangles.size());
  std::vector<uint8_t> colours(12 * triangles.size());
  for (size_t t = 0; t < triangles.size(); ++t) {
    const Eigen::Vector3d* corners[3] = {&triangles[t].a, &triangles[t].b, &triangles[t].c};
    const uint32_t id = static_cast<uint32_t>(t) + 1;
    for (int c = 0; c < 3; ++c) {
      for (int d = 0; d < 3; ++d)
        positions[9 * t + 3 * c + d] = static_cast<float>((*corners[c])[d]);
      uint8_t* colour = &colours[12 * t + 4 * c];
      colour[0] = id & 0xff;
      colour[1] = (id >> 8) & 0xff;
      colour[2] = (id >> 16) & 0xff;
      colour[3] = 255;
    }
  }
  POSECAST_RETURN_IF_ERROR(context_->Begin(k.width, k.height, {0.f, 0.f, 0.f, 0.f}));
  const osmesa::GlApi& gl = context_->gl();
  const std::array<double, 16> projection = osmesa::ReversedZProjection(k, near_z);
  gl.glMatrixMode(GL_PROJECTION);
  gl.glLoadMatrixd(projection.data());
  gl.glMatrixMode(GL_MODELVIEW);
  gl.glLoadIdentity();
  gl.glEnableClientState(GL_VERTEX_ARRAY);
  gl.glEnableClientState(GL_COLOR_ARRAY);
  gl.glVertexPointer(3, GL_FLOAT, 0, positions.data());
  gl.glColorPointer(4, GL_UNSIGNED_BYTE, 0, colours.data());
  gl.glDrawArrays(GL_TRIANGLES, 0, static_cast<GLsizei>(3 * triangles.size()));
  gl.glDisableClientState(GL_COLOR_ARRAY);
  gl.glDisableClientState(GL_VERTEX_ARRAY);
  const std::vector<uint8_t> rgba = context_->ReadRgbaTopDown();
  const GLenum error = gl.glGetError();
  context_->End();
  if (error != GL_NO_ERROR) {
    return InternalError("OSMesa: drawing " + std::to_string(triangles.size()) +
                         " triangles raised GL error " + std::to_string(error));
  }

  ParallelFor(
      static_cast<size_t>(k.height),
      [&](size_t row_begin, size_t row_end) {
        for (size_t v = row_begin; v < row_end; ++v) {
          for (int u = 0; u < k.width; ++u) {
            const uint8_t* c = &rgba[4 * (v * k.width + u)];
            const uint32_t id = c[0] | (c[1] << 8) | (c[2] << 16);
            if (id == 0 || id > triangles.size()) continue;
            ShadePixel(k, u, static_cast<int>(v), triangles[id - 1], &frame);
          }
        }
      },
      options.threads, 8);
  return frame;
}

}  // namespace

StatusOr<std::unique_ptr<DepthRenderer>> CreateOsMesaRenderer() {
  POSECAST_ASSIGN_OR_RETURN(std::unique_ptr<osmesa::OffscreenContext> context,
                            osmesa::OffscreenContext::Create());
  return std::unique_ptr<DepthRenderer>(new OsMesaRenderer(std::move(context)));
}

}  // namespace posecast
