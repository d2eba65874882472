// Both backends through CreateRenderer: the same analytic truths, and the same pixels.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <vector>

#include <gtest/gtest.h>

#include "posecast/core/joints.h"
#include "posecast/renderer/renderer.h"
#include "posecast/testing/test_scenes.h"

namespace posecast {
namespace {

using testing::Merge;
using testing::Quad;

// A UV sphere whose vertex parts split it into an upper and a lower half.
TriangleMesh UvSphere(const Eigen::Vector3d& centre, double r, int rings, int segments) {
  TriangleMesh m;
  std::vector<Eigen::Vector3f> v;
  for (int i = 0; i <= rings; ++i) {
    const double theta = M_PI * i / rings;
    for (int j = 0; j < segments; ++j) {
      const double phi = 2 * M_PI * j / segments;
      v.push_back((centre + r * Eigen::Vector3d(std::sin(theta) * std::cos(phi),
                                                std::sin(theta) * std::sin(phi), std::cos(theta)))
                      .cast<float>());
      m.vertex_part.push_back(
          static_cast<uint8_t>(i < rings / 2 ? BodyPart::kHead : BodyPart::kTorso));
    }
  }
  std::vector<Eigen::Matrix<uint32_t, 3, 1>> t;
  for (int i = 0; i < rings; ++i) {
    for (int j = 0; j < segments; ++j) {
      const uint32_t a = i * segments + j, b = i * segments + (j + 1) % segments;
      const uint32_t c = a + segments, d = b + segments;
      if (i > 0) t.push_back({a, c, b});
      if (i < rings - 1) t.push_back({b, c, d});
    }
  }
  m.vertices.resize(3, v.size());
  for (size_t i = 0; i < v.size(); ++i) m.vertices.col(i) = v[i];
  m.triangles.resize(3, t.size());
  for (size_t i = 0; i < t.size(); ++i) m.triangles.col(i) = t[i];
  return m;
}

Camera Sensor() {
  Camera c;
  c.intrinsics = CameraIntrinsics::FromFov(176, 144, 56, 45);
  c.intrinsics.skew = 0.8;
  c.intrinsics.cx += 1.7;
  c.pose = CameraPose::LookAt({0.3, -0.2, 1.3}, {0, 2.5, 1.0});
  return c;
}

// a body-like scene: a sphere "head", a slanted "torso" panel, an "arm" panel, and an occluder
void SetScene(DepthRenderer* r) {
  TriangleMesh body =
      Merge({UvSphere({0, 2.6, 1.6}, 0.18, 48, 96),
             Quad({-0.25, 2.7, 0.6}, {0.5, 0.15, 0}, {0, 0, 0.8}, BodyPart::kTorso),
             Quad({0.3, 2.5, 0.9}, {0.45, -0.2, 0.1}, {0, 0.05, 0.12}, BodyPart::kLeftUpperArm)});
  ASSERT_TRUE(r->SetBody(body).ok());
  ASSERT_TRUE(
      r->SetOccluders({Quad({-0.7, 1.8, 0.2}, {0.6, 0, 0}, {0, -0.1, 0.7}, BodyPart::kNone)}).ok());
}

class BackendTest : public ::testing::TestWithParam<RendererBackend> {};

TEST_P(BackendTest, PlaneAtTwoMetres) {
  auto r = CreateRenderer(GetParam());
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  EXPECT_EQ((*r)->backend(), GetParam());
  ASSERT_TRUE((*r)->SetBody(Quad({-10, 2, -10}, {20, 0, 0}, {0, 0, 22}, BodyPart::kTorso)).ok());
  Camera camera = Sensor();
  camera.pose = CameraPose::LookAt({0, 0, 1}, {0, 5, 1});
  auto f = (*r)->Render(camera);
  ASSERT_TRUE(f.ok()) << f.status().ToString();
  for (int v = 0; v < f->height; ++v) {
    for (int u = 0; u < f->width; ++u) {
      const size_t i = static_cast<size_t>(v) * f->width + u;
      ASSERT_NEAR(f->depth_m[i], 2.0, 1e-4) << u << "," << v;
      ASSERT_NEAR(f->range_m[i], 2.0 * camera.intrinsics.Unproject(u, v).norm(), 1e-4);
      ASSERT_EQ(f->body_part[i], static_cast<uint8_t>(BodyPart::kTorso));
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Backends, BackendTest,
                         ::testing::Values(RendererBackend::kEmbree, RendererBackend::kOsMesa),
                         [](const auto& info) { return RendererBackendName(info.param); });

// A pixel is interior when every pixel within 2 of it has the same hit kind, occluder and body
// part in both frames.
bool Interior(const GeometryFrame& a, const GeometryFrame& b, int u, int v) {
  const size_t i = static_cast<size_t>(v) * a.width + u;
  for (int dv = -2; dv <= 2; ++dv) {
    for (int du = -2; du <= 2; ++du) {
      const int uu = u + du, vv = v + dv;
      if (uu < 0 || vv < 0 || uu >= a.width || vv >= a.height) return false;
      const size_t j = static_cast<size_t>(vv) * a.width + uu;
      for (const GeometryFrame* f : {&a, &b}) {
        if (f->hit_kind[j] != a.hit_kind[i] || f->occluder_id[j] != a.occluder_id[i] ||
            f->body_part[j] != a.body_part[i]) {
          return false;
        }
      }
    }
  }
  return true;
}

TEST(BackendCrossCheckTest, EmbreeAndOsMesaSeeTheSameScene) {
  auto embree = CreateRenderer(RendererBackend::kEmbree);
  auto osmesa = CreateRenderer(RendererBackend::kOsMesa);
  ASSERT_TRUE(embree.ok()) << embree.status().ToString();
  ASSERT_TRUE(osmesa.ok()) << osmesa.status().ToString();
  SetScene(embree->get());
  SetScene(osmesa->get());
  const Camera camera = Sensor();
  auto a = (*embree)->Render(camera);
  auto b = (*osmesa)->Render(camera);
  ASSERT_TRUE(a.ok()) << a.status().ToString();
  ASSERT_TRUE(b.ok()) << b.status().ToString();

  std::vector<double> dz;
  size_t same_kind = 0, same_part = 0, hits = 0;
  std::map<int, int> interior_parts;
  double normal_worst = 0;
  for (int v = 0; v < a->height; ++v) {
    for (int u = 0; u < a->width; ++u) {
      const size_t i = static_cast<size_t>(v) * a->width + u;
      same_kind += a->hit_kind[i] == b->hit_kind[i];
      if (a->hit_kind[i] == static_cast<uint8_t>(HitKind::kNothing)) continue;
      ++hits;
      same_part += a->body_part[i] == b->body_part[i];
      if (a->hit_kind[i] != static_cast<uint8_t>(HitKind::kBody) || !Interior(*a, *b, u, v)) {
        continue;
      }
      dz.push_back(std::abs(a->depth_m[i] - b->depth_m[i]));
      ++interior_parts[a->body_part[i]];
      const Eigen::Vector3f na(&a->normal_camera[3 * i]), nb(&b->normal_camera[3 * i]);
      normal_worst = std::max(normal_worst, 1.0 - na.dot(nb));
    }
  }
  // all three body parts and enough pixels take part
  ASSERT_EQ(interior_parts.size(), 3u);
  ASSERT_GT(dz.size(), 1000u);
  std::sort(dz.begin(), dz.end());
  const double median = dz[dz.size() / 2], p99 = dz[dz.size() * 99 / 100];
  std::printf(
      "body interior pixels %zu: median |dz| %.3g m, 99th percentile %.3g m, max %.3g m; "
      "hit kind agrees on %.2f%% of pixels, body part on %.2f%% of hits\n",
      dz.size(), median, p99, dz.back(), 100.0 * same_kind / a->pixel_count(),
      100.0 * same_part / hits);
  EXPECT_LT(median, 1e-3);
  EXPECT_LT(p99, 1e-3);
  EXPECT_LT(normal_worst, 1e-3);
  // edges may differ by a pixel, nothing more
  EXPECT_GT(static_cast<double>(same_kind) / a->pixel_count(), 0.99);
  EXPECT_GT(static_cast<double>(same_part) / hits, 0.98);
}

}  // namespace
}  // namespace posecast
