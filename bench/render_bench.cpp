// Renderer throughput: frames/s of the Embree backend with the ToF model on and off, next to
// raw Embree ray throughput over the same rays (rtcIntersect1 per ray, rtcIntersect8 packets
// without per-pixel work), 1 vs 2 threads; and the body update cost, refit vs rebuild.
// Every figure is a median over repetitions measured in this run.
//
//   posecast_bench_render [repetitions]
#include <embree3/rtcore.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <functional>
#include <string>
#include <vector>

#include "posecast/core/joints.h"
#include "posecast/core/parallel.h"
#include "posecast/renderer/renderer.h"
#include "posecast/renderer/sensor_preset.h"
#include "posecast/renderer/tof_noise.h"

#include "bench_json.h"

using namespace posecast;

namespace {

double MedianSeconds(int reps, const std::function<void()>& fn) {
  std::vector<double> t;
  fn();  // warm up
  for (int r = 0; r < reps; ++r) {
    const auto t0 = std::chrono::steady_clock::now();
    fn();
    t.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  }
  std::sort(t.begin(), t.end());
  return t[t.size() / 2];
}

// a capsule-free "mannequin": cylinders for limbs and torso, a sphere for the head, every
// vertex labelled with its body part; about 14k triangles. Standing at x = 2.5 m facing -X.
struct MeshBuilder {
  TriangleMesh mesh;
  std::vector<Eigen::Vector3f> v;
  std::vector<uint32_t> t;
  std::vector<uint8_t> part;

  void Cylinder(Eigen::Vector3f a, Eigen::Vector3f b, float r, BodyPart p, int around, int along) {
    const Eigen::Vector3f axis = (b - a).normalized();
    const Eigen::Vector3f u = axis.unitOrthogonal(), w = axis.cross(u);
    const uint32_t base = v.size();
    for (int j = 0; j <= along; ++j)
      for (int i = 0; i < around; ++i) {
        const float ang = 2 * M_PI * i / around;
        v.push_back(a + (b - a) * (float(j) / along) + r * (std::cos(ang) * u + std::sin(ang) * w));
        part.push_back(static_cast<uint8_t>(p));
      }
    for (int j = 0; j < along; ++j)
      for (int i = 0; i < around; ++i) {
        const uint32_t p0 = base + j * around + i, p1 = base + j * around + (i + 1) % around;
        const uint32_t p2 = p0 + around, p3 = p1 + around;
        t.insert(t.end(), {p0, p1, p2, p1, p3, p2});
      }
  }
  void Sphere(Eigen::Vector3f c, float r, BodyPart p, int rings, int segs) {
    const uint32_t base = v.size();
    for (int j = 0; j <= rings; ++j)
      for (int i = 0; i < segs; ++i) {
        const float th = M_PI * j / rings, ph = 2 * M_PI * i / segs;
        v.push_back(c + r * Eigen::Vector3f(std::sin(th) * std::cos(ph),
                                            std::sin(th) * std::sin(ph), std::cos(th)));
        part.push_back(static_cast<uint8_t>(p));
      }
    for (int j = 0; j < rings; ++j)
      for (int i = 0; i < segs; ++i) {
        const uint32_t p0 = base + j * segs + i, p1 = base + j * segs + (i + 1) % segs;
        t.insert(t.end(), {p0, p1, p0 + segs, p1, p1 + segs, p0 + segs});
      }
  }
  TriangleMesh Build() {
    TriangleMesh m;
    m.vertices.resize(3, v.size());
    for (size_t i = 0; i < v.size(); ++i) m.vertices.col(i) = v[i];
    m.triangles.resize(3, t.size() / 3);
    std::memcpy(m.triangles.data(), t.data(), t.size() * sizeof(uint32_t));
    m.vertex_part = part;
    return m;
  }
};

TriangleMesh Mannequin() {
  MeshBuilder b;
  const float x = 2.5f;
  auto P = [&](float y, float z) { return Eigen::Vector3f(x, y, z); };
  b.Cylinder(P(0, 0.95f), P(0, 1.5f), 0.16f, BodyPart::kTorso, 64, 40);
  b.Sphere(P(0, 1.68f), 0.11f, BodyPart::kHead, 40, 64);
  for (float s : {-1.f, 1.f}) {
    const bool left = s > 0;
    b.Cylinder(P(0.22f * s, 1.45f), P(0.28f * s, 1.18f), 0.045f,
               left ? BodyPart::kLeftUpperArm : BodyPart::kRightUpperArm, 32, 24);
    b.Cylinder(P(0.28f * s, 1.18f), P(0.30f * s, 0.92f), 0.04f,
               left ? BodyPart::kLeftLowerArm : BodyPart::kRightLowerArm, 32, 24);
    b.Cylinder(P(0.09f * s, 0.95f), P(0.10f * s, 0.5f), 0.07f,
               left ? BodyPart::kLeftUpperLeg : BodyPart::kRightUpperLeg, 40, 30);
    b.Cylinder(P(0.10f * s, 0.5f), P(0.10f * s, 0.05f), 0.055f,
               left ? BodyPart::kLeftLowerLeg : BodyPart::kRightLowerLeg, 40, 30);
  }
  return b.Build();
}

TriangleMesh Quad(Eigen::Vector3f a, Eigen::Vector3f b, Eigen::Vector3f c, Eigen::Vector3f d) {
  TriangleMesh m;
  m.vertices.resize(3, 4);
  m.vertices << a, b, c, d;
  m.triangles.resize(3, 2);
  m.triangles << 0, 0, 1, 2, 2, 3;
  return m;
}

// the body swayed by a small, vertex-dependent offset: same topology, new vertices
void Sway(const TriangleMesh& rest, double phase, TriangleMesh* out) {
  *out = rest;
  for (int i = 0; i < rest.vertex_count(); ++i) {
    const float z = rest.vertices(2, i);
    out->vertices(1, i) += 0.05f * std::sin(phase + 2.0f * z);
    out->vertices(0, i) += 0.03f * std::cos(phase + 3.0f * z);
  }
}

// the swayed body moved `dy` metres sideways: the body at the end of an exposure of a walk
void Walk(const TriangleMesh& rest, double phase, float dy, TriangleMesh* out) {
  Sway(rest, phase, out);
  out->vertices.row(1).array() += dy;
}

// how an adaptive exposure's depth differs from the fully supersampled one's
struct AdaptiveError {
  double mean_abs_depth_mm = 0;  // over every pixel; a pixel valid in one frame only counts
                                 // its depth in full
  size_t validity_mismatches = 0;
  size_t flying_full = 0, flying_adaptive = 0;  // valid readings > 5 cm from the centre ray
  double supersampled_fraction = 0;
};

size_t Flying(const DepthFrame& d, const GeometryFrame& centre) {
  size_t n = 0;
  for (size_t i = 0; i < d.pixel_count(); ++i)
    if (d.valid[i] &&
        (centre.hit_kind[i] == 0 || std::abs(d.depth_m[i] - centre.depth_m[i]) > 0.05f))
      ++n;
  return n;
}

// the exposure of frame f of the walking body: still (blur off) or moving 4 cm sideways over the
// exposure, as a person walking at 1 m/s does in 40 ms
ExposureRequest WalkExposure(const Camera& cam, const TriangleMesh& rest, int f, bool blur,
                             int subsamples, int threads, std::vector<TriangleMesh>* bodies) {
  ExposureRequest r;
  const int k = blur ? 3 : 1;
  bodies->resize(k);
  for (int i = 0; i < k; ++i) {
    const double t = blur ? (i + 0.5) / k : 0.0;
    Walk(rest, 0.1 * f + 0.04 * t, 0.04f * static_cast<float>(t), &(*bodies)[i]);
    r.bodies.push_back(&(*bodies)[i]);
    r.cameras.push_back(cam);
  }
  r.centre_camera = cam;
  r.subsamples = subsamples;
  r.threads = threads;
  return r;
}

AdaptiveError CompareAdaptive(DepthRenderer* renderer, const ToFSensorModel& model,
                              const Camera& cam, const TriangleMesh& rest, bool blur, int frames) {
  AdaptiveError e;
  ExposureFrame full, adaptive;
  DepthFrame d_full, d_adaptive;
  std::vector<TriangleMesh> bodies;
  double sum = 0, pixels = 0, supersampled = 0;
  for (int f = 0; f < frames; ++f) {
    ExposureRequest r =
        WalkExposure(cam, rest, f, blur, model.preset().noise.subsamples, 0, &bodies);
    r.edge_threshold_m = model.preset().noise.edge_threshold_m;
    r.adaptive = false;
    (void)renderer->RenderExposure(r, &full);
    r.adaptive = true;
    (void)renderer->RenderExposure(r, &adaptive);
    (void)model.ApplyExposure(full, 7, f, &d_full, 0);
    (void)model.ApplyExposure(adaptive, 7, f, &d_adaptive, 0);
    for (size_t i = 0; i < d_full.pixel_count(); ++i) {
      if (d_full.valid[i] != d_adaptive.valid[i]) ++e.validity_mismatches;
      sum += std::abs(static_cast<double>(d_full.depth_m[i]) - d_adaptive.depth_m[i]);
    }
    pixels += d_full.pixel_count();
    supersampled += adaptive.supersampled_pixels;
    e.flying_full += Flying(d_full, full.centre);
    e.flying_adaptive += Flying(d_adaptive, adaptive.centre);
  }
  e.mean_abs_depth_mm = 1e3 * sum / pixels;
  e.supersampled_fraction = supersampled / pixels;
  return e;
}

// raw Embree over the same scene and rays, without the renderer's per-pixel work
struct RawEmbree {
  RTCDevice device = rtcNewDevice(nullptr);
  RTCScene scene = rtcNewScene(device);
  std::vector<float> org, dir;  // 3 per ray
  int width = 0, height = 0;

  void Add(const TriangleMesh& m) {
    RTCGeometry g = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_TRIANGLE);
    auto* v = static_cast<float*>(rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, 0,
                                                          RTC_FORMAT_FLOAT3, 12, m.vertex_count()));
    std::memcpy(v, m.vertices.data(), 12 * m.vertex_count());
    auto* t = static_cast<uint32_t*>(rtcSetNewGeometryBuffer(
        g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 12, m.triangle_count()));
    std::memcpy(t, m.triangles.data(), 12 * m.triangle_count());
    rtcCommitGeometry(g);
    rtcAttachGeometry(scene, g);
    rtcReleaseGeometry(g);
  }
  void Rays(const Camera& cam) {
    width = cam.intrinsics.width;
    height = cam.intrinsics.height;
    org.clear();
    dir.clear();
    for (int y = 0; y < height; ++y)
      for (int x = 0; x < width; ++x) {
        const Eigen::Vector3d d =
            cam.pose.R.transpose() * cam.intrinsics.Unproject(x, y).normalized();
        for (int k = 0; k < 3; ++k) {
          org.push_back(static_cast<float>(cam.pose.centre[k]));
          dir.push_back(static_cast<float>(d[k]));
        }
      }
  }
  // one ray at a time over rows split between threads; returns hits so nothing is elided
  size_t Trace1(int threads) {
    std::atomic<size_t> hits{0};
    ParallelFor(
        height,
        [&](size_t y0, size_t y1) {
          RTCIntersectContext ctx;
          rtcInitIntersectContext(&ctx);
          size_t h = 0;
          for (size_t i = y0 * width; i < y1 * width; ++i) {
            RTCRayHit rh;
            rh.ray.org_x = org[3 * i];
            rh.ray.org_y = org[3 * i + 1];
            rh.ray.org_z = org[3 * i + 2];
            rh.ray.dir_x = dir[3 * i];
            rh.ray.dir_y = dir[3 * i + 1];
            rh.ray.dir_z = dir[3 * i + 2];
            rh.ray.tnear = 0;
            rh.ray.tfar = INFINITY;
            rh.ray.mask = ~0u;
            rh.ray.flags = 0;
            rh.ray.time = 0;
            rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
            rtcIntersect1(scene, &ctx, &rh);
            h += rh.hit.geomID != RTC_INVALID_GEOMETRY_ID;
          }
          hits += h;
        },
        threads, 8);
    return hits;
  }
  // 4x2-pixel packets over row pairs
  size_t Trace8(int threads) {
    std::atomic<size_t> hits{0};
    const int pairs = (height + 1) / 2;
    ParallelFor(
        pairs,
        [&](size_t p0, size_t p1) {
          RTCIntersectContext ctx;
          rtcInitIntersectContext(&ctx);
          ctx.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
          size_t h = 0;
          for (size_t p = p0; p < p1; ++p)
            for (int x0 = 0; x0 < width; x0 += 4) {
              alignas(32) int valid[8];
              RTCRayHit8 rh;
              for (int j = 0; j < 8; ++j) {
                const int x = x0 + j % 4, y = 2 * p + j / 4;
                valid[j] = (x < width && y < height) ? -1 : 0;
                const size_t i = valid[j] ? static_cast<size_t>(y) * width + x : 0;
                rh.ray.org_x[j] = org[3 * i];
                rh.ray.org_y[j] = org[3 * i + 1];
                rh.ray.org_z[j] = org[3 * i + 2];
                rh.ray.dir_x[j] = dir[3 * i];
                rh.ray.dir_y[j] = dir[3 * i + 1];
                rh.ray.dir_z[j] = dir[3 * i + 2];
                rh.ray.tnear[j] = 0;
                rh.ray.tfar[j] = INFINITY;
                rh.ray.mask[j] = ~0u;
                rh.ray.flags[j] = 0;
                rh.ray.time[j] = 0;
                rh.hit.geomID[j] = RTC_INVALID_GEOMETRY_ID;
              }
              rtcIntersect8(valid, scene, &ctx, &rh);
              for (int j = 0; j < 8; ++j)
                h += valid[j] && rh.hit.geomID[j] != RTC_INVALID_GEOMETRY_ID;
            }
          hits += h;
        },
        threads, 4);
    return hits;
  }
};

// median milliseconds of one body update (new vertices + scene commit) in raw Embree
double BodyUpdateMs(const TriangleMesh& rest, const std::vector<TriangleMesh>& statics,
                    RTCBuildQuality quality, int reps) {
  RTCDevice device = rtcNewDevice(nullptr);
  RTCScene scene = rtcNewScene(device);
  rtcSetSceneFlags(scene, RTC_SCENE_FLAG_DYNAMIC);
  rtcSetSceneBuildQuality(scene, RTC_BUILD_QUALITY_LOW);
  for (const TriangleMesh& m : statics) {
    RTCGeometry g = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_TRIANGLE);
    std::memcpy(rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 12,
                                        m.vertex_count()),
                m.vertices.data(), 12 * m.vertex_count());
    std::memcpy(rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 12,
                                        m.triangle_count()),
                m.triangles.data(), 12 * m.triangle_count());
    rtcCommitGeometry(g);
    rtcAttachGeometry(scene, g);
    rtcReleaseGeometry(g);
  }
  RTCGeometry body = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_TRIANGLE);
  rtcSetGeometryBuildQuality(body, quality);
  auto* v = static_cast<float*>(rtcSetNewGeometryBuffer(
      body, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 12, rest.vertex_count()));
  std::memcpy(v, rest.vertices.data(), 12 * rest.vertex_count());
  std::memcpy(rtcSetNewGeometryBuffer(body, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 12,
                                      rest.triangle_count()),
              rest.triangles.data(), 12 * rest.triangle_count());
  rtcCommitGeometry(body);
  rtcAttachGeometry(scene, body);
  rtcCommitScene(scene);
  TriangleMesh moved;
  int frame = 0;
  const double s = MedianSeconds(reps, [&] {
    Sway(rest, 0.1 * ++frame, &moved);
    std::memcpy(v, moved.vertices.data(), 12 * rest.vertex_count());
    rtcUpdateGeometryBuffer(body, RTC_BUFFER_TYPE_VERTEX, 0);
    rtcCommitGeometry(body);
    rtcCommitScene(scene);
  });
  rtcReleaseGeometry(body);
  rtcReleaseScene(scene);
  rtcReleaseDevice(device);
  return 1e3 * s;
}

// `frames` adaptive motion-blurred SR4000 exposures with every effect, on two threads; prints
// the median time of each stage
int ProfileExposure(const TriangleMesh& body, const std::vector<TriangleMesh>& room, int frames) {
  auto preset = LoadSensorPreset("sr4000");
  auto renderer = CreateRenderer(RendererBackend::kEmbree);
  if (!preset.ok() || !renderer.ok() || !(*renderer)->SetOccluders(room).ok()) return 1;
  auto model = ToFSensorModel::Create(*preset);
  if (!model.ok()) return 1;
  const Camera cam{preset->intrinsics, CameraPose::LookAt({0, 0, 1.1}, {2.5, 0, 1.0})};
  std::vector<TriangleMesh> bodies;
  ExposureFrame exposure;
  DepthFrame depth;
  std::vector<double> t_body, t_render, t_model;
  for (int f = 0; f < frames; ++f) {
    const auto t0 = std::chrono::steady_clock::now();
    ExposureRequest r = WalkExposure(cam, body, f, true, preset->noise.subsamples, 2, &bodies);
    r.adaptive = true;
    const auto t1 = std::chrono::steady_clock::now();
    (void)(*renderer)->RenderExposure(r, &exposure);
    const auto t2 = std::chrono::steady_clock::now();
    (void)model->ApplyExposure(exposure, 1, f, &depth, 2);
    const auto t3 = std::chrono::steady_clock::now();
    t_body.push_back(std::chrono::duration<double, std::milli>(t1 - t0).count());
    t_render.push_back(std::chrono::duration<double, std::milli>(t2 - t1).count());
    t_model.push_back(std::chrono::duration<double, std::milli>(t3 - t2).count());
  }
  auto median = [](std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v[v.size() / 2];
  };
  std::printf("median ms: bench body motion %.3f, RenderExposure %.3f, ApplyExposure %.3f\n",
              median(t_body), median(t_render), median(t_model));
  posecast::bench::JsonLine json("render_profile");
  json.Add("render_exposure_ms", median(t_render)).Add("apply_exposure_ms", median(t_model));
  json.Print();
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  const int reps = argc > 1 ? std::max(3, std::atoi(argv[1])) : 15;
  // "profile": only the adaptive motion-blurred SR4000 exposure, `reps` frames, for perf
  const bool profile = argc > 2 && std::string(argv[2]) == "profile";
  const TriangleMesh body = Mannequin();
  const std::vector<TriangleMesh> room = {
      Quad({-1, -4, 0}, {6, -4, 0}, {-1, 4, 0}, {6, 4, 0}),  // floor
      Quad({4, -4, 0}, {4, 4, 0}, {4, -4, 3}, {4, 4, 3})};   // back wall
  std::printf("scene: body-like mesh of %d triangles (%d vertices), floor and wall; %d reps\n",
              body.triangle_count(), body.vertex_count(), reps);

  if (profile) return ProfileExposure(body, room, reps);
  const double refit_ms = BodyUpdateMs(body, room, RTC_BUILD_QUALITY_REFIT, 3 * reps);
  const double rebuild_ms = BodyUpdateMs(body, room, RTC_BUILD_QUALITY_LOW, 3 * reps);
  std::printf("body update + commit: refit %.3f ms, rebuild (LOW) %.3f ms, rebuild/refit %.2f\n\n",
              refit_ms, rebuild_ms, rebuild_ms / refit_ms);

  posecast::bench::JsonLine json("render");
  std::vector<std::string> adaptive_lines;
  json.Add("refit_ms", refit_ms).Add("rebuild_ms", rebuild_ms);
  std::printf("%-18s %3s %9s %9s %9s %9s %10s %9s %9s %9s %9s %8s %9s\n", "sensor", "thr",
              "ray1 Mr/s", "ray8 Mr/s", "ideal fps", "ideal/r8", "frame fps", "ToF full",
              "ToF adapt", "blur full", "blur adpt", "OSMesa", "Embree/GL");
  for (const char* name : {"sr4000", "azure-kinect-nfov"}) {
    auto preset = LoadSensorPreset(name);
    if (!preset.ok()) {
      std::fprintf(stderr, "%s\n", preset.status().ToString().c_str());
      return 1;
    }
    Camera cam{preset->intrinsics, CameraPose::LookAt({0, 0, 1.1}, {2.5, 0, 1.0})};
    auto model = ToFSensorModel::Create(*preset);
    auto renderer = CreateRenderer(RendererBackend::kEmbree);
    if (!model.ok() || !renderer.ok()) return 1;
    if (!(*renderer)->SetOccluders(room).ok()) return 1;
    // the OSMesa backend on the same scene, for the Embree / OSMesa ratio
    auto raster = CreateRenderer(RendererBackend::kOsMesa);
    if (!raster.ok() || !(*raster)->SetOccluders(room).ok()) return 1;

    RawEmbree raw;
    for (const TriangleMesh& m : room) raw.Add(m);
    raw.Add(body);
    rtcCommitScene(raw.scene);
    raw.Rays(cam);
    const double rays = raw.org.size() / 3.0;
    const int s = preset->noise.subsamples;

    for (int threads : {1, 2}) {
      const double t1 = MedianSeconds(reps, [&] { raw.Trace1(threads); });
      const double t8 = MedianSeconds(reps, [&] { raw.Trace8(threads); });
      TriangleMesh moved;
      int frame = 0;
      RenderOptions opt;
      opt.threads = threads;
      GeometryFrame geometry;
      std::vector<GeometryFrame> subsamples;
      DepthFrame depth;
      // the renderer's per-pixel cost: the same rays as the raw trace, scene unchanged
      (void)(*renderer)->SetBody(body);
      const double ideal =
          MedianSeconds(reps, [&] { (void)(*renderer)->RenderInto(cam, opt, &geometry); });
      // a noise-free frame as a frame loop sees it: body updated (refit) every frame
      const double ideal_frame = MedianSeconds(reps, [&] {
        Sway(body, 0.1 * ++frame, &moved);
        (void)(*renderer)->SetBody(moved);
        (void)(*renderer)->RenderInto(cam, opt, &geometry);
        depth = IdealDepthFrame(geometry);
      });
      // every ToF effect: S x S subsamples everywhere (the full reference) ...
      RenderOptions sub = opt;
      sub.subsamples = s;
      const double tof_full = MedianSeconds(reps, [&] {
        Sway(body, 0.1 * ++frame, &moved);
        (void)(*renderer)->SetBody(moved);
        (void)(*renderer)->RenderSubsamplesInto(cam, sub, &subsamples);
        (void)model->ApplyInto(subsamples, 1, frame, &depth, threads);
      });
      // ... adaptive, and with motion blur (three instants, the body moving) full and adaptive
      ExposureFrame exposure;
      std::vector<TriangleMesh> walk;
      auto exposure_fps = [&](bool blur, bool adaptive) {
        return MedianSeconds(reps, [&] {
          ExposureRequest r = WalkExposure(cam, body, ++frame, blur, s, threads, &walk);
          r.adaptive = adaptive;
          r.edge_threshold_m = preset->noise.edge_threshold_m;
          (void)(*renderer)->RenderExposure(r, &exposure);
          (void)model->ApplyExposure(exposure, 1, frame, &depth, threads);
        });
      };
      const double tof_adaptive = exposure_fps(false, true);
      const double blur_full = exposure_fps(true, false);
      const double blur_adaptive = exposure_fps(true, true);
      // OSMesa: the same body updates and frames (it rasterises on Mesa's own threads)
      GeometryFrame rasterised;
      const double gl = MedianSeconds(reps, [&] {
        Sway(body, 0.1 * ++frame, &moved);
        (void)(*raster)->SetBody(moved);
        (void)(*raster)->RenderInto(cam, opt, &rasterised);
      });
      // the price of multipath (one bounce, 8 x 8 pixel emitters): the adaptive blurred exposure
      // with and without it, measured alternately
      SensorPreset with_mp = *preset;
      with_mp.noise.multipath = true;
      auto mp_model = ToFSensorModel::Create(with_mp);
      if (!mp_model.ok()) return 1;
      const double blur_mp = MedianSeconds(reps, [&] {
        ExposureRequest r = WalkExposure(cam, body, ++frame, true, s, threads, &walk);
        r.adaptive = true;
        r.edge_threshold_m = preset->noise.edge_threshold_m;
        (void)(*renderer)->RenderExposure(r, &exposure);
        (void)mp_model->ApplyExposure(exposure, 1, frame, &depth, threads);
      });
      std::printf("%-18s %3d %9.2f %9.2f %9.1f %9.2f %10.1f %9.1f %9.1f %9.1f %9.1f %8.1f %9.2f\n",
                  name, threads, rays / t1 * 1e-6, rays / t8 * 1e-6, 1 / ideal, t8 / ideal,
                  1 / ideal_frame, 1 / tof_full, 1 / tof_adaptive, 1 / blur_full, 1 / blur_adaptive,
                  1 / gl, gl / ideal_frame);
      std::printf("%-18s %3d multipath on: blur adaptive %.1f fps (%.2f x the time without it)\n",
                  name, threads, 1 / blur_mp, blur_mp / blur_adaptive);
      // e.g. "sr4000_2thr_ideal_fps"
      std::string key = std::string(name) + "_" + std::to_string(threads) + "thr_";
      for (char& c : key)
        if (c == '-') c = '_';
      json.Add(key + "ray1_mrays_s", rays / t1 * 1e-6)
          .Add(key + "ray8_mrays_s", rays / t8 * 1e-6)
          .Add(key + "ideal_fps", 1 / ideal)
          .Add(key + "ideal_over_ray8", t8 / ideal)
          .Add(key + "ideal_frame_fps", 1 / ideal_frame)
          .Add(key + "tof_full_fps", 1 / tof_full)
          .Add(key + "tof_adaptive_fps", 1 / tof_adaptive)
          .Add(key + "tof_blur_full_fps", 1 / blur_full)
          .Add(key + "tof_blur_adaptive_fps", 1 / blur_adaptive)
          .Add(key + "tof_blur_adaptive_multipath_fps", 1 / blur_mp)
          .Add(key + "multipath_time_ratio", blur_mp / blur_adaptive)
          .Add(key + "osmesa_fps", 1 / gl);
    }
    if (std::string(name) != "sr4000") continue;
    // adaptive against full supersampling: the deterministic effects only (no axial noise,
    // dropout or outliers), so that the difference is the sampling's alone
    SensorPreset exact = *preset;
    exact.noise.axial = exact.noise.dropout = exact.noise.outliers = false;
    auto exact_model = ToFSensorModel::Create(exact);
    if (!exact_model.ok()) return 1;
    for (bool blur : {false, true}) {
      const AdaptiveError e = CompareAdaptive(renderer->get(), *exact_model, cam, body, blur, 20);
      const std::string k = blur ? "adaptive_blur_" : "adaptive_";
      adaptive_lines.push_back(
          std::string(blur ? "with motion blur:   " : "without motion blur:") + " supersampled " +
          std::to_string(100 * e.supersampled_fraction).substr(0, 4) +
          " % of pixels, mean |depth difference| " +
          std::to_string(e.mean_abs_depth_mm).substr(0, 6) + " mm, validity differs in " +
          std::to_string(e.validity_mismatches) + " pixels, flying pixels " +
          std::to_string(e.flying_adaptive) + " adaptive vs " + std::to_string(e.flying_full) +
          " full (" +
          std::to_string(100.0 * e.flying_adaptive / std::max<size_t>(1, e.flying_full) - 100)
              .substr(0, 5) +
          " %)");
      json.Add(k + "supersampled_fraction", e.supersampled_fraction)
          .Add(k + "mean_abs_depth_mm", e.mean_abs_depth_mm)
          .Add(k + "validity_mismatches", static_cast<double>(e.validity_mismatches))
          .Add(k + "flying_full", static_cast<double>(e.flying_full))
          .Add(k + "flying_adaptive", static_cast<double>(e.flying_adaptive));
    }
  }
  std::printf(
      "\nideal/r8: Embree renderer over raw rtcIntersect8 on the same rays, scene unchanged "
      "(1.0 = no per-pixel overhead);\nframe: body updated (refit) every frame; ToF: every "
      "effect, S = noise.subsamples per axis, full = every pixel S^2 rays, adapt = only at "
      "edges;\nblur: motion blur over three instants with the body moving 4 cm; "
      "Embree/GL: OSMesa frame time over Embree's\n\nadaptive vs full supersampling, sr4000, "
      "20 frames of the walking mannequin:\n");
  for (const std::string& l : adaptive_lines) std::printf("  %s\n", l.c_str());
  json.Print();
  return 0;
}
