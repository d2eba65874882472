// The Embree backend: one RTCDevice, one scene holding the dynamic body and static occluders,
// rays traced in 4x2 packets (rtcIntersect8) over 8x8-pixel tiles on all worker threads.
#include "embree_renderer.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstring>
#include <limits>
#include <mutex>
#include <string>
#include <vector>

#include <embree3/rtcore.h>

#include "posecast/core/parallel.h"

namespace posecast {
namespace {

// Body updates: the vertex buffer is shared and updated in place (rtcUpdateGeometryBuffer),
// then either refitted (RTC_BUILD_QUALITY_REFIT) or rebuilt (RTC_BUILD_QUALITY_LOW). Measured by
// posecast_bench_render (body-like mesh of 25,984 triangles swaying every frame, floor and wall
// static, median update + rtcCommitScene, Embree 3.13.5, 2-core machine under other load):
// refit 0.81-0.87 ms, rebuild 1.67-2.06 ms, i.e. rebuild/refit 2.0-2.4. Refit is kept.
constexpr RTCBuildQuality kBodyBuildQuality = RTC_BUILD_QUALITY_REFIT;

constexpr int kTile = 8;                   // tile edge, pixels
constexpr int kPacketW = 4, kPacketH = 2;  // one rtcIntersect8 packet

const char* ErrorName(RTCError code) {
  switch (code) {
    case RTC_ERROR_NONE: return "no error";
    case RTC_ERROR_UNKNOWN: return "unknown error";
    case RTC_ERROR_INVALID_ARGUMENT: return "invalid argument";
    case RTC_ERROR_INVALID_OPERATION: return "invalid operation";
    case RTC_ERROR_OUT_OF_MEMORY: return "out of memory";
    case RTC_ERROR_UNSUPPORTED_CPU: return "unsupported CPU";
    case RTC_ERROR_CANCELLED: return "cancelled";
  }
  return "error";
}

// what an Embree geometry id stands for
struct GeometryTag {
  HitKind kind = HitKind::kNothing;
  uint16_t occluder_index = 0;
};

// one sample position of every pixel and the frame its results go to
struct SamplePass {
  double du = 0, dv = 0;
  GeometryFrame* frame = nullptr;
};

// sizes a frame and clears it to "no hit", reusing its buffers when already allocated
void ResetFrame(int width, int height, GeometryFrame* f) {
  f->width = width;
  f->height = height;
  const size_t n = f->pixel_count();
  f->range_m.assign(n, 0.f);
  f->depth_m.assign(n, 0.f);
  f->hit_kind.assign(n, 0);
  f->occluder_id.assign(n, 0);
  f->body_part.assign(n, 0);
  f->normal_camera.assign(3 * n, 0.f);
  f->incidence_cos.assign(n, 0.f);
}

Status CheckMesh(const TriangleMesh& mesh, const std::string& what) {
  const int n = mesh.vertex_count();
  if (!mesh.vertex_part.empty() && static_cast<int>(mesh.vertex_part.size()) != n)
    return InvalidArgumentError(what + ": 'vertex_part' has " +
                                std::to_string(mesh.vertex_part.size()) +
                                " entries, expected 0 or the vertex count " + std::to_string(n));
  for (int i = 0; i < n; ++i)
    if (!mesh.vertices.col(i).allFinite())
      return InvalidArgumentError(what + ": vertex " + std::to_string(i) + " is not finite");
  for (int t = 0; t < mesh.triangle_count(); ++t)
    for (int k = 0; k < 3; ++k)
      if (mesh.triangles(k, t) >= static_cast<uint32_t>(n))
        return InvalidArgumentError(what + ": triangle " + std::to_string(t) +
                                    " refers to vertex " + std::to_string(mesh.triangles(k, t)) +
                                    ", expected < " + std::to_string(n));
  return Status::Ok();
}

class EmbreeRenderer final : public DepthRenderer {
 public:
  ~EmbreeRenderer() override {
    if (body_geom_) rtcReleaseGeometry(body_geom_);
    if (scene_) rtcReleaseScene(scene_);
    if (device_) rtcReleaseDevice(device_);
  }

  Status Init() {
    device_ = rtcNewDevice(nullptr);
    if (!device_) {
      return InternalError(std::string("Embree: cannot create a device: ") +
                           ErrorName(rtcGetDeviceError(nullptr)));
    }
    rtcSetDeviceErrorFunction(device_, &EmbreeRenderer::OnError, this);
    scene_ = rtcNewScene(device_);
    if (scene_) {
      rtcSetSceneFlags(scene_, RTC_SCENE_FLAG_DYNAMIC);
      rtcSetSceneBuildQuality(scene_, RTC_BUILD_QUALITY_LOW);
    }
    return TakeError("creating the scene");
  }

  RendererBackend backend() const override { return RendererBackend::kEmbree; }

  Status SetOccluders(const std::vector<TriangleMesh>& occluders) override {
    if (occluders.size() > std::numeric_limits<uint16_t>::max())
      return InvalidArgumentError("at most 65535 occluders, got " +
                                  std::to_string(occluders.size()));
    for (size_t i = 0; i < occluders.size(); ++i)
      POSECAST_RETURN_IF_ERROR(CheckMesh(occluders[i], "occluder " + std::to_string(i)));
    for (unsigned id : occluder_ids_) {
      rtcDetachGeometry(scene_, id);
      tags_[id] = GeometryTag{};
    }
    occluder_ids_.clear();
    for (size_t i = 0; i < occluders.size(); ++i) {
      if (occluders[i].triangle_count() == 0) continue;
      RTCGeometry g = NewTriangleGeometry(occluders[i], RTC_BUILD_QUALITY_HIGH, nullptr);
      if (!g) return TakeError("creating occluder " + std::to_string(i));
      const unsigned id = rtcAttachGeometry(scene_, g);
      rtcReleaseGeometry(g);
      Tag(id, {HitKind::kOccluder, static_cast<uint16_t>(i)});
      occluder_ids_.push_back(id);
    }
    dirty_ = true;
    return TakeError("setting occluders");
  }

  Status SetBody(const TriangleMesh& body) override {
    POSECAST_RETURN_IF_ERROR(CheckMesh(body, "body"));
    const int n = body.vertex_count();
    const bool same_topology =
        body_geom_ && n == body_vertex_count_ &&
        body.triangle_count() * 3 == static_cast<int>(body_indices_.size()) &&
        std::memcmp(body.triangles.data(), body_indices_.data(),
                    body_indices_.size() * sizeof(uint32_t)) == 0;
    body_part_ = body.vertex_part;
    if (same_topology) {
      // the vertex buffer is shared with Embree: update it in place and refit
      std::memcpy(body_vertices_.data(), body.vertices.data(), sizeof(float) * 3 * n);
      rtcUpdateGeometryBuffer(body_geom_, RTC_BUFFER_TYPE_VERTEX, 0);
      rtcCommitGeometry(body_geom_);
      dirty_ = true;
      return TakeError("updating the body");
    }
    if (body_geom_) {
      rtcDetachGeometry(scene_, body_id_);
      tags_[body_id_] = GeometryTag{};
      rtcReleaseGeometry(body_geom_);
      body_geom_ = nullptr;
    }
    body_vertex_count_ = n;
    body_indices_.assign(body.triangles.data(), body.triangles.data() + 3 * body.triangle_count());
    dirty_ = true;
    if (body.triangle_count() == 0) return Status::Ok();
    body_geom_ = NewTriangleGeometry(body, kBodyBuildQuality, &body_vertices_);
    if (!body_geom_) return TakeError("creating the body");
    body_id_ = rtcAttachGeometry(scene_, body_geom_);
    Tag(body_id_, {HitKind::kBody, 0});
    return TakeError("setting the body");
  }

  StatusOr<GeometryFrame> Render(const Camera& camera, const RenderOptions& options) override {
    GeometryFrame frame;
    POSECAST_RETURN_IF_ERROR(RenderInto(camera, options, &frame));
    return frame;
  }

  Status RenderInto(const Camera& camera, const RenderOptions& options,
                    GeometryFrame* frame) override {
    POSECAST_CHECK(frame != nullptr);
    POSECAST_RETURN_IF_ERROR(camera.intrinsics.Validate());
    ResetFrame(camera.intrinsics.width, camera.intrinsics.height, frame);
    std::vector<SamplePass> passes = {{0.0, 0.0, frame}};
    return Trace(camera, passes, options.threads);
  }

  StatusOr<std::vector<GeometryFrame>> RenderSubsamples(const Camera& camera,
                                                        const RenderOptions& options) override {
    std::vector<GeometryFrame> frames;
    POSECAST_RETURN_IF_ERROR(RenderSubsamplesInto(camera, options, &frames));
    return frames;
  }

  Status RenderSubsamplesInto(const Camera& camera, const RenderOptions& options,
                              std::vector<GeometryFrame>* frames) override {
    POSECAST_CHECK(frames != nullptr);
    POSECAST_RETURN_IF_ERROR(camera.intrinsics.Validate());
    const int n = options.subsamples;
    if (n < 1 || n > 16)
      return InvalidArgumentError("'subsamples' must be in [1, 16], got " + std::to_string(n));
    frames->resize(static_cast<size_t>(n) * n);
    std::vector<SamplePass> passes;
    for (int sy = 0; sy < n; ++sy)
      for (int sx = 0; sx < n; ++sx) {
        GeometryFrame& f = (*frames)[sy * n + sx];
        ResetFrame(camera.intrinsics.width, camera.intrinsics.height, &f);
        passes.push_back({SubsampleOffset(sx, n), SubsampleOffset(sy, n), &f});
      }
    return Trace(camera, passes, options.threads);
  }

 private:
  static void OnError(void* user, RTCError code, const char* str) {
    auto* self = static_cast<EmbreeRenderer*>(user);
    std::lock_guard<std::mutex> lock(self->error_mutex_);
    if (self->error_.empty())
      self->error_ = std::string(ErrorName(code)) + (str ? std::string(": ") + str : "");
  }

  // the first Embree error since the last call, as a Status naming the operation
  Status TakeError(const std::string& during) {
    std::lock_guard<std::mutex> lock(error_mutex_);
    if (error_.empty()) return Status::Ok();
    Status s = InternalError("Embree error while " + during + ": " + error_);
    error_.clear();
    return s;
  }

  void Tag(unsigned id, GeometryTag tag) {
    if (tags_.size() <= id) tags_.resize(id + 1);
    tags_[id] = tag;
  }

  // a triangle geometry; with `shared` the vertices live in that caller-owned vector
  RTCGeometry NewTriangleGeometry(const TriangleMesh& mesh, RTCBuildQuality quality,
                                  std::vector<float>* shared) {
    RTCGeometry g = rtcNewGeometry(device_, RTC_GEOMETRY_TYPE_TRIANGLE);
    if (!g) return nullptr;
    rtcSetGeometryBuildQuality(g, quality);
    const size_t nv = mesh.vertex_count(), nt = mesh.triangle_count();
    if (shared) {
      // Embree reads vertices with 16-byte loads: one float of padding past the last vertex
      shared->assign(3 * nv + 1, 0.f);
      std::memcpy(shared->data(), mesh.vertices.data(), sizeof(float) * 3 * nv);
      rtcSetSharedGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, shared->data(), 0,
                                 3 * sizeof(float), nv);
    } else {
      auto* v = static_cast<float*>(rtcSetNewGeometryBuffer(
          g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float), nv));
      if (v) std::memcpy(v, mesh.vertices.data(), sizeof(float) * 3 * nv);
    }
    auto* idx = static_cast<uint32_t*>(rtcSetNewGeometryBuffer(
        g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 3 * sizeof(uint32_t), nt));
    if (idx) std::memcpy(idx, mesh.triangles.data(), sizeof(uint32_t) * 3 * nt);
    rtcCommitGeometry(g);
    return g;
  }

  Status Trace(const Camera& camera, const std::vector<SamplePass>& passes, int threads) {
    if (dirty_) {
      rtcCommitScene(scene_);
      POSECAST_RETURN_IF_ERROR(TakeError("committing the scene"));
      dirty_ = false;
    }
    const CameraIntrinsics& k = camera.intrinsics;
    const int tiles_x = (k.width + kTile - 1) / kTile, tiles_y = (k.height + kTile - 1) / kTile;
    const size_t tiles = static_cast<size_t>(tiles_x) * tiles_y;
    if (threads <= 0) threads = DefaultThreadCount();
    // workers take tiles from a shared counter; each tile writes only its own pixels, so the
    // result does not depend on the schedule
    std::atomic<size_t> next{0};
    ParallelFor(
        static_cast<size_t>(threads),
        [&](size_t, size_t) {
          for (size_t t; (t = next.fetch_add(1)) < tiles;) {
            const int x0 = static_cast<int>(t % tiles_x) * kTile;
            const int y0 = static_cast<int>(t / tiles_x) * kTile;
            for (const SamplePass& pass : passes) TraceTile(camera, pass, x0, y0);
          }
        },
        threads, 1);
    return TakeError("tracing");
  }

  void TraceTile(const Camera& camera, const SamplePass& pass, int x0, int y0) const {
    const CameraIntrinsics& k = camera.intrinsics;
    const Eigen::Matrix3d& R = camera.pose.R;
    const Eigen::Matrix3d Rt = R.transpose();
    const Eigen::Vector3f origin = camera.pose.centre.cast<float>();
    GeometryFrame& f = *pass.frame;
    const int x1 = std::min(x0 + kTile, k.width), y1 = std::min(y0 + kTile, k.height);
    RTCIntersectContext context;
    rtcInitIntersectContext(&context);
    context.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
    for (int py = y0; py < y1; py += kPacketH) {
      for (int px = x0; px < x1; px += kPacketW) {
        alignas(32) int valid[8];
        RTCRayHit8 rh;
        Eigen::Vector3d dir_camera[8];
        for (int j = 0; j < 8; ++j) {
          const int x = px + j % kPacketW, y = py + j / kPacketW;
          valid[j] = (x < x1 && y < y1) ? -1 : 0;
          // camera-frame ray with z = 1, unit length in world so that tfar is the range
          dir_camera[j] = k.Unproject(x + pass.du, y + pass.dv);
          const Eigen::Vector3d d = Rt * dir_camera[j].normalized();
          rh.ray.org_x[j] = origin.x();
          rh.ray.org_y[j] = origin.y();
          rh.ray.org_z[j] = origin.z();
          rh.ray.dir_x[j] = static_cast<float>(d.x());
          rh.ray.dir_y[j] = static_cast<float>(d.y());
          rh.ray.dir_z[j] = static_cast<float>(d.z());
          rh.ray.tnear[j] = 0.f;
          rh.ray.tfar[j] = std::numeric_limits<float>::infinity();
          rh.ray.time[j] = 0.f;
          rh.ray.mask[j] = 0xFFFFFFFFu;
          rh.ray.id[j] = j;
          rh.ray.flags[j] = 0;
          rh.hit.geomID[j] = RTC_INVALID_GEOMETRY_ID;
          rh.hit.instID[0][j] = RTC_INVALID_GEOMETRY_ID;
        }
        rtcIntersect8(valid, scene_, &context, &rh);
        for (int j = 0; j < 8; ++j) {
          if (!valid[j] || rh.hit.geomID[j] == RTC_INVALID_GEOMETRY_ID) continue;
          const int x = px + j % kPacketW, y = py + j / kPacketW;
          const size_t i = static_cast<size_t>(y) * k.width + x;
          const unsigned gid = rh.hit.geomID[j];
          const GeometryTag tag = gid < tags_.size() ? tags_[gid] : GeometryTag{};
          const double norm = dir_camera[j].norm();
          const double range = rh.ray.tfar[j];
          f.range_m[i] = static_cast<float>(range);
          // z = range * dir_z / |dir| with dir_z = 1
          f.depth_m[i] = static_cast<float>(range / norm);
          f.hit_kind[i] = static_cast<uint8_t>(tag.kind);
          if (tag.kind == HitKind::kOccluder) f.occluder_id[i] = tag.occluder_index;
          if (tag.kind == HitKind::kBody)
            f.body_part[i] = PartAt(rh.hit.primID[j], rh.hit.u[j], rh.hit.v[j]);
          Eigen::Vector3d n = R * Eigen::Vector3d(rh.hit.Ng_x[j], rh.hit.Ng_y[j], rh.hit.Ng_z[j]);
          const double nn = n.norm();
          const Eigen::Vector3d d = dir_camera[j] / norm;
          double c = 0;
          if (nn > 0) {
            n /= nn;
            c = n.dot(d);
            if (c > 0) n = -n;  // face the camera
          }
          f.normal_camera[3 * i + 0] = static_cast<float>(n.x());
          f.normal_camera[3 * i + 1] = static_cast<float>(n.y());
          f.normal_camera[3 * i + 2] = static_cast<float>(n.z());
          f.incidence_cos[i] = static_cast<float>(std::min(1.0, std::abs(c)));
        }
      }
    }
  }

  // the part of the hit triangle's vertex with the largest barycentric weight
  uint8_t PartAt(unsigned prim, float u, float v) const {
    if (body_part_.empty() || 3 * static_cast<size_t>(prim) + 2 >= body_indices_.size()) return 0;
    const float w[3] = {1.f - u - v, u, v};
    const int best = w[0] >= w[1] ? (w[0] >= w[2] ? 0 : 2) : (w[1] >= w[2] ? 1 : 2);
    return body_part_[body_indices_[3 * prim + best]];
  }

  RTCDevice device_ = nullptr;
  RTCScene scene_ = nullptr;
  std::mutex error_mutex_;
  std::string error_;
  std::vector<GeometryTag> tags_;
  std::vector<unsigned> occluder_ids_;
  RTCGeometry body_geom_ = nullptr;
  unsigned body_id_ = RTC_INVALID_GEOMETRY_ID;
  int body_vertex_count_ = 0;
  std::vector<float> body_vertices_;
  std::vector<uint32_t> body_indices_;
  std::vector<uint8_t> body_part_;
  bool dirty_ = true;
};

}  // namespace

StatusOr<std::unique_ptr<DepthRenderer>> CreateEmbreeRenderer() {
  auto renderer = std::make_unique<EmbreeRenderer>();
  POSECAST_RETURN_IF_ERROR(renderer->Init());
  return std::unique_ptr<DepthRenderer>(std::move(renderer));
}

}  // namespace posecast
