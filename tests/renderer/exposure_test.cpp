// DepthRenderer::RenderExposure and ToFSensorModel::ApplyExposure: adaptive sub-pixel sampling and
// motion blur in one BVH, against the full supersampling path and closed-form scenes.
#include <algorithm>
#include <cmath>
#include <set>

#include <gtest/gtest.h>

#include "posecast/renderer/renderer.h"
#include "posecast/renderer/tof_noise.h"
#include "posecast/testing/test_scenes.h"

namespace posecast {
namespace {

using testing::CameraRect;
using testing::TestPose;

SensorPreset Sr4000() {
  auto p = LoadSensorPreset("sr4000");
  EXPECT_TRUE(p.ok()) << p.status().ToString();
  return *p;
}

std::unique_ptr<DepthRenderer> NewRenderer() {
  auto r = CreateRenderer(RendererBackend::kEmbree);
  EXPECT_TRUE(r.ok()) << r.status().ToString();
  return std::move(r).value();
}

// a wall 3 m away and, in front of it at 2 m, a board covering x in [x0, x1] (camera frame)
TriangleMesh Board(const CameraPose& pose, double x0, double x1) {
  TriangleMesh m = CameraRect(pose, x0, x1, -0.4, 0.4, 2.0, 4);
  m.vertex_part.assign(m.vertex_count(), 3);
  return m;
}

std::vector<TriangleMesh> Wall(const CameraPose& pose) {
  return {CameraRect(pose, -5, 5, -5, 5, 3.0)};
}

ExposureRequest Still(const Camera& cam, const TriangleMesh* body, int s) {
  ExposureRequest r;
  r.bodies = {body};
  r.cameras = {cam};
  r.centre_camera = cam;
  r.subsamples = s;
  return r;
}

TEST(ExposureSampleInstant, LatinSquareCentredOnTheMiddleInstant) {
  // S = 3, K = 3: every row and column of the strata holds every instant once
  for (int row = 0; row < 3; ++row) {
    std::set<int> in_row, in_col;
    for (int c = 0; c < 3; ++c) {
      in_row.insert(ExposureSampleInstant(row * 3 + c, 3, 3));
      in_col.insert(ExposureSampleInstant(c * 3 + row, 3, 3));
    }
    EXPECT_EQ(in_row.size(), 3u);
    EXPECT_EQ(in_col.size(), 3u);
  }
  EXPECT_EQ(ExposureSampleInstant(4, 3, 3), 1);  // centre stratum, middle instant
  EXPECT_EQ(ExposureSampleInstant(4, 3, 5), 2);
  // one stratum, four instants: R = 4 repeats cover every instant, the first the middle one
  std::set<int> all;
  for (int j = 0; j < 4; ++j) all.insert(ExposureSampleInstant(j, 1, 4));
  EXPECT_EQ(all.size(), 4u);
  EXPECT_EQ(ExposureSampleInstant(0, 1, 4), 2);
  for (int j = 0; j < 9; ++j) EXPECT_EQ(ExposureSampleInstant(j, 3, 1), 0);
}

TEST(Exposure, FullSamplingIsTheSubsamplePathByteForByte) {
  const SensorPreset p = Sr4000();
  const Camera cam{p.intrinsics, TestPose()};
  auto model = ToFSensorModel::Create(p);
  ASSERT_TRUE(model.ok());
  auto renderer = NewRenderer();
  ASSERT_TRUE(renderer->SetOccluders(Wall(cam.pose)).ok());
  const TriangleMesh board = Board(cam.pose, -0.31, 0.27);
  ASSERT_TRUE(renderer->SetBody(board).ok());
  RenderOptions opt;
  opt.subsamples = 3;
  auto frames = renderer->RenderSubsamples(cam, opt);
  ASSERT_TRUE(frames.ok());
  DepthFrame old_path;
  ASSERT_TRUE(model->ApplyInto(*frames, 11, 4, &old_path).ok());

  ExposureFrame e;
  ASSERT_TRUE(renderer->RenderExposure(Still(cam, &board, 3), &e).ok());
  EXPECT_EQ(e.supersampled_pixels, e.pixel_count());
  DepthFrame new_path;
  ASSERT_TRUE(model->ApplyExposure(e, 11, 4, &new_path).ok());
  EXPECT_EQ(new_path.depth_m, old_path.depth_m);
  EXPECT_EQ(new_path.range_m, old_path.range_m);
  EXPECT_EQ(new_path.amplitude, old_path.amplitude);
  EXPECT_EQ(new_path.valid, old_path.valid);
  EXPECT_EQ(new_path.body_part, old_path.body_part);
  EXPECT_EQ(new_path.hit_kind, old_path.hit_kind);
  // the centre frame is the middle stratum
  EXPECT_EQ(e.centre.range_m, (*frames)[4].range_m);
}

TEST(Exposure, AdaptiveSupersamplesOnlyTheEdges) {
  const SensorPreset p = Sr4000();
  const Camera cam{p.intrinsics, TestPose()};
  auto renderer = NewRenderer();
  ASSERT_TRUE(renderer->SetOccluders(Wall(cam.pose)).ok());
  const TriangleMesh board = Board(cam.pose, -0.31, 0.27);
  ExposureRequest r = Still(cam, &board, 3);
  r.adaptive = true;
  ExposureFrame e;
  ASSERT_TRUE(renderer->RenderExposure(r, &e).ok());
  // the board's outline: pixels whose 3x3 window holds both board and wall
  const GeometryFrame& c = e.centre;
  size_t edges = 0;
  for (int y = 0; y < c.height; ++y)
    for (int x = 0; x < c.width; ++x) {
      bool board_seen = false, wall_seen = false;
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          const int nx = x + dx, ny = y + dy;
          if (nx < 0 || ny < 0 || nx >= c.width || ny >= c.height) continue;
          const uint8_t k = c.hit_kind[static_cast<size_t>(ny) * c.width + nx];
          (k == static_cast<uint8_t>(HitKind::kBody) ? board_seen : wall_seen) = true;
        }
      const size_t i = static_cast<size_t>(y) * c.width + x;
      const uint32_t n = e.first[i + 1] - e.first[i];
      const bool edge = board_seen && wall_seen;
      edges += edge;
      EXPECT_EQ(n, edge ? 9u : 1u) << x << "," << y;
    }
  EXPECT_EQ(e.supersampled_pixels, edges);
  EXPECT_GT(edges, 100u);
  EXPECT_LT(edges, c.pixel_count() / 10);
  // one sample: the centre ray itself
  const size_t mid = static_cast<size_t>(c.height / 2) * c.width + c.width / 2;
  EXPECT_EQ(e.samples[e.first[mid]].range_m, c.range_m[mid]);
}

TEST(Exposure, AdaptiveReadsLikeFullSampling) {
  SensorPreset p = Sr4000();
  p.noise.axial = p.noise.dropout = p.noise.outliers = false;  // only the sampling differs
  const Camera cam{p.intrinsics, TestPose()};
  auto model = ToFSensorModel::Create(p);
  ASSERT_TRUE(model.ok());
  auto renderer = NewRenderer();
  ASSERT_TRUE(renderer->SetOccluders(Wall(cam.pose)).ok());
  const TriangleMesh board = Board(cam.pose, -0.31, 0.27);
  for (int motion : {0, 1, 2}) {  // still, the board moving, the sensor moving
    const bool moving = motion == 1;
    ExposureRequest r = Still(cam, &board, 3);
    std::vector<TriangleMesh> at(3, board);
    if (motion == 2) {
      // the sensor slides 5 cm sideways over the exposure
      r.cameras.clear();
      for (int i = 0; i < 3; ++i) {
        Camera c = cam;
        c.pose.centre += 0.05 * (i + 0.5) / 3 * (cam.pose.R.transpose() * Eigen::Vector3d(1, 0, 0));
        r.cameras.push_back(c);
      }
      r.centre_camera = r.cameras[1];
    }
    if (moving) {
      // 6 cm to the right (camera x) over the exposure, seen at three instants
      const Eigen::Vector3d right = cam.pose.R.transpose() * Eigen::Vector3d(1, 0, 0);
      r.bodies.clear();
      for (int i = 0; i < 3; ++i) {
        at[i].vertices.colwise() += (0.06 * (i + 0.5) / 3 * right).cast<float>();
        r.bodies.push_back(&at[i]);
      }
      r.cameras = {cam, cam, cam};
    }
    ExposureFrame full, adaptive;
    ASSERT_TRUE(renderer->RenderExposure(r, &full).ok());
    r.adaptive = true;
    ASSERT_TRUE(renderer->RenderExposure(r, &adaptive).ok());
    DepthFrame a, b;
    ASSERT_TRUE(model->ApplyExposure(full, 1, 0, &a).ok());
    ASSERT_TRUE(model->ApplyExposure(adaptive, 1, 0, &b).ok());
    double sum = 0;
    size_t differ = 0;
    for (size_t i = 0; i < a.pixel_count(); ++i) {
      sum += std::abs(a.depth_m[i] - b.depth_m[i]);
      differ += a.depth_m[i] != b.depth_m[i];
    }
    EXPECT_LT(sum / a.pixel_count(), 1e-4) << motion;
    EXPECT_LT(differ, a.pixel_count() / 100) << motion;
    EXPECT_LT(adaptive.supersampled_pixels, adaptive.pixel_count() / 4) << motion;
  }
}

TEST(Exposure, MotionBlurTracesEachInstantAndTheTruthAtTheMiddle) {
  SensorPreset p = Sr4000();
  const Camera cam{p.intrinsics, TestPose()};
  auto renderer = NewRenderer();
  ASSERT_TRUE(renderer->SetOccluders(Wall(cam.pose)).ok());
  // the board's right edge moves from x = 0 to x = 0.3 m at 2 m over the exposure
  const Eigen::Vector3d right = cam.pose.R.transpose() * Eigen::Vector3d(1, 0, 0);
  std::vector<TriangleMesh> at(3, Board(cam.pose, -0.6, 0.0));
  ExposureRequest r = Still(cam, nullptr, 1);
  r.bodies.clear();
  for (int i = 0; i < 3; ++i) {
    at[i].vertices.colwise() += (0.3 * (i + 0.5) / 3 * right).cast<float>();
    r.bodies.push_back(&at[i]);
  }
  r.cameras = {cam, cam, cam};
  ExposureFrame e;
  ASSERT_TRUE(renderer->RenderExposure(r, &e).ok());
  // one stratum, three instants: every pixel of the swept band has three samples
  const int y = cam.intrinsics.height / 2;
  const double fx = cam.intrinsics.fx, cx = cam.intrinsics.cx;
  for (int x = 0; x < cam.intrinsics.width; ++x) {
    const size_t i = static_cast<size_t>(y) * cam.intrinsics.width + x;
    const double board_x = (x - cx) / fx * 2.0;  // camera x of the ray at the board's depth
    ASSERT_EQ(e.first[i + 1] - e.first[i], 3u);
    // the board covers [-0.6, 0] + shift; away from its edges, whether a ray hits it
    auto covered = [&](double shift) -> int {
      const double left = -0.6 + shift, right = shift;
      if (std::abs(board_x - left) < 0.01 || std::abs(board_x - right) < 0.01) return -1;
      return board_x > left && board_x < right;
    };
    // the centre frame sees the board where it stands at mid-exposure (shifted 0.15 m)
    if (covered(0.15) >= 0) {
      EXPECT_EQ(e.centre.hit_kind[i] == static_cast<uint8_t>(HitKind::kBody), covered(0.15) == 1)
          << x;
    }
    // instant k sees it shifted by 0.3 * (k + 0.5) / 3
    for (int j = 0; j < 3; ++j) {
      const int k = ExposureSampleInstant(j, 1, 3);
      const int expected = covered(0.3 * (k + 0.5) / 3);
      if (expected < 0) continue;
      EXPECT_EQ(e.samples[e.first[i] + j].hit_kind == static_cast<uint8_t>(HitKind::kBody),
                expected == 1)
          << x << " instant " << k;
    }
  }
}

TEST(Exposure, CountsTheBodyBehindOccluders) {
  const SensorPreset p = Sr4000();
  const Camera cam{p.intrinsics, TestPose()};
  const TriangleMesh board = Board(cam.pose, -0.5, 0.5);
  // two panes in front of the board's left half, one behind the other
  std::vector<TriangleMesh> occ = {CameraRect(cam.pose, -0.7, 0.0, -0.2, 0.2, 1.0),
                                   CameraRect(cam.pose, -0.7, -0.2, -0.3, 0.3, 1.5)};
  auto alone = NewRenderer();
  ASSERT_TRUE(alone->SetBody(board).ok());
  auto g = alone->Render(cam);
  ASSERT_TRUE(g.ok());
  const size_t expected = static_cast<size_t>(
      std::count(g->hit_kind.begin(), g->hit_kind.end(), static_cast<uint8_t>(HitKind::kBody)));
  auto r = NewRenderer();
  ASSERT_TRUE(r->SetOccluders(occ).ok());
  ExposureFrame e;
  ASSERT_TRUE(r->RenderExposure(Still(cam, &board, 1), &e).ok());
  const size_t visible = static_cast<size_t>(std::count(
      e.centre.hit_kind.begin(), e.centre.hit_kind.end(), static_cast<uint8_t>(HitKind::kBody)));
  EXPECT_LT(visible, expected);
  EXPECT_EQ(e.body_pixels_alone, expected);
}

TEST(Exposure, RefusesBadRequests) {
  const SensorPreset p = Sr4000();
  const Camera cam{p.intrinsics, TestPose()};
  auto renderer = NewRenderer();
  const TriangleMesh board = Board(cam.pose, -0.5, 0.5);
  ExposureFrame e;
  ExposureRequest r = Still(cam, nullptr, 1);
  EXPECT_EQ(renderer->RenderExposure(r, &e).message(), "exposure: body 0 is missing");
  r = Still(cam, &board, 0);
  EXPECT_EQ(renderer->RenderExposure(r, &e).message(),
            "exposure: 'subsamples' must be in [1, 16], got 0");
  r = Still(cam, &board, 1);
  r.cameras.clear();
  EXPECT_EQ(renderer->RenderExposure(r, &e).message(),
            "exposure: expected 1 to 16 instants (cameras), got 0");
  r = Still(cam, &board, 1);
  r.cameras = {cam, cam, cam};
  r.bodies = {&board, &board};
  EXPECT_EQ(renderer->RenderExposure(r, &e).message(),
            "exposure: expected 1 body or one per instant (3), got 2");
  r = Still(cam, &board, 1);
  r.cameras[0].intrinsics.fx *= 2;
  EXPECT_EQ(renderer->RenderExposure(r, &e).message(),
            "exposure: every instant's camera must have the centre camera's intrinsics");
  r = Still(cam, &board, 1);
  const TriangleMesh other = CameraRect(cam.pose, 0, 1, 0, 1, 2.0, 2);
  r.centre_body = &other;
  EXPECT_EQ(renderer->RenderExposure(r, &e).message(),
            "exposure: the centre body has 9 vertices and 8 triangles, expected body 0's 25 and "
            "32");
  r = Still(cam, &board, 1);
  r.edge_threshold_m = 0;
  EXPECT_NE(renderer->RenderExposure(r, &e).message().find("'edge_threshold_m'"),
            std::string::npos);
}

}  // namespace
}  // namespace posecast
