// Preview images: sizes, colours and content of an analytic two-part scene.
#include "posecast/renderer/preview.h"

#include <unistd.h>

#include <filesystem>
#include <set>
#include <string>

#include <gtest/gtest.h>

#include "posecast/testing/test_scenes.h"

namespace posecast {
namespace {

using testing::Quad;

namespace fs = std::filesystem;

// A flat "body" facing the sensor: a torso quad at 2.5 m, a head quad above it at 2.4 m, and
// an occluder panel at 1.5 m in front of the lower left.
struct Scene {
  Camera sensor;
  GeometryFrame frame;
  std::vector<Eigen::Vector3d> joints;
};

Scene RenderScene() {
  Scene s;
  s.sensor.intrinsics = CameraIntrinsics::FromFov(176, 144, 60, 48);
  s.sensor.pose = CameraPose::LookAt({0, 0, 1.2}, {0, 5, 1.2});
  auto renderer = CreateRenderer(RendererBackend::kOsMesa);
  EXPECT_TRUE(renderer.ok()) << renderer.status().ToString();
  if (!renderer.ok()) return s;
  TriangleMesh torso =
      Quad({-0.25, 2.5, 0.6}, {0.5, 0, 0}, {0, 0, 0.9}, static_cast<uint8_t>(BodyPart::kTorso));
  TriangleMesh head =
      Quad({-0.1, 2.4, 1.55}, {0.2, 0, 0}, {0, 0, 0.25}, static_cast<uint8_t>(BodyPart::kHead));
  // one mesh with both parts
  TriangleMesh body;
  body.vertices.resize(3, 8);
  body.vertices << torso.vertices, head.vertices;
  body.triangles.resize(3, 4);
  body.triangles << torso.triangles, (head.triangles.array() + 4u).matrix();
  body.vertex_part = torso.vertex_part;
  body.vertex_part.insert(body.vertex_part.end(), head.vertex_part.begin(), head.vertex_part.end());
  EXPECT_TRUE((*renderer)->SetBody(body).ok());
  EXPECT_TRUE(
      (*renderer)->SetOccluders({Quad({-0.6, 1.5, 0.3}, {0.4, 0, 0}, {0, 0, 0.5}, 0)}).ok());
  auto frame = (*renderer)->Render(s.sensor);
  EXPECT_TRUE(frame.ok()) << frame.status().ToString();
  if (frame.ok()) s.frame = *frame;
  // a plausible skeleton on the quads, ITOP order
  s.joints = {{0, 2.45, 1.7},    {0, 2.45, 1.5},     {-0.2, 2.45, 1.45}, {0.2, 2.45, 1.45},
              {-0.3, 2.45, 1.2}, {0.3, 2.45, 1.2},   {-0.35, 2.4, 0.95}, {0.35, 2.4, 0.95},
              {0, 2.45, 1.0},    {-0.1, 2.45, 0.95}, {0.1, 2.45, 0.95},  {-0.12, 2.45, 0.5},
              {0.12, 2.45, 0.5}, {-0.12, 2.45, 0.1}, {0.12, 2.45, 0.1}};
  return s;
}

std::set<Rgb> Colours(const RgbImage& image) {
  std::set<Rgb> colours;
  for (size_t i = 0; i < image.pixel_count(); ++i) {
    colours.insert({image.rgb[3 * i], image.rgb[3 * i + 1], image.rgb[3 * i + 2]});
  }
  return colours;
}

size_t CountColour(const RgbImage& image, const Rgb& c) {
  size_t n = 0;
  for (size_t i = 0; i < image.pixel_count(); ++i) {
    n += image.rgb[3 * i] == c[0] && image.rgb[3 * i + 1] == c[1] && image.rgb[3 * i + 2] == c[2];
  }
  return n;
}

TEST(PreviewTest, LabelColoursAreDistinct) {
  std::set<Rgb> colours;
  for (int label = 0; label < kBodyPartCount; ++label) colours.insert(LabelColour(label));
  colours.insert(LabelColour(kOccluderLabel));
  EXPECT_EQ(colours.size(), static_cast<size_t>(kBodyPartCount) + 1);
  EXPECT_EQ(LabelColour(0), (Rgb{0, 0, 0}));
  EXPECT_EQ(LabelColour(kOccluderLabel), (Rgb{128, 128, 128}));
}

TEST(PreviewTest, TurboRunsFromBlueToRed) {
  const Rgb lo = TurboColour(0.1), mid = TurboColour(0.5), hi = TurboColour(0.95);
  EXPECT_GT(lo[2], 2 * lo[0]);  // blue
  EXPECT_GT(hi[0], 2 * hi[2]);  // red
  EXPECT_GT(mid[1], 200);       // bright green-yellow in the middle
  EXPECT_EQ(TurboColour(-3), TurboColour(0));
  EXPECT_EQ(TurboColour(7), TurboColour(1));
}

TEST(PreviewTest, BodyPartImageOfTwoPartSceneHasExactlyItsColours) {
  const Scene s = RenderScene();
  ASSERT_EQ(s.frame.width, 176);
  const std::vector<uint8_t> labels = PreviewLabels(s.frame);
  auto image = BodyPartPreview(176, 144, labels, 3);
  ASSERT_TRUE(image.ok()) << image.status().ToString();
  EXPECT_EQ(image->width, 528);
  EXPECT_EQ(image->height, 432);
  const std::set<Rgb> want = {LabelColour(0), LabelColour(kOccluderLabel),
                              LabelColour(static_cast<uint8_t>(BodyPart::kTorso)),
                              LabelColour(static_cast<uint8_t>(BodyPart::kHead))};
  EXPECT_EQ(Colours(*image), want);
  // each source pixel becomes a 3 x 3 block
  const size_t torso =
      std::count(labels.begin(), labels.end(), static_cast<uint8_t>(BodyPart::kTorso));
  EXPECT_GT(torso, 500u);
  EXPECT_EQ(CountColour(*image, LabelColour(static_cast<uint8_t>(BodyPart::kTorso))), 9 * torso);
}

TEST(PreviewTest, DepthImageIsBlackExactlyWhereInvalid) {
  const Scene s = RenderScene();
  ASSERT_EQ(s.frame.width, 176);
  auto image = DepthPreview(176, 144, s.frame.depth_m, 1.0, 3.0, 3);
  ASSERT_TRUE(image.ok()) << image.status().ToString();
  EXPECT_EQ(image->width, 528);
  EXPECT_EQ(image->height, 432);
  for (int v = 0; v < 144; ++v) {
    for (int u = 0; u < 176; ++u) {
      const bool valid = s.frame.depth_m[v * 176 + u] > 0;
      const uint8_t* px = image->at(3 * u + 1, 3 * v + 1);
      EXPECT_EQ(px[0] == 0 && px[1] == 0 && px[2] == 0, !valid) << u << "," << v;
    }
  }
  // the occluder (1.5 m) and the torso (2.5 m) have different colours
  EXPECT_GE(Colours(*image).size(), 4u);
  EXPECT_FALSE(DepthPreview(176, 144, s.frame.depth_m, 3.0, 1.0).ok());
  EXPECT_FALSE(DepthPreview(170, 144, s.frame.depth_m, 1.0, 3.0).ok());
}

TEST(PreviewTest, PointCloudViewShowsPointsSkeletonAndFloor) {
  const Scene s = RenderScene();
  ASSERT_EQ(s.frame.width, 176);
  const Camera observer = OrbitObserver({0, 2.45, 0.9}, 3.5, 35, 20, 480, 360);
  auto view = PointCloudView(176, 144, s.frame.depth_m, s.sensor, s.joints, observer);
  ASSERT_TRUE(view.ok()) << view.status().ToString();
  EXPECT_EQ(view->width, 480);
  EXPECT_EQ(view->height, 360);
  EXPECT_GT(CountColour(*view, kRightBoneColour), 50u);
  EXPECT_GT(CountColour(*view, kLeftBoneColour), 50u);
  EXPECT_GT(CountColour(*view, kCentreBoneColour), 20u);
  EXPECT_GT(CountColour(*view, kFloorGridColour), 200u);
  const size_t background = CountColour(*view, PointCloudViewOptions().background);
  EXPECT_LT(background, view->pixel_count() - 3000);

  // without points and skeleton only the grid and background remain
  auto empty = PointCloudView(176, 144, std::vector<float>(176 * 144, 0.f), s.sensor, {}, observer);
  ASSERT_TRUE(empty.ok());
  EXPECT_EQ(CountColour(*empty, kRightBoneColour), 0u);
  EXPECT_GT(CountColour(*empty, kFloorGridColour), 200u);

  EXPECT_FALSE(
      PointCloudView(176, 144, s.frame.depth_m, s.sensor, std::vector<Eigen::Vector3d>(3), observer)
          .ok());
}

TEST(PreviewTest, MontageTilesWithMargins) {
  const RgbImage a(10, 6, 255, 0, 0), b(4, 9, 0, 255, 0);
  const RgbImage m = Montage({a, b}, 2, {1, 2, 3});
  EXPECT_EQ(m.width, 2 + 10 + 2 + 4 + 2);
  EXPECT_EQ(m.height, 9 + 4);
  EXPECT_EQ(m.at(0, 0)[2], 3);
  EXPECT_EQ(m.at(2, 2)[0], 255);
  EXPECT_EQ(m.at(11, 7)[0], 255);
  EXPECT_EQ(m.at(11, 8)[0], 1);  // below the shorter tile: background
  EXPECT_EQ(m.at(14, 10)[1], 255);
  EXPECT_EQ(m.at(12, 5)[0], 1);  // the margin between tiles
  const RgbImage big = ScaleNearest(b, 3);
  EXPECT_EQ(big.width, 12);
  EXPECT_EQ(big.height, 27);
  EXPECT_EQ(Colours(big), Colours(b));
}

TEST(PreviewTest, WritesPreviewPngs) {
  const Scene s = RenderScene();
  ASSERT_EQ(s.frame.width, 176);
  const fs::path dir = fs::temp_directory_path() / ("posecast_preview_" + std::to_string(getpid()));
  fs::create_directories(dir);
  auto depth = DepthPreview(176, 144, s.frame.depth_m, 1.0, 3.0);
  auto parts = BodyPartPreview(176, 144, PreviewLabels(s.frame));
  auto cloud = PointCloudView(176, 144, s.frame.depth_m, s.sensor, s.joints,
                              OrbitObserver({0, 2.45, 0.9}, 3.5, 35, 20, 576, 432));
  ASSERT_TRUE(depth.ok() && parts.ok() && cloud.ok());
  const RgbImage montage = Montage({*depth, *parts, *cloud});
  const std::string path = (dir / "montage.png").string();
  ASSERT_TRUE(WritePngRgb8(path, montage).ok());
  auto back = ReadPngRgb8(path);
  ASSERT_TRUE(back.ok()) << back.status().ToString();
  EXPECT_EQ(back->width, 4 + 528 + 4 + 528 + 4 + 576 + 4);
  EXPECT_EQ(back->rgb, montage.rgb);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace posecast
