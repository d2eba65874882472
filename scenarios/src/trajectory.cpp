#include "posecast/scenarios/trajectory.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "posecast/core/math.h"

namespace posecast {
namespace {

bool Finite(const Eigen::Vector3d& v) { return v.allFinite(); }

std::string Vec(const Eigen::Vector3d& v) {
  return "[" + std::to_string(v.x()) + ", " + std::to_string(v.y()) + ", " + std::to_string(v.z()) +
         "]";
}

// camera-to-world rotation of a look-at pose
Eigen::Quaterniond LookAtRotation(const Eigen::Vector3d& eye, const Eigen::Vector3d& target) {
  return Eigen::Quaterniond(CameraPose::LookAt(eye, target).R.transpose()).normalized();
}

CameraPose FromRotation(const Eigen::Vector3d& centre, const Eigen::Quaterniond& cam_to_world) {
  CameraPose pose;
  pose.centre = centre;
  pose.R = cam_to_world.normalized().toRotationMatrix().transpose();
  return pose;
}

}  // namespace

SensorTrajectory::SensorTrajectory() {
  SensorWaypoint w;
  w.position = Eigen::Vector3d(0, -2.5, 1.0);
  w.look_at = Eigen::Vector3d(0, 0, 1.0);
  waypoints_.push_back(w);
  rotations_.push_back(LookAtRotation(w.position, *w.look_at));
}

StatusOr<SensorTrajectory> SensorTrajectory::Fixed(const Eigen::Vector3d& position,
                                                   const Eigen::Vector3d& target) {
  if (!Finite(position) || !Finite(target)) {
    return InvalidArgumentError("fixed trajectory: position and look_at must be finite");
  }
  if ((target - position).norm() < 1e-9) {
    return InvalidArgumentError("fixed trajectory: 'look_at' " + Vec(target) +
                                " must differ from 'position'");
  }
  SensorTrajectory t;
  t.type_ = Type::kFixed;
  t.waypoints_.clear();
  t.rotations_.clear();
  SensorWaypoint w;
  w.position = position;
  w.look_at = target;
  t.waypoints_.push_back(w);
  t.rotations_.push_back(LookAtRotation(position, target));
  return t;
}

StatusOr<SensorTrajectory> SensorTrajectory::Waypoints(std::vector<SensorWaypoint> waypoints) {
  if (waypoints.empty()) return InvalidArgumentError("waypoints trajectory: no waypoints");
  SensorTrajectory t;
  t.type_ = Type::kWaypoints;
  t.rotations_.clear();
  for (size_t i = 0; i < waypoints.size(); ++i) {
    const SensorWaypoint& w = waypoints[i];
    const std::string where = "waypoint " + std::to_string(i) + ": ";
    if (!std::isfinite(w.time_s) || !Finite(w.position)) {
      return InvalidArgumentError(where + "'time_s' and 'position' must be finite");
    }
    if (i > 0 && !(w.time_s > waypoints[i - 1].time_s)) {
      return InvalidArgumentError(where + "'time_s' " + std::to_string(w.time_s) +
                                  " must be greater than the previous waypoint's " +
                                  std::to_string(waypoints[i - 1].time_s));
    }
    if (w.look_at.has_value() == w.orientation.has_value()) {
      return InvalidArgumentError(where + "give exactly one of 'look_at' and 'orientation'");
    }
    if (w.look_at) {
      if (!Finite(*w.look_at) || (*w.look_at - w.position).norm() < 1e-9) {
        return InvalidArgumentError(where + "'look_at' must be finite and differ from 'position'");
      }
      t.rotations_.push_back(LookAtRotation(w.position, *w.look_at));
    } else {
      const double n = w.orientation->norm();
      if (!std::isfinite(n) || n < 1e-9) {
        return InvalidArgumentError(where + "'orientation' must be a non-zero quaternion");
      }
      t.rotations_.push_back(w.orientation->normalized());
    }
  }
  t.waypoints_ = std::move(waypoints);
  return t;
}

StatusOr<SensorTrajectory> SensorTrajectory::Orbit(const Eigen::Vector3d& centre, double radius_m,
                                                   double height_m, double speed_deg_s,
                                                   double start_deg, Direction direction) {
  if (!Finite(centre)) return InvalidArgumentError("orbit trajectory: 'centre' must be finite");
  if (!(radius_m > 0) || !std::isfinite(radius_m)) {
    return InvalidArgumentError("orbit trajectory: 'radius_m' must be a positive number of metres");
  }
  if (!std::isfinite(height_m) || !std::isfinite(speed_deg_s) || !std::isfinite(start_deg)) {
    return InvalidArgumentError(
        "orbit trajectory: 'height_m', 'speed_deg_s', 'start_deg' must "
        "be finite");
  }
  SensorTrajectory t;
  t.type_ = Type::kOrbit;
  t.waypoints_.clear();
  t.rotations_.clear();
  t.centre_ = centre;
  t.radius_m_ = radius_m;
  t.height_m_ = height_m;
  t.speed_deg_s_ = speed_deg_s;
  t.start_deg_ = start_deg;
  t.direction_ = direction;
  return t;
}

CameraPose SensorTrajectory::PoseAt(double t) const {
  if (type_ == Type::kOrbit) {
    const double s = direction_ == Direction::kClockwise ? -1.0 : 1.0;
    const double theta = (start_deg_ + s * speed_deg_s_ * t) * M_PI / 180.0;
    const Eigen::Vector3d eye(centre_.x() + radius_m_ * std::cos(theta),
                              centre_.y() + radius_m_ * std::sin(theta), height_m_);
    return CameraPose::LookAt(eye, centre_);
  }
  POSECAST_CHECK(!waypoints_.empty() && rotations_.size() == waypoints_.size());
  if (waypoints_.size() == 1 || t <= waypoints_.front().time_s) {
    return FromRotation(waypoints_.front().position, rotations_.front());
  }
  if (t >= waypoints_.back().time_s) {
    return FromRotation(waypoints_.back().position, rotations_.back());
  }
  // the segment [i, i + 1] that holds t
  const auto it = std::upper_bound(waypoints_.begin(), waypoints_.end(), t,
                                   [](double v, const SensorWaypoint& w) { return v < w.time_s; });
  const size_t i = static_cast<size_t>(it - waypoints_.begin()) - 1;
  const SensorWaypoint& a = waypoints_[i];
  const SensorWaypoint& b = waypoints_[i + 1];
  const double f = (t - a.time_s) / (b.time_s - a.time_s);
  const Eigen::Vector3d centre = (1 - f) * a.position + f * b.position;
  return FromRotation(centre, SlerpShortest(rotations_[i], rotations_[i + 1], f));
}

}  // namespace posecast
