// The Embree backend: one RTCDevice and one scene per exposure instant, each holding its own copy
// of the dynamic body and the shared static occluders; the rays are traced by embree_trace.
//
// Motion blur uses a scene per instant rather than Embree's multi-segment motion blur: on a
// 26k-triangle body a two-step motion-blur BVH took 12-19 ms to commit and traced 3-4x slower
// than a static one (posecast_bench_render, Embree 3.13.5), while a refit per instant costs
// well under a millisecond.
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

#include "embree_trace.h"
#include "exposure_pixels.h"
#include "posecast/core/parallel.h"

namespace posecast {
namespace {

// Body updates: the vertex buffer is shared and updated in place (rtcUpdateGeometryBuffer),
// then either refitted (RTC_BUILD_QUALITY_REFIT) or rebuilt (RTC_BUILD_QUALITY_LOW). Measured by
// posecast_bench_render (body-like mesh of 25,984 triangles swaying every frame, floor and wall
// static, median update + rtcCommitScene, Embree 3.13.5, 2-core machine under other load):
// refit 0.81-0.87 ms, rebuild 1.67-2.06 ms, i.e. rebuild/refit 2.0-2.4. Refit is kept.
constexpr RTCBuildQuality kBodyBuildQuality = RTC_BUILD_QUALITY_REFIT;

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

// the vertex part labels and positions of `mesh`
Status CheckVertices(const TriangleMesh& mesh, const std::string& what) {
  const int n = mesh.vertex_count();
  if (!mesh.vertex_part.empty() && static_cast<int>(mesh.vertex_part.size()) != n)
    return InvalidArgumentError(what + ": 'vertex_part' has " +
                                std::to_string(mesh.vertex_part.size()) +
                                " entries, expected 0 or the vertex count " + std::to_string(n));
  if (!mesh.vertices.allFinite()) {
    for (int i = 0; i < n; ++i)
      if (!mesh.vertices.col(i).allFinite())
        return InvalidArgumentError(what + ": vertex " + std::to_string(i) + " is not finite");
  }
  return Status::Ok();
}

Status CheckMesh(const TriangleMesh& mesh, const std::string& what) {
  POSECAST_RETURN_IF_ERROR(CheckVertices(mesh, what));
  const int n = mesh.vertex_count();
  for (int t = 0; t < mesh.triangle_count(); ++t)
    for (int k = 0; k < 3; ++k)
      if (mesh.triangles(k, t) >= static_cast<uint32_t>(n))
        return InvalidArgumentError(what + ": triangle " + std::to_string(t) +
                                    " refers to vertex " + std::to_string(mesh.triangles(k, t)) +
                                    ", expected < " + std::to_string(n));
  return Status::Ok();
}

// one instant's scene: the shared occluders and its own body, refitted in place
struct InstantScene {
  RTCScene scene = nullptr;
  RTCGeometry body = nullptr;
  unsigned body_id = RTC_INVALID_GEOMETRY_ID;
  std::vector<float> vertices;  // shared with Embree, one float of padding
  std::vector<GeometryTag> tags;
  std::vector<unsigned> occluder_ids;
  bool dirty = true;

  void Tag(unsigned id, GeometryTag tag) {
    if (tags.size() <= id) tags.resize(id + 1);
    tags[id] = tag;
  }
};

class EmbreeRenderer final : public DepthRenderer {
 public:
  ~EmbreeRenderer() override {
    for (InstantScene& s : scenes_) {
      if (s.body) rtcReleaseGeometry(s.body);
      if (s.scene) rtcReleaseScene(s.scene);
    }
    for (RTCGeometry g : occluders_) rtcReleaseGeometry(g);
    if (device_) rtcReleaseDevice(device_);
  }

  Status Init() {
    // Embree's own threads (scene builds) as many as posecast's, so that POSECAST_THREADS (a
    // cluster task's CPUs) bounds both
    const std::string config = "threads=" + std::to_string(DefaultThreadCount());
    device_ = rtcNewDevice(config.c_str());
    if (!device_) {
      return InternalError(std::string("Embree: cannot create a device: ") +
                           ErrorName(rtcGetDeviceError(nullptr)));
    }
    rtcSetDeviceErrorFunction(device_, &EmbreeRenderer::OnError, this);
    return EnsureScenes(1);
  }

  RendererBackend backend() const override { return RendererBackend::kEmbree; }

  Status SetOccluders(const std::vector<TriangleMesh>& occluders) override {
    if (occluders.size() > std::numeric_limits<uint16_t>::max())
      return InvalidArgumentError("at most 65535 occluders, got " +
                                  std::to_string(occluders.size()));
    for (size_t i = 0; i < occluders.size(); ++i)
      POSECAST_RETURN_IF_ERROR(CheckMesh(occluders[i], "occluder " + std::to_string(i)));
    for (InstantScene& s : scenes_) {
      for (unsigned id : s.occluder_ids) {
        rtcDetachGeometry(s.scene, id);
        s.tags[id] = GeometryTag{};
      }
      s.occluder_ids.clear();
      s.dirty = true;
    }
    for (RTCGeometry g : occluders_) rtcReleaseGeometry(g);
    occluders_.clear();
    occluder_index_.clear();
    occluder_corners_.resize(3, 0);
    for (size_t i = 0; i < occluders.size(); ++i) {
      if (occluders[i].triangle_count() == 0) continue;
      RTCGeometry g = NewTriangleGeometry(occluders[i], RTC_BUILD_QUALITY_HIGH, nullptr);
      if (!g) return TakeError("creating occluder " + std::to_string(i));
      occluders_.push_back(g);
      occluder_index_.push_back(static_cast<uint16_t>(i));
      // the 8 corners of its bounding box, for MotionRect
      const Eigen::Vector3f lo = occluders[i].vertices.rowwise().minCoeff();
      const Eigen::Vector3f hi = occluders[i].vertices.rowwise().maxCoeff();
      const Eigen::Index c0 = occluder_corners_.cols();
      occluder_corners_.conservativeResize(3, c0 + 8);
      for (int c = 0; c < 8; ++c)
        occluder_corners_.col(c0 + c) << (c & 1 ? hi : lo).x(), (c & 2 ? hi : lo).y(),
            (c & 4 ? hi : lo).z();
    }
    for (InstantScene& s : scenes_) AttachOccluders(&s);
    return TakeError("setting occluders");
  }

  Status SetBody(const TriangleMesh& body) override { return SetSceneBody(0, body); }

  StatusOr<GeometryFrame> Render(const Camera& camera, const RenderOptions& options) override {
    GeometryFrame frame;
    POSECAST_RETURN_IF_ERROR(RenderInto(camera, options, &frame));
    return frame;
  }

  Status RenderInto(const Camera& camera, const RenderOptions& options,
                    GeometryFrame* frame) override {
    POSECAST_CHECK(frame != nullptr);
    POSECAST_RETURN_IF_ERROR(camera.intrinsics.Validate());
    ResetGeometryFrame(camera.intrinsics.width, camera.intrinsics.height, frame);
    POSECAST_RETURN_IF_ERROR(Commit(0));
    const EmbreeScene view = View(0);
    TracePixelPasses({{&view, &camera, 0.0, 0.0, frame}}, options.threads);
    return TakeError("tracing");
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
    POSECAST_RETURN_IF_ERROR(Commit(0));
    const EmbreeScene view = View(0);
    frames->resize(static_cast<size_t>(n) * n);
    std::vector<PixelPass> passes;
    for (int sy = 0; sy < n; ++sy)
      for (int sx = 0; sx < n; ++sx) {
        GeometryFrame& f = (*frames)[sy * n + sx];
        ResetGeometryFrame(camera.intrinsics.width, camera.intrinsics.height, &f);
        passes.push_back({&view, &camera, SubsampleOffset(sx, n), SubsampleOffset(sy, n), &f});
      }
    TracePixelPasses(passes, options.threads);
    return TakeError("tracing");
  }

  Status RenderExposure(const ExposureRequest& request, ExposureFrame* out) override;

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

  EmbreeScene View(size_t k) const {
    return {scenes_[k].scene, &scenes_[k].tags, &body_part_, &body_indices_};
  }

  // at least n instant scenes, each with the occluders
  Status EnsureScenes(size_t n) {
    while (scenes_.size() < n) {
      InstantScene s;
      s.scene = rtcNewScene(device_);
      if (!s.scene) return TakeError("creating a scene");
      rtcSetSceneFlags(s.scene, RTC_SCENE_FLAG_DYNAMIC);
      rtcSetSceneBuildQuality(s.scene, RTC_BUILD_QUALITY_LOW);
      AttachOccluders(&s);
      scenes_.push_back(std::move(s));
    }
    return TakeError("creating the scenes");
  }

  void AttachOccluders(InstantScene* s) {
    for (size_t i = 0; i < occluders_.size(); ++i) {
      const unsigned id = rtcAttachGeometry(s->scene, occluders_[i]);
      s->Tag(id, {HitKind::kOccluder, occluder_index_[i]});
      s->occluder_ids.push_back(id);
    }
    s->dirty = true;
  }

  Status Commit(size_t k) {
    InstantScene& s = scenes_[k];
    if (!s.dirty) return Status::Ok();
    rtcCommitScene(s.scene);
    POSECAST_RETURN_IF_ERROR(TakeError("committing the scene"));
    s.dirty = false;
    return Status::Ok();
  }

  void DropBody(InstantScene* s) {
    if (!s->body) return;
    rtcDetachGeometry(s->scene, s->body_id);
    s->tags[s->body_id] = GeometryTag{};
    rtcReleaseGeometry(s->body);
    s->body = nullptr;
    s->dirty = true;
  }

  // the body of scene k; the topology of the last body updates its shared vertex buffer in place
  // (refit), another topology drops every scene's body and rebuilds this one
  // whether `body` has the last body's triangles and part labels (whose indices were checked)
  bool SameTopology(const TriangleMesh& body) const {
    return body.vertex_count() == body_vertex_count_ &&
           body.triangle_count() * 3 == static_cast<int>(body_indices_.size()) &&
           std::memcmp(body.triangles.data(), body_indices_.data(),
                       body_indices_.size() * sizeof(uint32_t)) == 0 &&
           body_part_.size() == body.vertex_part.size() &&
           std::equal(body_part_.begin(), body_part_.end(), body.vertex_part.begin());
  }

  // scene k's body, committed; with the last body's topology it touches scene k alone, so that
  // different scenes can be set from different threads
  Status SetAndCommitBody(size_t k, const TriangleMesh& body) {
    POSECAST_RETURN_IF_ERROR(SetSceneBody(k, body));
    return Commit(k);
  }

  Status SetSceneBody(size_t k, const TriangleMesh& body) {
    const int n = body.vertex_count();
    const bool same_topology =
        n == body_vertex_count_ &&
        body.triangle_count() * 3 == static_cast<int>(body_indices_.size()) &&
        std::memcmp(body.triangles.data(), body_indices_.data(),
                    body_indices_.size() * sizeof(uint32_t)) == 0;
    POSECAST_RETURN_IF_ERROR(same_topology ? CheckVertices(body, "body") : CheckMesh(body, "body"));
    if (body_part_.size() != body.vertex_part.size() ||
        !std::equal(body_part_.begin(), body_part_.end(), body.vertex_part.begin()))
      body_part_ = body.vertex_part;
    if (!same_topology) {
      for (InstantScene& s : scenes_) DropBody(&s);
      body_vertex_count_ = n;
      body_indices_.assign(body.triangles.data(),
                           body.triangles.data() + 3 * body.triangle_count());
    }
    InstantScene& s = scenes_[k];
    s.dirty = true;
    if (body.triangle_count() == 0) return Status::Ok();
    if (s.body) {
      std::memcpy(s.vertices.data(), body.vertices.data(), sizeof(float) * 3 * n);
      rtcUpdateGeometryBuffer(s.body, RTC_BUFFER_TYPE_VERTEX, 0);
      rtcCommitGeometry(s.body);
      return TakeError("updating the body");
    }
    s.body = NewTriangleGeometry(body, kBodyBuildQuality, &s.vertices);
    if (!s.body) return TakeError("creating the body");
    s.body_id = rtcAttachGeometry(s.scene, s.body);
    s.Tag(s.body_id, {HitKind::kBody, 0});
    return TakeError("setting the body");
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

  RTCDevice device_ = nullptr;
  std::mutex error_mutex_;
  std::string error_;
  std::vector<InstantScene> scenes_;    // scene 0 is SetBody()'s
  std::vector<RTCGeometry> occluders_;  // attached to every scene
  std::vector<uint16_t> occluder_index_;
  Eigen::Matrix3Xf occluder_corners_;  // 8 per occluder: its bounding box
  int body_vertex_count_ = -1;
  std::vector<uint32_t> body_indices_;
  std::vector<uint8_t> body_part_;
  // scratch of RenderExposure, kept so that a frame loop allocates nothing
  GeometryFrame first_, last_;
  std::vector<uint32_t> supersampled_;
  std::vector<uint8_t> flags_;
};

Status EmbreeRenderer::RenderExposure(const ExposureRequest& r, ExposureFrame* out) {
  POSECAST_CHECK(out != nullptr);
  POSECAST_RETURN_IF_ERROR(r.Validate());
  const CameraIntrinsics& k = r.centre_camera.intrinsics;
  const int instants = r.instants();
  const int n = r.samples_per_pixel();
  const size_t pixels = static_cast<size_t>(k.width) * k.height;
  // the scene of each instant (one body: they share scene 0) and of the centre frame
  const size_t bodies = r.bodies.size();
  const size_t centre_scene = r.centre_body ? bodies : std::min<size_t>(instants / 2, bodies - 1);
  POSECAST_RETURN_IF_ERROR(EnsureScenes(bodies + (r.centre_body ? 1 : 0)));
  // the first body alone (it may change the topology), then the others one scene per thread:
  // each refit is a serial pass over the body's BVH
  std::vector<const TriangleMesh*> scene_body(r.bodies.begin(), r.bodies.end());
  if (r.centre_body) scene_body.push_back(r.centre_body);
  POSECAST_RETURN_IF_ERROR(SetAndCommitBody(0, *scene_body[0]));
  bool same = true;
  for (size_t b = 1; b < scene_body.size(); ++b) same = same && SameTopology(*scene_body[b]);
  std::vector<Status> set(scene_body.size());
  ParallelFor(
      scene_body.size() - 1,
      [&](size_t b0, size_t b1) {
        for (size_t b = b0 + 1; b < b1 + 1; ++b) set[b] = SetAndCommitBody(b, *scene_body[b]);
      },
      same ? r.threads : 1, 1);
  for (const Status& s : set) POSECAST_RETURN_IF_ERROR(s);
  std::vector<EmbreeScene> views;
  for (size_t b = 0; b < scenes_.size(); ++b) views.push_back(View(b));
  std::vector<const EmbreeScene*> instant_scene;
  for (int i = 0; i < instants; ++i) instant_scene.push_back(&views[bodies == 1 ? 0 : i]);

  // pass 1: the centre rays, and for an adaptive moving exposure its first and last instants
  ResetGeometryFrame(k.width, k.height, &out->centre);
  // the centre rays can hit something only inside the projection of the centre body and the
  // occluders' bounding boxes: the tiles elsewhere are not traced
  const TriangleMesh& centre_body = *scene_body[centre_scene];
  const PixelRect body_rect = ProjectionRect(centre_body.vertices, r.centre_camera, 1);
  const PixelRect centre_rect =
      Union(body_rect, ProjectionRect(occluder_corners_, r.centre_camera, 1));
  PixelPass centre_pass{&views[centre_scene], &r.centre_camera, 0.0, 0.0, &out->centre};
  SetRect(centre_rect, &centre_pass);
  std::vector<PixelPass> passes = {centre_pass};
  const bool moving = r.adaptive && instants > 1;
  // the scene changes only where the body moves and, with the sensor moving, where the
  // occluders shift; elsewhere the first and last instants are the middle one
  PixelRect motion{0, 0, k.width, k.height};
  if (moving) motion = MotionRect(r, occluder_corners_, 2);
  if (moving) {
    // only what the geometry-only passes write (labels = false)
    for (GeometryFrame* g : {&first_, &last_}) {
      g->width = k.width, g->height = k.height;
      g->range_m.assign(pixels, 0.f);
      g->depth_m.assign(pixels, 0.f);
      g->hit_kind.assign(pixels, 0);
    }
    PixelPass a{instant_scene[0], &r.cameras[0], 0.0, 0.0, &first_};
    PixelPass b{instant_scene[instants - 1], &r.cameras[instants - 1], 0.0, 0.0, &last_};
    SetRect(motion, &a);
    SetRect(motion, &b);
    a.labels = b.labels = false;  // the flags read hit kind, range and depth alone
    passes.push_back(a);
    passes.push_back(b);
  }
  TracePixelPasses(passes, r.threads);

  // which pixels get every sample (flags in parallel, then offsets); the others keep their
  // centre ray
  const GeometryFrame& c = out->centre;
  const float threshold = static_cast<float>(r.edge_threshold_m);
  flags_.assign(pixels, 0);
  if (n > 1) {
    // outside the centre rays' rectangle grown by a pixel and the motion rectangle, every 3x3
    // window is empty at every instant
    const PixelRect grown{centre_rect.x0 - 1, centre_rect.y0 - 1, centre_rect.x1 + 1,
                          centre_rect.y1 + 1};
    PixelRect f = !r.adaptive ? PixelRect{0, 0, k.width, k.height}
                              : Union(Clip(grown, k), moving ? motion : PixelRect{});
    ParallelFor(
        static_cast<size_t>(std::max(0, f.y1 - f.y0)),
        [&](size_t r0, size_t r1) {
          for (size_t y = f.y0 + r0; y < f.y0 + r1; ++y)
            for (int x = f.x0; x < f.x1; ++x) {
              const bool in_motion = moving && motion.Contains(x, static_cast<int>(y));
              flags_[y * k.width + x] =
                  !r.adaptive ||
                  NeedsSamples(c, in_motion ? &first_ : nullptr, in_motion ? &last_ : nullptr,
                               motion, x, static_cast<int>(y), threshold);
            }
        },
        r.threads, 8);
  }
  supersampled_.clear();
  out->first.resize(pixels + 1);
  // at most; the buffer only grows, so a frame loop neither allocates nor clears it
  if (out->samples.size() < pixels * n) out->samples.resize(pixels * n);
  uint32_t offset = 0;
  for (size_t i = 0; i < pixels; ++i) {
    out->first[i] = offset;
    if (flags_[i]) {
      supersampled_.push_back(static_cast<uint32_t>(i));
      offset += n;
      continue;
    }
    // one sample: the centre ray itself
    out->samples[offset++] = SampleOf(c, i);
  }
  out->first[pixels] = offset;
  // pass 2: every sample of the supersampled pixels
  TraceExposureSamples(instant_scene, &views[centre_scene], r, supersampled_, n, out);
  out->supersampled_pixels = supersampled_.size();
  if (occluders_.empty()) {
    out->body_pixels_alone = static_cast<size_t>(
        std::count(c.hit_kind.begin(), c.hit_kind.end(), static_cast<uint8_t>(HitKind::kBody)));
  } else {
    out->body_pixels_alone =
        CountBodyPixelsAlone(views[centre_scene], r.centre_camera, c, body_rect.x0, body_rect.y0,
                             body_rect.x1, body_rect.y1, r.threads);
  }
  return TakeError("tracing an exposure");
}

}  // namespace

StatusOr<std::unique_ptr<DepthRenderer>> CreateEmbreeRenderer() {
  auto renderer = std::make_unique<EmbreeRenderer>();
  POSECAST_RETURN_IF_ERROR(renderer->Init());
  return std::unique_ptr<DepthRenderer>(std::move(renderer));
}

}  // namespace posecast
