// The robot that carries the sensor: a point that moves at a bounded speed, keeps its distance
// to the person, stays within a height band and out of obstacles, and turns the sensor towards
// where it should look at a bounded angular speed.
#pragma once

#include <vector>

#include <Eigen/Core>

#include "posecast/core/camera.h"
#include "posecast/core/status.h"
#include "posecast/core/triangle_mesh.h"

namespace posecast {

/// Limits of the robot's motion.
struct RobotLimits {
  double max_speed_mps = 1.5;   ///< linear speed of the sensor (a brisk walk)
  double max_turn_dps = 120;    ///< angular speed of the sensor's yaw and pitch, degrees/s
  double min_distance_m = 1.5;  ///< horizontal distance to the person, at least
  double min_height_m = 0.3, max_height_m = 2.0;  ///< the sensor's height band
  double clearance_m = 0.3;                       ///< distance kept to obstacles' footprints

  /// Checks that the speeds are positive, the distances >= 0, all finite, and the height band
  /// 0 <= low <= high.
  Status Validate() const;
};

/// An obstacle's footprint on the floor (axis-aligned, world x and y).
struct Obstacle {
  Eigen::Vector2d lo, hi;
};

/// The footprints of occluder meshes (their axis-aligned bounds in x and y); a mesh lying flat
/// on the floor (below 5 cm) is none.
std::vector<Obstacle> ObstaclesOf(const std::vector<TriangleMesh>& meshes);

/// The sensor's state: where it is and where it looks.
struct SensorState {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  double yaw_rad = 0;    ///< heading of the optical axis, atan2(y, x)
  double pitch_rad = 0;  ///< elevation of the optical axis, up positive
  /// The camera pose (image up as close to world up as it can be).
  CameraPose pose() const;
  /// The state of a camera at `position` looking at `target`.
  static SensorState Looking(const Eigen::Vector3d& position, const Eigen::Vector3d& target);
};

/// Whether `position` satisfies the position limits with the person's floor point at `person`.
bool PositionAllowed(const Eigen::Vector3d& position, const Eigen::Vector3d& person,
                     const RobotLimits& limits, const std::vector<Obstacle>& obstacles);

/// One step of `dt` seconds towards `target`, looking towards `aim`: the position moves at most
/// max_speed * dt along the arc around the person from the sensor's bearing and distance to
/// the target's (a robot circling the person keeps its distance where the chord would cut
/// inside) when that is allowed, else along the nearest allowed direction (turned up to 90
/// degrees either way), else it stays (or, when the person has come too close, backs away from
/// the person, around obstacles); yaw and pitch turn at most max_turn * dt each. The distance
/// to the person is kept unless the person pins the robot against an obstacle.
SensorState StepSensor(const SensorState& state, const Eigen::Vector3d& target,
                       const Eigen::Vector3d& aim, const Eigen::Vector3d& person, double dt,
                       const RobotLimits& limits, const std::vector<Obstacle>& obstacles);

}  // namespace posecast
