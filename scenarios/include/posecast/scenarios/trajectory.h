// Where a sensor is at time t: a fixed pose, a path through waypoints, or an orbit.
//
// Frames: world is right-handed, Z up, metres, floor at z = 0; the camera frame is x right,
// y down, z forward (posecast/core/camera.h). Times are seconds from the start of the
// sequence. Every trajectory keeps the image "up" as close to world +Z as the view allows,
// except waypoints given as explicit orientations, which are used as written.
#pragma once

#include <optional>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "posecast/core/camera.h"
#include "posecast/core/status.h"

namespace posecast {

/// One waypoint of a SensorTrajectory::Waypoints path.
struct SensorWaypoint {
  double time_s = 0;                                   ///< when the sensor is here, seconds
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  ///< camera centre, world metres
  /// The world point the optical axis passes through (exactly one of look_at / orientation).
  std::optional<Eigen::Vector3d> look_at;
  /// Camera-to-world rotation (R^T of Eq. 2.9): its columns are the camera's x, y, z axes in
  /// world coordinates. Used when look_at is not given.
  std::optional<Eigen::Quaterniond> orientation;
};

/// A sensor path. Construct with Fixed(), Waypoints() or Orbit(); evaluate with PoseAt().
class SensorTrajectory {
 public:
  enum class Type { kFixed, kWaypoints, kOrbit };

  /// Which way an orbit turns, seen from above (+Z looking down).
  enum class Direction { kCounterClockwise, kClockwise };

  /// The default: a fixed camera at (0, -2.5, 1) looking at (0, 0, 1).
  SensorTrajectory();

  /// A camera at `position` looking at `target` for all t. Fails when they coincide or are not
  /// finite.
  static StatusOr<SensorTrajectory> Fixed(const Eigen::Vector3d& position,
                                          const Eigen::Vector3d& target);

  /// A path through waypoints with strictly increasing times (at least one). The centre moves
  /// linearly between consecutive waypoints; the orientation (from look_at or orientation)
  /// turns by spherical linear interpolation. Before the first and after the last waypoint the
  /// pose is held (clamped).
  static StatusOr<SensorTrajectory> Waypoints(std::vector<SensorWaypoint> waypoints);

  /// An orbit around the vertical axis through `centre`: at time t the angle is
  ///   theta(t) = start_deg + s * speed_deg_s * t,  s = +1 counter-clockwise, -1 clockwise,
  /// the camera centre is (centre.x + radius cos theta, centre.y + radius sin theta, height_m)
  /// and the camera looks at `centre`. radius_m > 0; height_m is world z in metres.
  static StatusOr<SensorTrajectory> Orbit(const Eigen::Vector3d& centre, double radius_m,
                                          double height_m, double speed_deg_s, double start_deg,
                                          Direction direction);

  Type type() const { return type_; }

  /// The camera pose (R world-to-camera, centre in world metres) at time t seconds.
  CameraPose PoseAt(double t) const;

  /// Parameters, for writers and tests.
  const std::vector<SensorWaypoint>& waypoints() const { return waypoints_; }
  const Eigen::Vector3d& orbit_centre() const { return centre_; }
  double orbit_radius_m() const { return radius_m_; }
  double orbit_height_m() const { return height_m_; }
  double orbit_speed_deg_s() const { return speed_deg_s_; }
  double orbit_start_deg() const { return start_deg_; }
  Direction orbit_direction() const { return direction_; }

 private:
  Type type_ = Type::kFixed;
  // fixed: one waypoint; waypoints: the path with rotations precomputed
  std::vector<SensorWaypoint> waypoints_;
  std::vector<Eigen::Quaterniond> rotations_;  // camera-to-world, one per waypoint
  Eigen::Vector3d centre_ = Eigen::Vector3d::Zero();
  double radius_m_ = 0, height_m_ = 0, speed_deg_s_ = 0, start_deg_ = 0;
  Direction direction_ = Direction::kCounterClockwise;
};

}  // namespace posecast
