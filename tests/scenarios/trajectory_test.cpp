#include "posecast/scenarios/trajectory.h"

#include <cmath>

#include <gtest/gtest.h>

namespace posecast {
namespace {

// the target of a look-at pose projects to the principal point of any camera
void ExpectLooksAt(const CameraPose& pose, const Eigen::Vector3d& target) {
  Camera camera;
  camera.intrinsics = CameraIntrinsics::FromFov(176, 144, 43.6, 34.6);
  camera.pose = pose;
  Eigen::Vector2d uv;
  double z = 0;
  ASSERT_TRUE(camera.ProjectWorld(target, &uv, &z));
  EXPECT_GT(z, 0);
  EXPECT_NEAR(uv.x(), camera.intrinsics.cx, 1e-9);
  EXPECT_NEAR(uv.y(), camera.intrinsics.cy, 1e-9);
  // R is a rotation
  EXPECT_NEAR((pose.R * pose.R.transpose() - Eigen::Matrix3d::Identity()).norm(), 0, 1e-12);
  EXPECT_NEAR(pose.R.determinant(), 1, 1e-12);
}

TEST(SensorTrajectoryTest, FixedHoldsItsPoseAndLooksAtTarget) {
  const Eigen::Vector3d eye(0, -2.5, 1.0), target(0, 0, 0.95);
  auto t = SensorTrajectory::Fixed(eye, target);
  ASSERT_TRUE(t.ok()) << t.status().ToString();
  for (double time : {-1.0, 0.0, 3.7, 1e4}) {
    const CameraPose p = t->PoseAt(time);
    EXPECT_NEAR((p.centre - eye).norm(), 0, 1e-12);
    ExpectLooksAt(p, target);
  }
  // image up is world up: the camera's y (down) axis has a negative world z component
  EXPECT_LT(t->PoseAt(0).R.row(1).z(), 0);
}

TEST(SensorTrajectoryTest, FixedRejectsCoincidentTarget) {
  EXPECT_FALSE(SensorTrajectory::Fixed({1, 2, 3}, {1, 2, 3}).ok());
}

TEST(SensorTrajectoryTest, OrbitMatchesAnalyticPosition) {
  const Eigen::Vector3d centre(0.5, -0.2, 0.9);
  const double radius = 2.5, height = 1.2, speed = 30, start = 10;
  auto ccw = SensorTrajectory::Orbit(centre, radius, height, speed, start,
                                     SensorTrajectory::Direction::kCounterClockwise);
  auto cw = SensorTrajectory::Orbit(centre, radius, height, speed, start,
                                    SensorTrajectory::Direction::kClockwise);
  ASSERT_TRUE(ccw.ok() && cw.ok());
  for (double time : {0.0, 0.5, 1.0, 3.0, 12.0}) {
    for (int dir = 0; dir < 2; ++dir) {
      const double s = dir == 0 ? 1 : -1;
      const double theta = (start + s * speed * time) * M_PI / 180;
      const Eigen::Vector3d want(centre.x() + radius * std::cos(theta),
                                 centre.y() + radius * std::sin(theta), height);
      const CameraPose p = (dir == 0 ? *ccw : *cw).PoseAt(time);
      EXPECT_NEAR((p.centre - want).norm(), 0, 1e-12) << "t=" << time << " dir=" << dir;
      ExpectLooksAt(p, centre);
    }
  }
  // after 3 s at 30 deg/s counter-clockwise, the camera has turned by 90 degrees
  const Eigen::Vector3d a = ccw->PoseAt(0).centre - centre, b = ccw->PoseAt(3).centre - centre;
  EXPECT_NEAR(a.x() * b.y() - a.y() * b.x(), radius * radius, 1e-9);  // +90 deg: cross = r^2
}

TEST(SensorTrajectoryTest, OrbitRejectsBadRadius) {
  EXPECT_FALSE(
      SensorTrajectory::Orbit({0, 0, 1}, 0, 1, 10, 0, SensorTrajectory::Direction::kClockwise)
          .ok());
  EXPECT_FALSE(
      SensorTrajectory::Orbit({0, 0, 1}, NAN, 1, 10, 0, SensorTrajectory::Direction::kClockwise)
          .ok());
}

TEST(SensorTrajectoryTest, WaypointsInterpolateAndClamp) {
  const Eigen::Vector3d target(0, 0, 1);
  SensorWaypoint a, b;
  a.time_s = 1;
  a.position = {0, -3, 1};
  a.look_at = target;
  b.time_s = 3;
  b.position = {3, 0, 1};
  b.look_at = target;
  auto t = SensorTrajectory::Waypoints({a, b});
  ASSERT_TRUE(t.ok()) << t.status().ToString();
  // clamped outside [1, 3]
  EXPECT_NEAR((t->PoseAt(0).centre - a.position).norm(), 0, 1e-12);
  EXPECT_NEAR((t->PoseAt(10).centre - b.position).norm(), 0, 1e-12);
  ExpectLooksAt(t->PoseAt(-5), target);
  ExpectLooksAt(t->PoseAt(5), target);
  // halfway: linear centre, and the slerped orientation is the look-at rotation turned by half
  // of the 90 degrees between the ends (yaw 45 degrees), so it looks along (1, 1, 0)/sqrt 2
  const CameraPose mid = t->PoseAt(2);
  EXPECT_NEAR((mid.centre - Eigen::Vector3d(1.5, -1.5, 1)).norm(), 0, 1e-12);
  const Eigen::Vector3d forward = mid.R.row(2).transpose();
  EXPECT_NEAR((forward - Eigen::Vector3d(-1, 1, 0).normalized()).norm(), 0, 1e-9);
  // from the midpoint (1.5, -1.5) the target (0, 0) is exactly along (-1, 1): still looks at it
  ExpectLooksAt(mid, target);
}

TEST(SensorTrajectoryTest, WaypointsUseExplicitOrientation) {
  SensorWaypoint a;
  a.time_s = 0;
  a.position = {0, 0, 1};
  // camera-to-world rotation: camera z (forward) -> world +X, camera x -> world -Y,
  // camera y (down) -> world -Z
  Eigen::Matrix3d cam_to_world;
  cam_to_world.col(0) = Eigen::Vector3d(0, -1, 0);
  cam_to_world.col(1) = Eigen::Vector3d(0, 0, -1);
  cam_to_world.col(2) = Eigen::Vector3d(1, 0, 0);
  a.orientation = Eigen::Quaterniond(cam_to_world);
  auto t = SensorTrajectory::Waypoints({a});
  ASSERT_TRUE(t.ok());
  ExpectLooksAt(t->PoseAt(0), Eigen::Vector3d(5, 0, 1));
  const CameraPose look = CameraPose::LookAt({0, 0, 1}, {5, 0, 1});
  EXPECT_NEAR((t->PoseAt(7).R - look.R).norm(), 0, 1e-12);
}

TEST(SensorTrajectoryTest, WaypointsRejectBadInput) {
  SensorWaypoint a, b;
  a.position = {0, -3, 1};
  a.look_at = Eigen::Vector3d(0, 0, 1);
  b = a;
  EXPECT_FALSE(SensorTrajectory::Waypoints({}).ok());
  EXPECT_FALSE(SensorTrajectory::Waypoints({a, b}).ok());  // equal times
  b.time_s = 1;
  b.orientation = Eigen::Quaterniond::Identity();  // both look_at and orientation
  EXPECT_FALSE(SensorTrajectory::Waypoints({a, b}).ok());
}

}  // namespace
}  // namespace posecast
