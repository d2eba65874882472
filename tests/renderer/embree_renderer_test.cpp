// Ideal geometry from the Embree backend against closed-form scenes.
#include <cmath>
#include <cstring>
#include <set>

#include <gtest/gtest.h>

#include "posecast/core/joints.h"
#include "posecast/renderer/renderer.h"
#include "posecast/testing/test_scenes.h"

namespace posecast {
namespace {

using testing::CameraRect;
using testing::IcoSphere;
using testing::TestPose;

Camera TestCamera(int width = 96, int height = 72) {
  Camera c;
  c.intrinsics = CameraIntrinsics::FromFov(width, height, 60.0, 47.0);
  c.pose = TestPose();
  return c;
}

std::unique_ptr<DepthRenderer> NewRenderer() {
  auto r = CreateRenderer(RendererBackend::kEmbree);
  EXPECT_TRUE(r.ok()) << r.status().ToString();
  return std::move(r).value();
}

TEST(EmbreeRenderer, PlaneDepthAndRange) {
  auto renderer = NewRenderer();
  const Camera cam = TestCamera();
  ASSERT_TRUE(renderer->SetBody(CameraRect(cam.pose, -10, 10, -10, 10, 2.0)).ok());
  auto frame = renderer->Render(cam);
  ASSERT_TRUE(frame.ok()) << frame.status().ToString();
  const GeometryFrame& f = *frame;
  ASSERT_EQ(f.width, 96);
  ASSERT_EQ(f.height, 72);
  for (int y = 0; y < f.height; ++y)
    for (int x = 0; x < f.width; ++x) {
      const size_t i = static_cast<size_t>(y) * f.width + x;
      ASSERT_EQ(f.hit_kind[i], static_cast<uint8_t>(HitKind::kBody));
      EXPECT_NEAR(f.depth_m[i], 2.0, 1e-4) << x << "," << y;
      const double ray = cam.intrinsics.Unproject(x, y).norm();
      EXPECT_NEAR(f.range_m[i], f.depth_m[i] * ray, 1e-5);
      EXPECT_NEAR(f.range_m[i], 2.0 * ray, 1e-4);
      // the plane's normal faces the camera: (0, 0, -1) in the camera frame
      EXPECT_NEAR(f.normal_camera[3 * i + 2], -1.0, 1e-5);
      EXPECT_NEAR(f.incidence_cos[i], 1.0 / ray, 1e-5);
    }
}

TEST(EmbreeRenderer, SphereMatchesClosedForm) {
  auto renderer = NewRenderer();
  const Camera cam = TestCamera(120, 90);
  const Eigen::Vector3d c(0.1, -0.05, 1.5);
  const double radius = 0.4;
  ASSERT_TRUE(renderer->SetBody(IcoSphere(cam.pose, c, radius, 6)).ok());
  auto frame = renderer->Render(cam);
  ASSERT_TRUE(frame.ok());
  int checked = 0;
  for (int y = 0; y < frame->height; ++y)
    for (int x = 0; x < frame->width; ++x) {
      const size_t i = static_cast<size_t>(y) * frame->width + x;
      const Eigen::Vector3d d = cam.intrinsics.Unproject(x, y).normalized();
      // ray o + t d with o = 0: t^2 - 2 t (d.c) + |c|^2 - R^2 = 0
      const double b = d.dot(c);
      const double miss_distance = (c - b * d).norm();  // ray to sphere centre
      if (miss_distance > radius * 1.001) {
        EXPECT_EQ(frame->hit_kind[i], 0) << x << "," << y;
        continue;
      }
      if (miss_distance > radius * 0.95) continue;  // silhouette: facets cut the sphere
      ASSERT_EQ(frame->hit_kind[i], static_cast<uint8_t>(HitKind::kBody)) << x << "," << y;
      const double t = b - std::sqrt(b * b - c.squaredNorm() + radius * radius);
      // a level-6 icosphere lies within 0.03 % of the radius of the true sphere
      const double tol = 3e-4 * radius / std::max(0.3, frame->incidence_cos[i] * 1.0);
      EXPECT_NEAR(frame->range_m[i], t, tol) << x << "," << y;
      EXPECT_NEAR(frame->depth_m[i], t * d.z(), tol);
      const Eigen::Vector3d n_true = (t * d - c).normalized();
      const Eigen::Vector3d n(frame->normal_camera[3 * i], frame->normal_camera[3 * i + 1],
                              frame->normal_camera[3 * i + 2]);
      // facet normals tilt from the sphere's by up to about half a facet (~0.6 degrees)
      EXPECT_GT(n.dot(n_true), 0.999);
      EXPECT_NEAR(frame->incidence_cos[i], -n_true.dot(d), 0.012);
      EXPECT_NEAR(frame->incidence_cos[i], -n.dot(d), 1e-5);
      ++checked;
    }
  EXPECT_GT(checked, 1000);
}

TEST(EmbreeRenderer, OccluderHidesPredictedPixels) {
  auto renderer = NewRenderer();
  const Camera cam = TestCamera();
  std::vector<TriangleMesh> occluders = {CameraRect(cam.pose, -20, 20, -20, 20, 4.0),
                                         CameraRect(cam.pose, -0.3, 0.2, -0.1, 0.25, 1.5)};
  ASSERT_TRUE(renderer->SetOccluders(occluders).ok());
  ASSERT_TRUE(renderer->SetBody(CameraRect(cam.pose, -1, 1, -1, 1, 3.0)).ok());
  auto frame = renderer->Render(cam);
  ASSERT_TRUE(frame.ok());
  int hidden = 0;
  for (int y = 0; y < frame->height; ++y)
    for (int x = 0; x < frame->width; ++x) {
      const size_t i = static_cast<size_t>(y) * frame->width + x;
      const Eigen::Vector3d d = cam.intrinsics.Unproject(x, y);
      auto inside = [&](double z, double x0, double x1, double y0, double y1, double margin) {
        const double px = z * d.x(), py = z * d.y();
        return px > x0 + margin && px < x1 - margin && py > y0 + margin && py < y1 - margin;
      };
      auto outside = [&](double z, double x0, double x1, double y0, double y1, double margin) {
        const double px = z * d.x(), py = z * d.y();
        return px < x0 - margin || px > x1 + margin || py < y0 - margin || py > y1 + margin;
      };
      const double m = 1e-4;
      if (inside(1.5, -0.3, 0.2, -0.1, 0.25, m)) {
        EXPECT_EQ(frame->hit_kind[i], static_cast<uint8_t>(HitKind::kOccluder));
        EXPECT_EQ(frame->occluder_id[i], 1);
        EXPECT_NEAR(frame->depth_m[i], 1.5, 1e-4);
        ++hidden;
      } else if (outside(1.5, -0.3, 0.2, -0.1, 0.25, m) && inside(3.0, -1, 1, -1, 1, m)) {
        EXPECT_EQ(frame->hit_kind[i], static_cast<uint8_t>(HitKind::kBody));
        EXPECT_NEAR(frame->depth_m[i], 3.0, 1e-4);
      } else if (outside(1.5, -0.3, 0.2, -0.1, 0.25, m) && outside(3.0, -1, 1, -1, 1, m)) {
        EXPECT_EQ(frame->hit_kind[i], static_cast<uint8_t>(HitKind::kOccluder));
        EXPECT_EQ(frame->occluder_id[i], 0);
        EXPECT_NEAR(frame->depth_m[i], 4.0, 1e-4);
      }
    }
  EXPECT_GT(hidden, 100);
}

TEST(EmbreeRenderer, BodyPartsFromNearestVertex) {
  auto renderer = NewRenderer();
  const Camera cam = TestCamera();
  // a 20 x 20 grid whose vertex parts are set by camera-frame quadrant
  const int n = 20;
  TriangleMesh body = CameraRect(cam.pose, -1, 1, -1, 1, 2.0, n);
  const BodyPart quadrant[2][2] = {{BodyPart::kLeftUpperArm, BodyPart::kRightUpperArm},
                                   {BodyPart::kLeftUpperLeg, BodyPart::kRightUpperLeg}};
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i)
      body.vertex_part.push_back(static_cast<uint8_t>(quadrant[j * 2 > n][i * 2 > n]));
  ASSERT_TRUE(renderer->SetBody(body).ok());
  auto frame = renderer->Render(cam);
  ASSERT_TRUE(frame.ok());
  const double cell = 2.0 / n;
  std::set<int> seen;
  for (int y = 0; y < frame->height; ++y)
    for (int x = 0; x < frame->width; ++x) {
      const size_t i = static_cast<size_t>(y) * frame->width + x;
      const Eigen::Vector3d p = 2.0 * cam.intrinsics.Unproject(x, y);
      if (std::abs(p.x()) > 1 - 1e-3 || std::abs(p.y()) > 1 - 1e-3) continue;
      ASSERT_EQ(frame->hit_kind[i], static_cast<uint8_t>(HitKind::kBody));
      // vertex at 0 belongs to the lower index; away from the seams the part is certain
      if (std::abs(p.x()) < cell || std::abs(p.y()) < cell) continue;
      const BodyPart want = quadrant[p.y() > 0][p.x() > 0];
      EXPECT_EQ(frame->body_part[i], static_cast<uint8_t>(want)) << x << "," << y;
      seen.insert(frame->body_part[i]);
    }
  EXPECT_EQ(seen.size(), 4u);
}

TEST(EmbreeRenderer, BarycentricNearestVertexOnOneTriangle) {
  auto renderer = NewRenderer();
  const Camera cam = TestCamera();
  // one big triangle; each pixel takes the part of the corner with the largest weight
  TriangleMesh tri =
      testing::MeshInCamera(cam.pose, {{-2, -2, 2}, {2, -2, 2}, {0, 2, 2}}, {{0, 1, 2}});
  tri.vertex_part = {static_cast<uint8_t>(BodyPart::kHead), static_cast<uint8_t>(BodyPart::kTorso),
                     static_cast<uint8_t>(BodyPart::kLeftHip)};
  ASSERT_TRUE(renderer->SetBody(tri).ok());
  auto frame = renderer->Render(cam);
  ASSERT_TRUE(frame.ok());
  const Eigen::Vector2d a(-2, -2), b(2, -2), c(0, 2);
  int checked = 0;
  for (int y = 0; y < frame->height; ++y)
    for (int x = 0; x < frame->width; ++x) {
      const size_t i = static_cast<size_t>(y) * frame->width + x;
      const Eigen::Vector3d p3 = 2.0 * cam.intrinsics.Unproject(x, y);
      const Eigen::Vector2d p = p3.head<2>();
      // barycentric weights of p
      const double det = (b - a).x() * (c - a).y() - (c - a).x() * (b - a).y();
      const double wb = ((p - a).x() * (c - a).y() - (c - a).x() * (p - a).y()) / det;
      const double wc = ((b - a).x() * (p - a).y() - (p - a).x() * (b - a).y()) / det;
      const double w[3] = {1 - wb - wc, wb, wc};
      if (std::min({w[0], w[1], w[2]}) < 1e-3) continue;
      const double sorted_gap =
          std::max({w[0], w[1], w[2]}) -
          std::max({std::min(w[0], w[1]), std::min(w[1], w[2]), std::min(w[0], w[2])});
      if (sorted_gap < 1e-3) continue;
      const int best = w[0] >= w[1] ? (w[0] >= w[2] ? 0 : 2) : (w[1] >= w[2] ? 1 : 2);
      EXPECT_EQ(frame->body_part[i], tri.vertex_part[best]) << x << "," << y;
      ++checked;
    }
  EXPECT_GT(checked, 500);
}

TEST(EmbreeRenderer, RefitMovesTheBody) {
  auto renderer = NewRenderer();
  const Camera cam = TestCamera(32, 24);
  ASSERT_TRUE(renderer->SetBody(CameraRect(cam.pose, -10, 10, -10, 10, 2.0, 4)).ok());
  ASSERT_TRUE(renderer->Render(cam).ok());
  ASSERT_TRUE(renderer->SetBody(CameraRect(cam.pose, -10, 10, -10, 10, 2.5, 4)).ok());
  auto frame = renderer->Render(cam);
  ASSERT_TRUE(frame.ok());
  for (float z : frame->depth_m) EXPECT_NEAR(z, 2.5, 1e-4);
  // another topology rebuilds
  ASSERT_TRUE(renderer->SetBody(CameraRect(cam.pose, -10, 10, -10, 10, 1.5, 2)).ok());
  frame = renderer->Render(cam);
  ASSERT_TRUE(frame.ok());
  for (float z : frame->depth_m) EXPECT_NEAR(z, 1.5, 1e-4);
}

TEST(EmbreeRenderer, SubsamplesAreStratified) {
  auto renderer = NewRenderer();
  const Camera cam = TestCamera(32, 24);
  // a plane tilted so that depth changes along x: subsample columns see different depths
  ASSERT_TRUE(renderer->SetBody(testing::TiltedPlane(cam.pose, 2.0, 0.6)).ok());
  RenderOptions opt;
  opt.subsamples = 3;
  auto frames = renderer->RenderSubsamples(cam, opt);
  ASSERT_TRUE(frames.ok()) << frames.status().ToString();
  ASSERT_EQ(frames->size(), 9u);
  auto centre = renderer->Render(cam);
  ASSERT_TRUE(centre.ok());
  // the middle stratum of 3 is the pixel centre
  EXPECT_EQ(0, std::memcmp((*frames)[4].depth_m.data(), centre->depth_m.data(),
                           centre->depth_m.size() * sizeof(float)));
  for (size_t i = 0; i < centre->pixel_count(); ++i) {
    // depth grows with x on this plane: left stratum < centre < right stratum
    EXPECT_LT((*frames)[3].depth_m[i], (*frames)[4].depth_m[i]);
    EXPECT_LT((*frames)[4].depth_m[i], (*frames)[5].depth_m[i]);
  }
}

TEST(EmbreeRenderer, ThreadCountDoesNotChangeBytes) {
  auto renderer = NewRenderer();
  const Camera cam = TestCamera(101, 67);  // not a multiple of the tile size
  ASSERT_TRUE(renderer->SetBody(IcoSphere(cam.pose, {0, 0, 1.5}, 0.5, 4)).ok());
  RenderOptions one, two;
  one.threads = 1;
  two.threads = 2;
  auto a = renderer->Render(cam, one);
  auto b = renderer->Render(cam, two);
  ASSERT_TRUE(a.ok() && b.ok());
  EXPECT_EQ(a->range_m, b->range_m);
  EXPECT_EQ(a->normal_camera, b->normal_camera);
  EXPECT_EQ(a->hit_kind, b->hit_kind);
}

TEST(EmbreeRenderer, IntoVariantsReuseBuffersAndMatch) {
  auto renderer = NewRenderer();
  const Camera cam = TestCamera(40, 30);
  GeometryFrame reused;
  std::vector<GeometryFrame> reused_sub;
  RenderOptions opt;
  opt.subsamples = 2;
  // a near scene first, then a far one: stale hits from the first must not survive
  for (double z : {1.0, 3.0}) {
    ASSERT_TRUE(renderer->SetBody(IcoSphere(cam.pose, {0, 0, z}, 0.3, 3)).ok());
    ASSERT_TRUE(renderer->RenderInto(cam, opt, &reused).ok());
    ASSERT_TRUE(renderer->RenderSubsamplesInto(cam, opt, &reused_sub).ok());
  }
  auto fresh = renderer->Render(cam, opt);
  auto fresh_sub = renderer->RenderSubsamples(cam, opt);
  ASSERT_TRUE(fresh.ok() && fresh_sub.ok());
  EXPECT_EQ(reused.depth_m, fresh->depth_m);
  EXPECT_EQ(reused.hit_kind, fresh->hit_kind);
  ASSERT_EQ(reused_sub.size(), 4u);
  for (size_t s = 0; s < 4; ++s) EXPECT_EQ(reused_sub[s].range_m, (*fresh_sub)[s].range_m);
}

TEST(EmbreeRenderer, BadInputIsAStatus) {
  auto renderer = NewRenderer();
  TriangleMesh bad;
  bad.vertices = Eigen::Matrix3Xf::Zero(3, 3);
  bad.triangles.resize(3, 1);
  bad.triangles << 0, 1, 7;
  Status s = renderer->SetBody(bad);
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(s.message().find("triangle 0"), std::string::npos) << s.message();
  bad.triangles << 0, 1, 2;
  bad.vertex_part = {1, 2};
  s = renderer->SetBody(bad);
  EXPECT_NE(s.message().find("vertex_part"), std::string::npos) << s.message();
  Camera cam = TestCamera();
  cam.intrinsics.fx = -1;
  auto frame = renderer->Render(cam);
  EXPECT_FALSE(frame.ok());
  EXPECT_NE(frame.status().message().find("fx"), std::string::npos);
  RenderOptions opt;
  opt.subsamples = 0;
  EXPECT_FALSE(renderer->RenderSubsamples(TestCamera(), opt).ok());
}

}  // namespace
}  // namespace posecast
