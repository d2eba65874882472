#include "posecast/scenarios/occluders.h"

#include <cmath>
#include <map>

#include <gtest/gtest.h>

namespace posecast {
namespace {

struct Bounds {
  Eigen::Vector3d min, max;
};

Bounds BoundsOf(const TriangleMesh& m) {
  return {m.vertices.cast<double>().rowwise().minCoeff(),
          m.vertices.cast<double>().rowwise().maxCoeff()};
}

void ExpectBounds(const TriangleMesh& m, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi,
                  double tol = 1e-6) {
  const Bounds b = BoundsOf(m);
  for (int k = 0; k < 3; ++k) {
    EXPECT_NEAR(b.min[k], lo[k], tol) << "axis " << k;
    EXPECT_NEAR(b.max[k], hi[k], tol) << "axis " << k;
  }
}

// closed and consistently oriented: every directed edge appears exactly once and its reverse
// exactly once, so every edge is shared by exactly two triangles that run it opposite ways
::testing::AssertionResult IsClosed(const TriangleMesh& m) {
  std::map<std::pair<uint32_t, uint32_t>, int> directed;
  for (int t = 0; t < m.triangle_count(); ++t)
    for (int k = 0; k < 3; ++k) ++directed[{m.triangles(k, t), m.triangles((k + 1) % 3, t)}];
  for (const auto& [edge, count] : directed) {
    const auto reverse = directed.find({edge.second, edge.first});
    const int back = reverse == directed.end() ? 0 : reverse->second;
    if (count != 1 || back != 1)
      return ::testing::AssertionFailure()
             << "edge " << edge.first << "-" << edge.second << " runs " << count
             << " time(s) one way and " << back << " the other";
  }
  return ::testing::AssertionSuccess();
}

// the divergence theorem over the triangles: positive when they face outwards
double SignedVolume(const TriangleMesh& m) {
  double v = 0;
  for (int t = 0; t < m.triangle_count(); ++t) {
    const Eigen::Vector3d a = m.vertices.col(m.triangles(0, t)).cast<double>();
    const Eigen::Vector3d b = m.vertices.col(m.triangles(1, t)).cast<double>();
    const Eigen::Vector3d c = m.vertices.col(m.triangles(2, t)).cast<double>();
    v += a.dot(b.cross(c)) / 6;
  }
  return v;
}

// the generalised winding number of a closed mesh about p (Van Oosterom-Strackee solid
// angles): 1 inside, 0 outside
double Winding(const TriangleMesh& m, const Eigen::Vector3d& p) {
  double omega = 0;
  for (int t = 0; t < m.triangle_count(); ++t) {
    const Eigen::Vector3d a = m.vertices.col(m.triangles(0, t)).cast<double>() - p;
    const Eigen::Vector3d b = m.vertices.col(m.triangles(1, t)).cast<double>() - p;
    const Eigen::Vector3d c = m.vertices.col(m.triangles(2, t)).cast<double>() - p;
    const double la = a.norm(), lb = b.norm(), lc = c.norm();
    omega += 2 * std::atan2(a.dot(b.cross(c)),
                            la * lb * lc + a.dot(b) * lc + b.dot(c) * la + c.dot(a) * lb);
  }
  return omega / (4 * M_PI);
}

void ExpectVolume(const TriangleMesh& m, double expected) {
  EXPECT_TRUE(IsClosed(m));
  EXPECT_NEAR(SignedVolume(m), expected, 1e-5 * expected);
  EXPECT_TRUE(m.vertex_part.empty());
}

TEST(OccluderShapesTest, CylinderIsTheInscribedPrism) {
  const double r = 0.3, h = 1.7;
  const TriangleMesh c = MakeCylinderMesh(r, h);
  EXPECT_EQ(c.vertex_count(), 50);
  EXPECT_EQ(c.triangle_count(), 96);
  // 24 segments put vertices at 0, 90, 180 and 270 degrees
  ExpectBounds(c, {-r, -r, 0}, {r, r, h});
  const double polygon = 12 * std::sin(2 * M_PI / 24);
  ExpectVolume(c, polygon * r * r * h);
  // 1.1 % below the circle's pi r^2 h
  EXPECT_NEAR(SignedVolume(c) / (M_PI * r * r * h), 0.98862, 1e-4);

  const TriangleMesh tri = MakeCylinderMesh(1.0, 2.0, 3);
  ExpectVolume(tri, 3 * std::sqrt(3.0) / 4 * 2.0);
  ExpectBounds(tri, {-0.5, -std::sqrt(3.0) / 2, 0}, {1, std::sqrt(3.0) / 2, 2});
  EXPECT_NEAR(Winding(tri, {0, 0, 1}), 1, 1e-9);
  EXPECT_NEAR(Winding(tri, {0, 0, 2.5}), 0, 1e-9);
}

TEST(OccluderShapesTest, WallIsAThinBoxOnTheFloor) {
  const TriangleMesh w = MakeWallMesh(2.0, 2.4, 0.1);
  EXPECT_EQ(w.triangle_count(), 12);
  ExpectBounds(w, {-1.0, -0.05, 0}, {1.0, 0.05, 2.4});
  ExpectVolume(w, 2.0 * 2.4 * 0.1);
}

TEST(OccluderShapesTest, DoorwayHasAnOpeningThroughIt) {
  const double total = 3.0, opening = 0.9, height = 2.5, opening_h = 2.1, depth = 0.12;
  const TriangleMesh d = MakeDoorwayMesh(total, opening, height, opening_h, depth);
  EXPECT_EQ(d.vertex_count(), 16);
  EXPECT_EQ(d.triangle_count(), 28);
  ExpectBounds(d, {-1.5, -0.06, 0}, {1.5, 0.06, 2.5});
  ExpectVolume(d, (total * height - opening * opening_h) * depth);
  // through the opening one sees past the wall; beside and above it is wall
  EXPECT_NEAR(Winding(d, {0, 0, 1.0}), 0, 1e-9);
  EXPECT_NEAR(Winding(d, {0.4, 0, 2.0}), 0, 1e-9);
  EXPECT_NEAR(Winding(d, {-1.0, 0, 1.0}), 1, 1e-9);
  EXPECT_NEAR(Winding(d, {1.0, 0, 0.1}), 1, 1e-9);
  EXPECT_NEAR(Winding(d, {0, 0, 2.3}), 1, 1e-9);
  EXPECT_NEAR(Winding(d, {0, 0.1, 2.3}), 0, 1e-9);
}

TEST(OccluderShapesTest, DoorframeIsTwoPostsAndALintel) {
  const double opening = 0.8, height = 2.1, post = 0.1, depth = 0.15, lintel = 0.2;
  const TriangleMesh f = MakeDoorframeMesh(opening, height, post, depth, lintel);
  ExpectBounds(f, {-0.5, -0.075, 0}, {0.5, 0.075, 2.1});
  // posts 2 x 0.1 x 1.9 and a lintel 1.0 x 0.2, 0.15 deep
  ExpectVolume(f, (2 * post * (height - lintel) + (opening + 2 * post) * lintel) * depth);
  EXPECT_NEAR(Winding(f, {0, 0, 1.89}), 0, 1e-9);
  EXPECT_NEAR(Winding(f, {0, 0, 1.91}), 1, 1e-9);
  EXPECT_NEAR(Winding(f, {0.45, 0, 0.5}), 1, 1e-9);
  EXPECT_NEAR(Winding(f, {0.39, 0, 0.5}), 0, 1e-9);
}

TEST(OccluderShapesTest, TransformPlacesYawsScalesAndKeepsOutwardFacing) {
  TriangleMesh w = MakeWallMesh(2.0, 1.0, 0.2);
  // scaled by 1.5, turned 90 degrees (x -> y), moved to (3, 4, 0)
  TransformMesh(&w, Eigen::Translation3d(3, 4, 0) *
                        Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ()) *
                        Eigen::Scaling(1.5));
  ExpectBounds(w, {3 - 0.15, 4 - 1.5, 0}, {3 + 0.15, 4 + 1.5, 1.5}, 1e-5);
  ExpectVolume(w, 2.0 * 1.0 * 0.2 * 1.5 * 1.5 * 1.5);
  // a mirror keeps the solid outward-facing
  TriangleMesh c = MakeCylinderMesh(0.5, 1.0, 8);
  const double v = SignedVolume(c);
  Eigen::Affine3d mirror = Eigen::Affine3d::Identity();
  mirror.scale(Eigen::Vector3d(-1, 1, 1));
  TransformMesh(&c, mirror);
  ExpectVolume(c, v);
}

}  // namespace
}  // namespace posecast
