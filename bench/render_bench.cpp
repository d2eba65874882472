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

}  // namespace

int main(int argc, char** argv) {
  const int reps = argc > 1 ? std::max(3, std::atoi(argv[1])) : 15;
  const TriangleMesh body = Mannequin();
  const std::vector<TriangleMesh> room = {
      Quad({-1, -4, 0}, {6, -4, 0}, {-1, 4, 0}, {6, 4, 0}),  // floor
      Quad({4, -4, 0}, {4, 4, 0}, {4, -4, 3}, {4, 4, 3})};   // back wall
  std::printf("scene: body-like mesh of %d triangles (%d vertices), floor and wall; %d reps\n",
              body.triangle_count(), body.vertex_count(), reps);

  const double refit_ms = BodyUpdateMs(body, room, RTC_BUILD_QUALITY_REFIT, 3 * reps);
  const double rebuild_ms = BodyUpdateMs(body, room, RTC_BUILD_QUALITY_LOW, 3 * reps);
  std::printf("body update + commit: refit %.3f ms, rebuild (LOW) %.3f ms, rebuild/refit %.2f\n\n",
              refit_ms, rebuild_ms, rebuild_ms / refit_ms);

  posecast::bench::JsonLine json("render");
  json.Add("refit_ms", refit_ms).Add("rebuild_ms", rebuild_ms);
  std::printf("%-18s %3s %10s %10s %11s %11s %11s %9s %10s %10s\n", "sensor", "thr", "ray1 Mr/s",
              "ray8 Mr/s", "ideal fps", "ToF S^2 fps", "ideal/ray8", "2thr/1thr", "OSMesa fps",
              "Embree/GL");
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

    double ideal_fps_1 = 0;
    for (int threads : {1, 2}) {
      const double t1 = MedianSeconds(reps, [&] { raw.Trace1(threads); });
      const double t8 = MedianSeconds(reps, [&] { raw.Trace8(threads); });
      TriangleMesh moved;
      int frame = 0;
      RenderOptions opt;
      opt.threads = threads;
      // noise off: one centre ray per pixel, body updated every frame
      GeometryFrame geometry;
      std::vector<GeometryFrame> subsamples;
      DepthFrame depth;
      const double ideal = MedianSeconds(reps, [&] {
        Sway(body, 0.1 * ++frame, &moved);
        (void)(*renderer)->SetBody(moved);
        (void)(*renderer)->RenderInto(cam, opt, &geometry);
        depth = IdealDepthFrame(geometry);
      });
      // noise on: S x S subsamples and the full ToF model
      RenderOptions sub = opt;
      sub.subsamples = preset->noise.subsamples;
      const double tof = MedianSeconds(reps, [&] {
        Sway(body, 0.1 * ++frame, &moved);
        (void)(*renderer)->SetBody(moved);
        (void)(*renderer)->RenderSubsamplesInto(cam, sub, &subsamples);
        (void)model->ApplyInto(subsamples, 1, frame, &depth, threads);
      });
      // OSMesa: the same body updates and frames (it rasterises on Mesa's own threads)
      GeometryFrame rasterised;
      const double gl = MedianSeconds(reps, [&] {
        Sway(body, 0.1 * ++frame, &moved);
        (void)(*raster)->SetBody(moved);
        (void)(*raster)->RenderInto(cam, opt, &rasterised);
      });
      if (threads == 1) ideal_fps_1 = 1 / ideal;
      std::printf("%-18s %3d %10.2f %10.2f %11.1f %11.1f %11.2f %9s %10.1f %10.2f\n", name, threads,
                  rays / t1 * 1e-6, rays / t8 * 1e-6, 1 / ideal, 1 / tof, (1 / ideal) / (1 / t8),
                  threads == 1 ? "-" : std::to_string(1 / ideal / ideal_fps_1).substr(0, 4).c_str(),
                  1 / gl, gl / ideal);
      // e.g. "sr4000_2thr_ideal_fps"
      std::string key = std::string(name) + "_" + std::to_string(threads) + "thr_";
      for (char& c : key)
        if (c == '-') c = '_';
      json.Add(key + "ray1_mrays_s", rays / t1 * 1e-6)
          .Add(key + "ray8_mrays_s", rays / t8 * 1e-6)
          .Add(key + "ideal_fps", 1 / ideal)
          .Add(key + "tof_fps", 1 / tof)
          .Add(key + "ideal_over_ray8", (1 / ideal) / (1 / t8))
          .Add(key + "osmesa_fps", 1 / gl);
    }
  }
  std::printf(
      "\nideal/ray8: renderer frames/s over raw rtcIntersect8 frames/s on the same rays "
      "(1.0 = no per-pixel overhead); ToF uses S = noise.subsamples per axis;\n"
      "Embree/GL: Embree ideal frames/s over OSMesa frames/s on the same scene\n");
  json.Print();
  return 0;
}
