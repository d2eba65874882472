// The OSMesa backend against analytic scenes: planes, a sphere, occluders and labels.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "posecast/core/joints.h"
#include "posecast/renderer/renderer.h"
#include "posecast/testing/test_scenes.h"

namespace posecast {
namespace {

using testing::Merge;
using testing::Quad;

// A rectangle with corner `origin` and edges `ex`, `ey` (world, metres), two triangles.
// An icosphere: every vertex exactly on the sphere, facets inside it.
TriangleMesh Icosphere(const Eigen::Vector3d& centre, double radius, int subdivisions) {
  const double g = (1 + std::sqrt(5.0)) / 2;
  std::vector<Eigen::Vector3d> v = {{-1, g, 0}, {1, g, 0}, {-1, -g, 0}, {1, -g, 0},
                                    {0, -1, g}, {0, 1, g}, {0, -1, -g}, {0, 1, -g},
                                    {g, 0, -1}, {g, 0, 1}, {-g, 0, -1}, {-g, 0, 1}};
  for (auto& p : v) p.normalize();
  std::vector<Eigen::Vector3i> f = {{0, 11, 5}, {0, 5, 1},  {0, 1, 7},   {0, 7, 10}, {0, 10, 11},
                                    {1, 5, 9},  {5, 11, 4}, {11, 10, 2}, {10, 7, 6}, {7, 1, 8},
                                    {3, 9, 4},  {3, 4, 2},  {3, 2, 6},   {3, 6, 8},  {3, 8, 9},
                                    {4, 9, 5},  {2, 4, 11}, {6, 2, 10},  {8, 6, 7},  {9, 8, 1}};
  for (int s = 0; s < subdivisions; ++s) {
    std::vector<Eigen::Vector3i> next;
    std::map<std::pair<int, int>, int> mid;
    auto midpoint = [&](int a, int b) {
      const auto key = std::minmax(a, b);
      auto it = mid.find(key);
      if (it != mid.end()) return it->second;
      v.push_back((v[a] + v[b]).normalized());
      mid[key] = static_cast<int>(v.size()) - 1;
      return static_cast<int>(v.size()) - 1;
    };
    for (const auto& t : f) {
      const int a = midpoint(t[0], t[1]), b = midpoint(t[1], t[2]), c = midpoint(t[2], t[0]);
      next.insert(next.end(), {{t[0], a, c}, {t[1], b, a}, {t[2], c, b}, {a, b, c}});
    }
    f = next;
  }
  TriangleMesh m;
  m.vertices.resize(3, v.size());
  for (size_t i = 0; i < v.size(); ++i) m.vertices.col(i) = (centre + radius * v[i]).cast<float>();
  m.triangles.resize(3, f.size());
  for (size_t i = 0; i < f.size(); ++i) m.triangles.col(i) = f[i].cast<uint32_t>();
  m.vertex_part.assign(v.size(), static_cast<uint8_t>(BodyPart::kHead));
  return m;
}

// A 176 x 144 sensor at (0, 0, 1) looking along +Y: camera x = world x, y = -world z,
// z = world y. Skew and an off-centre principal point check that K is used exactly.
Camera SensorCamera(double skew = 0) {
  Camera c;
  c.intrinsics = CameraIntrinsics::FromFov(176, 144, 60, 48);
  c.intrinsics.skew = skew;
  c.intrinsics.cx += 3.25;
  c.intrinsics.cy -= 2.5;
  c.pose = CameraPose::LookAt({0, 0, 1}, {0, 5, 1});
  return c;
}

std::unique_ptr<DepthRenderer> MakeRenderer() {
  auto r = CreateRenderer(RendererBackend::kOsMesa);
  EXPECT_TRUE(r.ok()) << r.status().ToString();
  return r.ok() ? std::move(r).value() : nullptr;
}

// A wall at world y = y_m covering the whole view.
TriangleMesh Wall(double y_m, uint8_t part = static_cast<uint8_t>(BodyPart::kTorso)) {
  return Quad({-10, y_m, -10}, {20, 0, 0}, {0, 0, 22}, part);
}

TEST(OsMesaRendererTest, PlaneAtTwoMetresIsExact) {
  auto renderer = MakeRenderer();
  ASSERT_NE(renderer, nullptr);
  EXPECT_EQ(renderer->backend(), RendererBackend::kOsMesa);
  ASSERT_TRUE(renderer->SetBody(Wall(2.0)).ok());
  for (double skew : {0.0, 1.5}) {
    const Camera camera = SensorCamera(skew);
    auto frame = renderer->Render(camera);
    ASSERT_TRUE(frame.ok()) << frame.status().ToString();
    ASSERT_EQ(frame->width, 176);
    ASSERT_EQ(frame->height, 144);
    double worst = 0;
    for (int v = 0; v < frame->height; ++v) {
      for (int u = 0; u < frame->width; ++u) {
        const size_t i = static_cast<size_t>(v) * frame->width + u;
        ASSERT_EQ(frame->hit_kind[i], static_cast<uint8_t>(HitKind::kBody)) << u << "," << v;
        worst = std::max(worst, std::abs(frame->depth_m[i] - 2.0));
        const Eigen::Vector3d ray = camera.intrinsics.Unproject(u, v);
        EXPECT_NEAR(frame->range_m[i], frame->depth_m[i] * ray.norm(), 1e-5);
        // the wall's normal faces the camera: -z in the camera frame
        EXPECT_NEAR(frame->normal_camera[3 * i + 2], -1.0, 1e-6);
        EXPECT_NEAR(frame->incidence_cos[i], 1.0 / ray.norm(), 1e-6);
        EXPECT_EQ(frame->body_part[i], static_cast<uint8_t>(BodyPart::kTorso));
      }
    }
    EXPECT_LT(worst, 1e-4) << "skew " << skew;
    EXPECT_LT(worst, 1e-6) << "float precision expected, skew " << skew;
    std::printf("plane at 2 m, skew %.2f: worst |z - 2| = %.3g m\n", skew, worst);
  }
}

TEST(OsMesaRendererTest, SphereMatchesClosedFormAwayFromSilhouette) {
  auto renderer = MakeRenderer();
  ASSERT_NE(renderer, nullptr);
  const Eigen::Vector3d centre_world(0.1, 2.5, 1.05);
  const double radius = 0.3;
  ASSERT_TRUE(renderer->SetBody(Icosphere(centre_world, radius, 5)).ok());
  const Camera camera = SensorCamera(0.75);
  auto frame = renderer->Render(camera);
  ASSERT_TRUE(frame.ok()) << frame.status().ToString();
  const Eigen::Vector3d c = camera.pose.WorldToCamera(centre_world);
  int interior = 0, outside = 0;
  double worst = 0;
  for (int v = 0; v < frame->height; ++v) {
    for (int u = 0; u < frame->width; ++u) {
      const size_t i = static_cast<size_t>(v) * frame->width + u;
      const Eigen::Vector3d d = camera.intrinsics.Unproject(u, v);
      // |t d - c| = r: t^2 d.d - 2 t d.c + c.c - r^2 = 0, nearest root
      const double a = d.dot(d), b = d.dot(c), disc = b * b - a * (c.dot(c) - radius * radius);
      const double miss = (c - d * (b / a)).norm();  // distance of the ray from the centre
      if (miss < 0.9 * radius) {
        const double t = (b - std::sqrt(disc)) / a;
        ASSERT_EQ(frame->hit_kind[i], static_cast<uint8_t>(HitKind::kBody)) << u << "," << v;
        worst = std::max(worst, std::abs(frame->depth_m[i] - t));
        // facets lie inside the sphere, so they are never nearer than it
        EXPECT_GT(frame->depth_m[i], t - 1e-6);
        EXPECT_NEAR(frame->range_m[i], frame->depth_m[i] * d.norm(), 1e-5);
        // a flat facet's normal is close to the sphere's radial direction
        const Eigen::Vector3d radial = (t * d - c).normalized();
        const Eigen::Vector3d n(frame->normal_camera[3 * i], frame->normal_camera[3 * i + 1],
                                frame->normal_camera[3 * i + 2]);
        EXPECT_GT(n.dot(radial), 0.999);
        ++interior;
      } else if (miss > 1.05 * radius) {
        EXPECT_EQ(frame->hit_kind[i], static_cast<uint8_t>(HitKind::kNothing)) << u << "," << v;
        EXPECT_EQ(frame->depth_m[i], 0.f);
        ++outside;
      }
    }
  }
  EXPECT_GT(interior, 700);
  EXPECT_GT(outside, 10000);
  EXPECT_LT(worst, 1e-3);
  std::printf("sphere: %d interior pixels, worst |z - closed form| = %.3g m\n", interior, worst);
}

// Whether the ray through (u, v) hits the rectangle {origin + s ex + t ey}, decided only when
// it is farther than `margin_px` pixels from the edge; returns -1 when undecided, else 0 / 1.
int RectangleCovers(const Camera& camera, int u, int v, const Eigen::Vector3d& origin,
                    const Eigen::Vector3d& ex, const Eigen::Vector3d& ey, double* z) {
  const Eigen::Vector3d o = camera.pose.WorldToCamera(origin);
  const Eigen::Vector3d a = camera.pose.R * ex, b = camera.pose.R * ey;
  const Eigen::Vector3d n = a.cross(b), d = camera.intrinsics.Unproject(u, v);
  const double t = n.dot(o) / n.dot(d);
  *z = t;
  const Eigen::Vector3d p = t * d - o;
  const double s = p.dot(a) / a.squaredNorm(), q = p.dot(b) / b.squaredNorm();
  // one pixel at depth t is about t / fx metres
  const double px = 1.0 * t / camera.intrinsics.fx;
  const double ms = px / a.norm(), mq = px / b.norm();
  if (s > ms && s < 1 - ms && q > mq && q < 1 - mq) return 1;
  if (s < -ms || s > 1 + ms || q < -mq || q > 1 + mq) return 0;
  return -1;
}

TEST(OsMesaRendererTest, OccludersHideWhatGeometryPredicts) {
  auto renderer = MakeRenderer();
  ASSERT_NE(renderer, nullptr);
  ASSERT_TRUE(renderer->SetBody(Wall(3.0)).ok());
  const Eigen::Vector3d o0(-0.6, 1.5, 0.7), x0(0.5, 0, 0), y0(0, 0, 0.45);
  const Eigen::Vector3d o1(0.1, 2.0, 0.9), x1(0.6, 0.2, 0), y1(0, 0, 0.5);  // slanted
  ASSERT_TRUE(renderer->SetOccluders({Quad(o0, x0, y0), Quad(o1, x1, y1)}).ok());
  const Camera camera = SensorCamera(1.0);
  auto frame = renderer->Render(camera);
  ASSERT_TRUE(frame.ok()) << frame.status().ToString();
  int hidden[2] = {0, 0}, visible = 0;
  for (int v = 0; v < frame->height; ++v) {
    for (int u = 0; u < frame->width; ++u) {
      const size_t i = static_cast<size_t>(v) * frame->width + u;
      double z0, z1;
      const int c0 = RectangleCovers(camera, u, v, o0, x0, y0, &z0);
      const int c1 = RectangleCovers(camera, u, v, o1, x1, y1, &z1);
      if (c0 < 0 || c1 < 0) continue;
      // the two occluders do not overlap in this view, so at most one covers a pixel
      ASSERT_FALSE(c0 == 1 && c1 == 1);
      if (c0 == 1 || c1 == 1) {
        const int id = c0 == 1 ? 0 : 1;
        ASSERT_EQ(frame->hit_kind[i], static_cast<uint8_t>(HitKind::kOccluder)) << u << "," << v;
        EXPECT_EQ(frame->occluder_id[i], id);
        EXPECT_EQ(frame->body_part[i], 0);
        EXPECT_NEAR(frame->depth_m[i], id == 0 ? z0 : z1, 1e-5);
        ++hidden[id];
      } else {
        ASSERT_EQ(frame->hit_kind[i], static_cast<uint8_t>(HitKind::kBody)) << u << "," << v;
        EXPECT_NEAR(frame->depth_m[i], 3.0, 1e-5);
        ++visible;
      }
    }
  }
  EXPECT_GT(hidden[0], 300);
  EXPECT_GT(hidden[1], 300);
  EXPECT_GT(visible, 10000);
}

TEST(OsMesaRendererTest, LabelsFollowVertexParts) {
  auto renderer = MakeRenderer();
  ASSERT_NE(renderer, nullptr);
  const uint8_t head = static_cast<uint8_t>(BodyPart::kHead);
  const uint8_t leg = static_cast<uint8_t>(BodyPart::kLeftLowerLeg);
  // two body parts side by side at 2 m with a gap between them, one mesh
  const Eigen::Vector3d ex(0.4, 0, 0), ey(0, 0, 0.6);
  ASSERT_TRUE(
      renderer
          ->SetBody(Merge({Quad({-0.5, 2, 0.7}, ex, ey, head), Quad({0.1, 2, 0.7}, ex, ey, leg)}))
          .ok());
  const Camera camera = SensorCamera();
  auto frame = renderer->Render(camera);
  ASSERT_TRUE(frame.ok()) << frame.status().ToString();
  int counts[3] = {0, 0, 0};
  for (int v = 0; v < frame->height; ++v) {
    for (int u = 0; u < frame->width; ++u) {
      const size_t i = static_cast<size_t>(v) * frame->width + u;
      double z;
      const int in_head = RectangleCovers(camera, u, v, {-0.5, 2, 0.7}, ex, ey, &z);
      const int in_leg = RectangleCovers(camera, u, v, {0.1, 2, 0.7}, ex, ey, &z);
      if (in_head < 0 || in_leg < 0) continue;
      const uint8_t want = in_head ? head : in_leg ? leg : 0;
      EXPECT_EQ(frame->body_part[i], want) << u << "," << v;
      EXPECT_EQ(frame->hit_kind[i],
                static_cast<uint8_t>(want ? HitKind::kBody : HitKind::kNothing));
      ++counts[want == head ? 0 : want == leg ? 1 : 2];
    }
  }
  EXPECT_GT(counts[0], 500);
  EXPECT_GT(counts[1], 500);
  EXPECT_GT(counts[2], 5000);
}

TEST(OsMesaRendererTest, EmptySceneAndGeometryBehindTheCamera) {
  auto renderer = MakeRenderer();
  ASSERT_NE(renderer, nullptr);
  auto empty = renderer->Render(SensorCamera());
  ASSERT_TRUE(empty.ok());
  EXPECT_EQ(empty->depth_m, std::vector<float>(176 * 144, 0.f));
  ASSERT_TRUE(renderer->SetBody(Wall(-2.0)).ok());
  auto behind = renderer->Render(SensorCamera());
  ASSERT_TRUE(behind.ok());
  EXPECT_EQ(behind->hit_kind, std::vector<uint8_t>(176 * 144, 0));
}

TEST(OsMesaRendererTest, ResizesAndMovesBetweenThreads) {
  auto renderer = MakeRenderer();
  ASSERT_NE(renderer, nullptr);
  ASSERT_TRUE(renderer->SetBody(Wall(2.5)).ok());
  Camera big = SensorCamera();
  big.intrinsics = CameraIntrinsics::FromFov(320, 240, 60, 47);
  auto first = renderer->Render(big);
  ASSERT_TRUE(first.ok());
  EXPECT_EQ(first->pixel_count(), 320u * 240u);
  // the same renderer used from another thread (one at a time) at another size
  StatusOr<GeometryFrame> second = InternalError("not run");
  std::thread([&] { second = renderer->Render(SensorCamera()); }).join();
  ASSERT_TRUE(second.ok()) << second.status().ToString();
  EXPECT_EQ(second->pixel_count(), 176u * 144u);
  EXPECT_NEAR(second->depth_m[72 * 176 + 88], 2.5, 1e-5);
  auto third = renderer->Render(big);
  ASSERT_TRUE(third.ok());
  EXPECT_EQ(third->depth_m, first->depth_m);
}

TEST(OsMesaRendererTest, BadInputIsAStatus) {
  auto renderer = MakeRenderer();
  ASSERT_NE(renderer, nullptr);
  TriangleMesh bad = Wall(2.0);
  bad.triangles(1, 1) = 7;
  Status s = renderer->SetBody(bad);
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(s.message().find("triangle 1"), std::string::npos) << s.message();
  bad = Wall(2.0);
  bad.vertex_part.resize(3);
  s = renderer->SetBody(bad);
  EXPECT_NE(s.message().find("vertex_part"), std::string::npos) << s.message();
  bad = Wall(2.0);
  bad.vertices(0, 2) = std::nanf("");
  s = renderer->SetOccluders({Wall(1.0), bad});
  EXPECT_NE(s.message().find("occluder 1"), std::string::npos) << s.message();
  Camera camera = SensorCamera();
  camera.intrinsics.fx = -1;
  auto frame = renderer->Render(camera);
  ASSERT_FALSE(frame.ok());
  EXPECT_NE(frame.status().message().find("'fx'"), std::string::npos);
}

}  // namespace
}  // namespace posecast
