// Viewpoints relative to a person (Sec. 5.2's viewpoint instantiation): a candidate sensor
// pose is an azimuth around the person's facing, a distance and a height, with the finite
// camera (core/camera.h) aimed at the body.
//
// The person frame: origin on the floor under the hip-joint midpoint (where a following sensor
// is anchored, scenarios/simulation.h), x forward along the person's facing, y to the person's
// left, z up. The facing is the horizontal direction perpendicular to the left-minus-right
// hip and shoulder vectors. Azimuth 0 is in front of the person, 90 degrees at the person's
// left, counter-clockwise seen from above.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

#include "posecast/core/camera.h"
#include "posecast/core/status.h"
#include "posecast/estimators/pose.h"

namespace posecast {

/// Where a person stands and faces.
struct PersonFrame {
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();  ///< floor point under the hips, world
  double facing_rad = 0;  ///< world yaw of the facing direction (atan2(y, x))
  /// Height of the point the sensor aims at: the middle of the body's vertical extent.
  double aim_height_m = 0.95;

  Eigen::Vector3d forward() const;  ///< unit facing direction, world
  Eigen::Vector3d aim_point() const { return origin + Eigen::Vector3d(0, 0, aim_height_m); }
  /// World point to the person frame, and back.
  Eigen::Vector3d ToPerson(const Eigen::Vector3d& world) const;
  Eigen::Vector3d ToWorld(const Eigen::Vector3d& person) const;
};

/// The person frame of a pose (15 joints, world metres).
PersonFrame PersonFrameOf(const Pose15& joints);

/// A sensor placement relative to a person.
struct Viewpoint {
  double azimuth_deg = 0;  ///< around the facing, counter-clockwise from above, 0 = front
  double distance_m = 3;   ///< horizontal distance from the person frame's origin
  double height_m = 1;     ///< sensor height above the floor
};

/// The sensor's world position for a viewpoint of a person.
Eigen::Vector3d ViewpointPosition(const PersonFrame& person, const Viewpoint& viewpoint);
/// The camera pose of a viewpoint: at ViewpointPosition, looking at the person's aim point.
CameraPose ViewpointPose(const PersonFrame& person, const Viewpoint& viewpoint);
/// The viewpoint of a world sensor position relative to a person (azimuth in (-180, 180]).
Viewpoint ViewpointOf(const PersonFrame& person, const Eigen::Vector3d& position);

/// Wraps an angle in degrees into (-180, 180].
double WrapDegrees(double deg);

/// The candidate grid of viewpoint instantiation: every azimuth x distance x height.
struct ViewpointGrid {
  int azimuths = 24;  ///< evenly spaced from 0: 360 / azimuths apart
  std::vector<double> distances_m = {3.0, 3.75};
  std::vector<double> heights_m = {1.0, 1.6};

  int size() const;
  double azimuth_step_deg() const { return 360.0 / azimuths; }
  /// Candidate i: azimuth fastest, then distance, then height.
  Viewpoint candidate(int i) const;
  int index(int azimuth, int distance, int height) const;
  /// Checks counts and values (positive, finite, distances and heights strictly increasing).
  Status Validate() const;
  /// "24x3.0,3.5x1.0": azimuth count, distances and heights (comma-separated), as
  /// ToString() writes it.
  static StatusOr<ViewpointGrid> Parse(const std::string& text);
  std::string ToString() const;
};

/// A pose as the viewpoint mappings see it: the 15 joints in the person frame of the pose
/// (45 values, joint by joint x, y, z), so that two people in the same posture facing
/// different ways at different places have the same descriptor.
Eigen::VectorXd PoseDescriptor(const Pose15& joints, const PersonFrame& person);

}  // namespace posecast
