#include "embree_trace.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>

#include "posecast/core/parallel.h"

namespace posecast {
namespace {

constexpr int kTile = 8;                   // tile edge, pixels
constexpr int kPacketW = 4, kPacketH = 2;  // one rtcIntersect8 packet
constexpr int kPacket = kPacketW * kPacketH;

// a camera's fixed parts for ray generation, in single precision (a direction error of 1e-7
// moves a hit at 5 m by half a micrometre)
struct RayCamera {
  explicit RayCamera(const Camera& c)
      : k(c.intrinsics),
        R(c.pose.R.cast<float>()),
        Rt(c.pose.R.transpose().cast<float>()),
        origin(c.pose.centre.cast<float>()),
        cx(static_cast<float>(k.cx)),
        cy(static_cast<float>(k.cy)),
        skew(static_cast<float>(k.skew)),
        inv_fx(static_cast<float>(1.0 / k.fx)),
        inv_fy(static_cast<float>(1.0 / k.fy)) {}
  const CameraIntrinsics& k;
  Eigen::Matrix3f R, Rt;
  Eigen::Vector3f origin;
  float cx, cy, skew, inv_fx, inv_fy;
};

// lane j of a packet: the unit-length world ray through pixel position (u, v), so that tfar is the
// range; returns the unit camera-frame direction
Eigen::Vector3f SetRay(const RayCamera& cam, float u, float v, int j, RTCRayHit8* rh) {
  const float y = (v - cam.cy) * cam.inv_fy;
  const float x = (u - cam.cx - cam.skew * y) * cam.inv_fx;
  const Eigen::Vector3f unit = Eigen::Vector3f(x, y, 1.f) / std::sqrt(x * x + y * y + 1.f);
  const Eigen::Vector3f d = cam.Rt * unit;
  rh->ray.org_x[j] = cam.origin.x();
  rh->ray.org_y[j] = cam.origin.y();
  rh->ray.org_z[j] = cam.origin.z();
  rh->ray.dir_x[j] = d.x();
  rh->ray.dir_y[j] = d.y();
  rh->ray.dir_z[j] = d.z();
  rh->ray.tnear[j] = 0.f;
  rh->ray.tfar[j] = std::numeric_limits<float>::infinity();
  rh->ray.time[j] = 0.f;
  rh->ray.mask[j] = 0xFFFFFFFFu;
  rh->ray.id[j] = j;
  rh->ray.flags[j] = 0;
  rh->hit.geomID[j] = RTC_INVALID_GEOMETRY_ID;
  rh->hit.instID[0][j] = RTC_INVALID_GEOMETRY_ID;
  return unit;
}

// what lane j hit, in the camera frame
struct Hit {
  float range = 0, depth = 0, incidence_cos = 0;
  GeometryTag tag;
  uint8_t part = 0;
  Eigen::Vector3f normal =
      Eigen::Vector3f::Zero();  // unit, facing the camera (zero when degenerate)
};

Hit HitOf(const EmbreeScene& scene, const RayCamera& cam, const Eigen::Vector3f& unit,
          const RTCRayHit8& rh, int j) {
  Hit h;
  h.tag = scene.TagOf(rh.hit.geomID[j]);
  h.range = rh.ray.tfar[j];
  h.depth = h.range * unit.z();  // z = range * dir_z / |dir| with dir_z = 1
  if (h.tag.kind == HitKind::kBody)
    h.part = scene.PartAt(rh.hit.primID[j], rh.hit.u[j], rh.hit.v[j]);
  Eigen::Vector3f n = cam.R * Eigen::Vector3f(rh.hit.Ng_x[j], rh.hit.Ng_y[j], rh.hit.Ng_z[j]);
  const float nn2 = n.squaredNorm();
  if (nn2 > 0) {
    n /= std::sqrt(nn2);
    const float c = n.dot(unit);
    if (c > 0) n = -n;  // face the camera
    h.normal = n;
    h.incidence_cos = std::min(1.f, std::abs(c));
  }
  return h;
}

void TraceTile(const PixelPass& pass, const RayCamera& cam, int x0, int y0) {
  const EmbreeScene& scene = *pass.scene;
  const CameraIntrinsics& k = cam.k;
  GeometryFrame& f = *pass.frame;
  const int x1 = std::min(x0 + kTile, k.width), y1 = std::min(y0 + kTile, k.height);
  const float du = static_cast<float>(pass.du), dv = static_cast<float>(pass.dv);
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  context.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
  for (int py = y0; py < y1; py += kPacketH) {
    for (int px = x0; px < x1; px += kPacketW) {
      alignas(32) int valid[kPacket];
      RTCRayHit8 rh;
      Eigen::Vector3f unit[kPacket];
      for (int j = 0; j < kPacket; ++j) {
        const int x = px + j % kPacketW, y = py + j / kPacketW;
        valid[j] = (x < x1 && y < y1) ? -1 : 0;
        unit[j] = SetRay(cam, x + du, y + dv, j, &rh);
      }
      rtcIntersect8(valid, scene.scene, &context, &rh);
      for (int j = 0; j < kPacket; ++j) {
        if (!valid[j] || rh.hit.geomID[j] == RTC_INVALID_GEOMETRY_ID) continue;
        const int x = px + j % kPacketW, y = py + j / kPacketW;
        const size_t i = static_cast<size_t>(y) * k.width + x;
        if (!pass.labels) {
          f.range_m[i] = rh.ray.tfar[j];
          f.depth_m[i] = rh.ray.tfar[j] * unit[j].z();
          f.hit_kind[i] = static_cast<uint8_t>(scene.TagOf(rh.hit.geomID[j]).kind);
          continue;
        }
        const Hit h = HitOf(scene, cam, unit[j], rh, j);
        f.range_m[i] = h.range;
        f.depth_m[i] = h.depth;
        f.hit_kind[i] = static_cast<uint8_t>(h.tag.kind);
        if (h.tag.kind == HitKind::kOccluder) f.occluder_id[i] = h.tag.occluder_index;
        f.body_part[i] = h.part;
        f.normal_camera[3 * i + 0] = h.normal.x();
        f.normal_camera[3 * i + 1] = h.normal.y();
        f.normal_camera[3 * i + 2] = h.normal.z();
        f.incidence_cos[i] = h.incidence_cos;
      }
    }
  }
}

}  // namespace

uint8_t EmbreeScene::PartAt(unsigned prim, float u, float v) const {
  if (body_part->empty() || 3 * static_cast<size_t>(prim) + 2 >= body_indices->size()) return 0;
  const float w[3] = {1.f - u - v, u, v};
  const int best = w[0] >= w[1] ? (w[0] >= w[2] ? 0 : 2) : (w[1] >= w[2] ? 1 : 2);
  return (*body_part)[(*body_indices)[3 * prim + best]];
}

void ResetGeometryFrame(int width, int height, GeometryFrame* f) {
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

void TracePixelPasses(const std::vector<PixelPass>& passes, int threads) {
  if (passes.empty()) return;
  std::vector<RayCamera> cams;
  cams.reserve(passes.size());
  for (const PixelPass& p : passes) cams.emplace_back(*p.camera);
  const CameraIntrinsics& k = passes[0].camera->intrinsics;
  const int tiles_x = (k.width + kTile - 1) / kTile, tiles_y = (k.height + kTile - 1) / kTile;
  const size_t tiles = static_cast<size_t>(tiles_x) * tiles_y;
  if (threads <= 0) threads = DefaultThreadCount();
  // workers take tiles from a shared counter; each tile writes only its own pixels
  std::atomic<size_t> next{0};
  ParallelFor(
      static_cast<size_t>(threads),
      [&](size_t, size_t) {
        for (size_t t; (t = next.fetch_add(1)) < tiles;) {
          const int x0 = static_cast<int>(t % tiles_x) * kTile;
          const int y0 = static_cast<int>(t / tiles_x) * kTile;
          for (size_t p = 0; p < passes.size(); ++p) {
            const PixelPass& pass = passes[p];
            if (x0 + kTile <= pass.x0 || x0 >= pass.x1 || y0 + kTile <= pass.y0 || y0 >= pass.y1)
              continue;
            TraceTile(pass, cams[p], x0, y0);
          }
        }
      },
      threads, 1);
}

void TraceExposureSamples(const std::vector<const EmbreeScene*>& scenes,
                          const EmbreeScene* centre_scene, const ExposureRequest& request,
                          const std::vector<uint32_t>& pixels, int samples_per_pixel,
                          ExposureFrame* out) {
  const int s = request.subsamples, s2 = s * s, instants = request.instants();
  const int n = samples_per_pixel;
  const int width = request.cameras[0].intrinsics.width;
  const Camera& centre_camera = request.centre_camera;
  // one packet traces one instant's scene: the samples go instant by instant
  for (int k = 0; k < instants; ++k) {
    const EmbreeScene& scene = *scenes[k];
    const RayCamera cam(request.cameras[k]);
    // a sample at the pixel centre of the centre frame's scene and camera is its centre ray
    const bool centre_instant = scenes[k] == centre_scene &&
                                request.cameras[k].pose.R == centre_camera.pose.R &&
                                request.cameras[k].pose.centre == centre_camera.pose.centre;
    std::vector<int> js;  // the sample indices of instant k that need a ray
    std::vector<float> du, dv;
    for (int j = 0; j < n; ++j) {
      if (ExposureSampleInstant(j, s, instants) != k) continue;
      const double ox = SubsampleOffset(j % s2 % s, s), oy = SubsampleOffset(j % s2 / s, s);
      if (centre_instant && ox == 0 && oy == 0) {
        for (uint32_t i : pixels) out->samples[out->first[i] + j] = SampleOf(out->centre, i);
        continue;
      }
      js.push_back(j);
      du.push_back(static_cast<float>(ox));
      dv.push_back(static_cast<float>(oy));
    }
    const size_t per_pixel = js.size();
    if (per_pixel == 0) continue;
    const size_t total = pixels.size() * per_pixel;
    const size_t packets = (total + kPacket - 1) / kPacket;
    ParallelFor(
        packets,
        [&](size_t p0, size_t p1) {
          RTCIntersectContext context;
          rtcInitIntersectContext(&context);
          context.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
          for (size_t p = p0; p < p1; ++p) {
            alignas(32) int valid[kPacket];
            RTCRayHit8 rh;
            Eigen::Vector3f unit[kPacket];
            for (int l = 0; l < kPacket; ++l) {
              const size_t q = p * kPacket + l;
              valid[l] = q < total ? -1 : 0;
              const size_t qq = q < total ? q : total - 1;
              const uint32_t i = pixels[qq / per_pixel];
              const size_t m = qq % per_pixel;
              unit[l] = SetRay(cam, static_cast<float>(i % width) + du[m],
                               static_cast<float>(i / width) + dv[m], l, &rh);
            }
            rtcIntersect8(valid, scene.scene, &context, &rh);
            for (int l = 0; l < kPacket; ++l) {
              const size_t q = p * kPacket + l;
              if (!valid[l]) continue;
              const uint32_t i = pixels[q / per_pixel];
              PixelSample& ps = out->samples[out->first[i] + js[q % per_pixel]];
              ps = PixelSample{};
              if (rh.hit.geomID[l] == RTC_INVALID_GEOMETRY_ID) continue;
              const Hit h = HitOf(scene, cam, unit[l], rh, l);
              ps.range_m = h.range;
              ps.depth_m = h.depth;
              ps.incidence_cos = h.incidence_cos;
              ps.hit_kind = static_cast<uint8_t>(h.tag.kind);
              ps.body_part = h.part;
            }
          }
        },
        request.threads, 16);
  }
}

size_t CountBodyPixelsAlone(const EmbreeScene& scene, const Camera& camera,
                            const GeometryFrame& frame, int x0, int y0, int x1, int y1,
                            int threads) {
  const RayCamera cam(camera);
  x0 = std::max(x0, 0), y0 = std::max(y0, 0);
  x1 = std::min(x1, frame.width), y1 = std::min(y1, frame.height);
  if (x0 >= x1 || y0 >= y1) return 0;
  const size_t w = static_cast<size_t>(x1 - x0), n = w * static_cast<size_t>(y1 - y0);
  std::atomic<size_t> count{0};
  ParallelFor(
      n,
      [&](size_t q0, size_t q1) {
        RTCIntersectContext context;
        rtcInitIntersectContext(&context);
        size_t c = 0;
        for (size_t q = q0; q < q1; ++q) {
          const size_t i = (y0 + q / w) * static_cast<size_t>(frame.width) + x0 + q % w;
          const auto kind = static_cast<HitKind>(frame.hit_kind[i]);
          if (kind == HitKind::kBody) ++c;
          if (kind != HitKind::kOccluder) continue;
          RTCRayHit8 scratch;
          SetRay(cam, static_cast<float>(i % frame.width), static_cast<float>(i / frame.width), 0,
                 &scratch);
          const Eigen::Vector3f d(scratch.ray.dir_x[0], scratch.ray.dir_y[0], scratch.ray.dir_z[0]);
          float tnear = frame.range_m[i];
          // past each occluder surface in turn until the body, nothing, or a bound of layers
          for (int layer = 0; layer < 64; ++layer) {
            RTCRayHit rh;
            rh.ray.org_x = cam.origin.x();
            rh.ray.org_y = cam.origin.y();
            rh.ray.org_z = cam.origin.z();
            rh.ray.dir_x = d.x();
            rh.ray.dir_y = d.y();
            rh.ray.dir_z = d.z();
            rh.ray.tnear = std::nextafter(tnear, std::numeric_limits<float>::infinity()) + 1e-5f;
            rh.ray.tfar = std::numeric_limits<float>::infinity();
            rh.ray.time = 0.f;
            rh.ray.mask = 0xFFFFFFFFu;
            rh.ray.flags = 0;
            rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
            rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
            rtcIntersect1(scene.scene, &context, &rh);
            if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) break;
            const HitKind k = scene.TagOf(rh.hit.geomID).kind;
            if (k == HitKind::kBody) {
              ++c;
              break;
            }
            tnear = rh.ray.tfar;
          }
        }
        count += c;
      },
      threads, 512);
  return count.load();
}

}  // namespace posecast
