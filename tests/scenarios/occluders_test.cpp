#include "posecast/scenarios/occluders.h"

#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <utility>

#include <gtest/gtest.h>

#include "posecast/bodies/static_mesh.h"

namespace posecast {
namespace {

namespace fs = std::filesystem;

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

TEST(OccluderShapesTest, PropsStandOnTheFloorWithTheirDesignedSizes) {
  const TriangleMesh chair = MakeChairMesh(), table = MakeTableMesh(), crate = MakeCrateMesh(),
                     cabinet = MakeCabinetMesh();
  EXPECT_EQ(cabinet.triangle_count(), 96);
  ExpectBounds(cabinet, {-0.45, -0.2, 0}, {0.45, 0.2, 1.8});
  EXPECT_NEAR(Winding(cabinet, {0, 0.195, 1.0}), 1, 1e-9);  // the back panel
  EXPECT_NEAR(Winding(cabinet, {0, 0, 1.0}), 0, 1e-9);      // between two shelves
  EXPECT_NEAR(Winding(cabinet, {0, 0, 0.89}), 1, 1e-9);     // a shelf
  EXPECT_TRUE(IsClosed(cabinet));
  EXPECT_EQ(chair.triangle_count(), 72);
  EXPECT_EQ(table.triangle_count(), 60);
  EXPECT_EQ(crate.triangle_count(), 204);
  ExpectBounds(chair, {-0.225, -0.225, 0}, {0.225, 0.225, 0.90});
  ExpectBounds(table, {-0.6, -0.4, 0}, {0.6, 0.4, 0.75});
  ExpectBounds(crate, {-0.3, -0.3, 0}, {0.3, 0.3, 0.6});
  // unions of closed boxes, each with its own vertices
  for (const TriangleMesh* m : {&chair, &table, &crate}) {
    EXPECT_TRUE(IsClosed(*m));
    EXPECT_GT(SignedVolume(*m), 0);
  }
  // the seat is 0.45 m high and solid; the chair is open under it, the table under its top
  EXPECT_NEAR(Winding(chair, {0, 0, 0.43}), 1, 1e-9);
  EXPECT_NEAR(Winding(chair, {0, 0, 0.2}), 0, 1e-9);
  EXPECT_NEAR(Winding(chair, {0, 0.205, 0.7}), 1, 1e-9);  // the backrest, on the +y side
  EXPECT_NEAR(Winding(chair, {0, -0.205, 0.7}), 0, 1e-9);
  EXPECT_NEAR(Winding(table, {0, 0, 0.73}), 1, 1e-9);
  EXPECT_NEAR(Winding(table, {0, 0, 0.5}), 0, 1e-9);
  // the crate's side slats have gaps between them
  EXPECT_NEAR(Winding(crate, {0, -0.29, 0.06}), 1, 1e-9);
  EXPECT_NEAR(Winding(crate, {0, -0.29, 0.18}), 0, 1e-9);
}

TEST(ShippedPropsTest, LoadUprightOnTheFloor) {
  const std::vector<std::string> files = ShippedPropFiles();
  ASSERT_EQ(files.size(), 4u);
  const std::vector<std::pair<TriangleMesh, double>> built = {{MakeChairMesh(), 0.90},
                                                              {MakeTableMesh(), 0.75},
                                                              {MakeCrateMesh(), 0.60},
                                                              {MakeCabinetMesh(), 1.80}};
  for (size_t i = 0; i < files.size(); ++i) {
    SCOPED_TRACE(files[i]);
    auto mesh = LoadTriangleMesh(files[i]);
    ASSERT_TRUE(mesh.ok()) << mesh.status().ToString();
    EXPECT_EQ(mesh->triangle_count(), built[i].first.triangle_count());
    const Bounds b = BoundsOf(*mesh);
    EXPECT_NEAR(b.min.z(), 0, 0.001);
    EXPECT_NEAR(b.max.z() - b.min.z(), built[i].second, 0.01);
    // the file is the builder's mesh: same box, footprint centred on the origin
    const Bounds want = BoundsOf(built[i].first);
    EXPECT_NEAR((b.min - want.min).norm(), 0, 1e-5);
    EXPECT_NEAR((b.max - want.max).norm(), 0, 1e-5);
    EXPECT_NEAR(SignedVolume(*mesh), SignedVolume(built[i].first), 1e-6);
  }
}

std::string ReadBytes(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

TEST(ShippedPropsTest, MakePropsReproducesTheShippedFiles) {
  const fs::path dir =
      fs::path(::testing::TempDir()) / ("posecast_make_props_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  const std::string cmd =
      std::string(POSECAST_MAKE_PROPS) + " " + dir.string() + " > " + (dir.string() + ".log");
  ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
  for (const std::string& shipped : ShippedPropFiles()) {
    SCOPED_TRACE(shipped);
    const std::string want = ReadBytes(shipped);
    ASSERT_FALSE(want.empty());
    EXPECT_LT(want.size(), 16000u);
    EXPECT_TRUE(ReadBytes(dir / fs::path(shipped).filename()) == want)
        << "data/props differs from what posecast_make_props writes; rerun it into data/props";
  }
  fs::remove_all(dir);
  fs::remove(dir.string() + ".log");
}

TEST(OccluderMotionTest, StaticAndVelocity) {
  ScenarioOccluder o;
  EXPECT_FALSE(o.moving());
  EXPECT_TRUE(OccluderMotionAt(o, 3.0).isApprox(Eigen::Affine3d::Identity()));
  o.motion.kind = OccluderMotion::Kind::kVelocity;
  o.motion.velocity_m_s = Eigen::Vector3d(0.5, -1, 0.1);
  EXPECT_TRUE(o.moving());
  const Eigen::Affine3d d = OccluderMotionAt(o, 2.0);
  EXPECT_TRUE(d.linear().isIdentity(1e-15));
  EXPECT_NEAR((d.translation() - Eigen::Vector3d(1, -2, 0.2)).norm(), 0, 1e-12);
  EXPECT_TRUE(OccluderMotionAt(o, 0).isApprox(Eigen::Affine3d::Identity()));
}

TEST(OccluderMotionTest, WaypointsInterpolateTurnAndClamp) {
  ScenarioOccluder o;
  o.motion.kind = OccluderMotion::Kind::kWaypoints;
  o.motion.waypoint_yaw = true;
  o.motion.waypoints = {{1.0, {0, 0, 0.5}, 0}, {3.0, {2, 0, 0.5}, 90}, {4.0, {2, 1, 0.5}, 90}};
  // clamped before the first waypoint: t = 0 is the first pose, so no displacement
  EXPECT_TRUE(OccluderMotionAt(o, 0).isApprox(Eigen::Affine3d::Identity()));
  EXPECT_TRUE(OccluderMotionAt(o, 1.0).isApprox(Eigen::Affine3d::Identity()));
  // half way: the reference point at (1, 0, 0.5), turned 45 degrees about it
  const Eigen::Affine3d half = OccluderMotionAt(o, 2.0);
  const Eigen::Vector3d p0(0, 0, 0.5);
  EXPECT_NEAR((half * p0 - Eigen::Vector3d(1, 0, 0.5)).norm(), 0, 1e-12);
  const Eigen::Vector3d ahead = half * Eigen::Vector3d(1, 0, 0.5) - half * p0;
  EXPECT_NEAR((ahead - Eigen::Vector3d(std::sqrt(0.5), std::sqrt(0.5), 0)).norm(), 0, 1e-12);
  EXPECT_NEAR((OccluderMotionAt(o, 3.5) * p0 - Eigen::Vector3d(2, 0.5, 0.5)).norm(), 0, 1e-12);
  // held after the last
  const Eigen::Affine3d late = OccluderMotionAt(o, 10.0);
  EXPECT_NEAR((late * p0 - Eigen::Vector3d(2, 1, 0.5)).norm(), 0, 1e-12);
  EXPECT_NEAR((late * Eigen::Vector3d(1, 0, 0.5) - Eigen::Vector3d(2, 2, 0.5)).norm(), 0, 1e-12);

  // a path that starts before t = 0 is displaced relative to its pose at t = 0
  o.motion.waypoints = {{-1.0, {-1, 0, 0}, 0}, {1.0, {1, 0, 0}, 0}};
  Eigen::Vector3d p;
  double yaw = 1;
  OccluderWaypointPoseAt(o.motion, 0, &p, &yaw);
  EXPECT_NEAR(p.norm(), 0, 1e-12);
  EXPECT_EQ(yaw, 0);
  EXPECT_NEAR((OccluderMotionAt(o, 0.5).translation() - Eigen::Vector3d(0.5, 0, 0)).norm(), 0,
              1e-12);
}

}  // namespace
}  // namespace posecast
