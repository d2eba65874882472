#include "multipath.h"

#include <algorithm>
#include <cmath>

#include <Eigen/Core>

#include "posecast/core/parallel.h"

namespace posecast {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr float kMinDistance = 0.05f;  // metres: nearer blocks are the pixel's own surface
constexpr double kMaxEmitters = 400;

struct Emitter {
  Eigen::Vector3f x = Eigen::Vector3f::Zero(), n = Eigen::Vector3f::Zero();
  float power = 0;  // Phi: rho * Omega * cos^n / pi summed over the block's pixels
  float range = 0;  // |x|: the path from the sensor
};

double Reflectivity(const ToFNoiseParameters& p, uint8_t kind) {
  switch (static_cast<HitKind>(kind)) {
    case HitKind::kBody: return p.reflectivity_body;
    case HitKind::kOccluder: return p.reflectivity_occluder;
    case HitKind::kNothing: break;
  }
  return 0;
}

double Power(double c, int n) {
  double v = 1;
  for (int i = 0; i < n; ++i) v *= c;
  return v;
}

}  // namespace

void ComputeMultipath(const GeometryFrame& g, const CameraIntrinsics& k,
                      const ToFNoiseParameters& p, int block_px, int threads,
                      std::vector<MultipathReturn>* out) {
  // blocks at least block_px wide, and no more than kMaxEmitters of them: the cost is pixels x
  // emitters
  const int w = g.width, h = g.height;
  const int b =
      std::max({1, block_px, static_cast<int>(std::ceil(std::sqrt(double(w) * h / kMaxEmitters)))});
  out->assign(g.pixel_count(), MultipathReturn{});
  // the point, unit normal and solid angle of pixel i
  auto point = [&](size_t i) {
    const Eigen::Vector3d d = k.Unproject(static_cast<double>(i % w), static_cast<double>(i / w));
    return (d * g.depth_m[i]).cast<float>().eval();
  };
  std::vector<Emitter> emitters;
  for (int by = 0; by < h; by += b)
    for (int bx = 0; bx < w; bx += b) {
      Emitter e;
      double weight = 0;
      for (int y = by; y < std::min(h, by + b); ++y)
        for (int x = bx; x < std::min(w, bx + b); ++x) {
          const size_t i = static_cast<size_t>(y) * w + x;
          if (g.hit_kind[i] == 0 || !(g.depth_m[i] > 0)) continue;
          const Eigen::Vector3d ray = k.Unproject(x, y);
          const double axis_cos = 1.0 / ray.norm();
          const double omega = axis_cos * axis_cos * axis_cos / (k.fx * k.fy);
          const double phi = Reflectivity(p, g.hit_kind[i]) * omega *
                             Power(axis_cos, p.illumination_falloff_power) / kPi;
          e.x += point(i) * static_cast<float>(phi);
          e.n += Eigen::Vector3f(g.normal_camera[3 * i], g.normal_camera[3 * i + 1],
                                 g.normal_camera[3 * i + 2]) *
                 static_cast<float>(phi);
          e.power += static_cast<float>(phi);
          weight += phi;
        }
      if (!(weight > 0)) continue;
      e.x /= static_cast<float>(weight);
      if (e.n.norm() < 1e-12f) continue;
      e.n.normalize();
      e.range = e.x.norm();
      emitters.push_back(e);
    }
  const double r_ref2 = p.reference_range_m * p.reference_range_m;
  ParallelFor(
      g.pixel_count(),
      [&](size_t i0, size_t i1) {
        for (size_t i = i0; i < i1; ++i) {
          if (g.hit_kind[i] == 0 || !(g.depth_m[i] > 0)) continue;
          const Eigen::Vector3f xp = point(i);
          const Eigen::Vector3f np(g.normal_camera[3 * i], g.normal_camera[3 * i + 1],
                                   g.normal_camera[3 * i + 2]);
          const float rp = xp.norm();
          double received = 0, path = 0;
          for (const Emitter& e : emitters) {
            const Eigen::Vector3f v = xp - e.x;  // from the emitter to the pixel
            const float d2 = v.squaredNorm();
            if (d2 < kMinDistance * kMinDistance) continue;
            const float d = std::sqrt(d2);
            const float cos_q = e.n.dot(v) / d, cos_p = -np.dot(v) / d;
            if (!(cos_q > 0 && cos_p > 0)) continue;
            const double flux = e.power * cos_q * cos_p / d2;
            received += flux;
            path += flux * (e.range + d + rp);
          }
          if (!(received > 0)) continue;
          const double axis_cos = g.depth_m[i] / rp;
          double a = Reflectivity(p, g.hit_kind[i]) / p.reference_reflectivity * received * r_ref2;
          // the lens's vignetting, not the illumination's fall-off: the emitters light p
          if (p.vignetting) a *= Power(axis_cos, 4);
          (*out)[i] = {static_cast<float>(a), static_cast<float>(0.5 * path / received)};
        }
      },
      threads, 2048);
}

}  // namespace posecast
