#include "posecast/viewpoint/motion.h"

#include <algorithm>
#include <cmath>

namespace posecast {
namespace {

double Wrap(double a) {
  a = std::fmod(a + M_PI, 2 * M_PI);
  if (a < 0) a += 2 * M_PI;
  return a - M_PI;
}

double Horizontal(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::hypot(a.x() - b.x(), a.y() - b.y());
}

}  // namespace

Status RobotLimits::Validate() const {
  auto pos = [](double v) { return std::isfinite(v) && v > 0; };
  if (!pos(max_speed_mps) || !pos(max_turn_dps))
    return InvalidArgumentError("robot limits: max speed and max turn rate must be positive");
  if (!std::isfinite(min_distance_m) || min_distance_m < 0 || !std::isfinite(clearance_m) ||
      clearance_m < 0)
    return InvalidArgumentError("robot limits: min distance and clearance must be >= 0");
  if (!std::isfinite(min_height_m) || !std::isfinite(max_height_m) || min_height_m < 0 ||
      min_height_m > max_height_m)
    return InvalidArgumentError("robot limits: the height band must be finite, 0 <= low <= high");
  return Status::Ok();
}

std::vector<Obstacle> ObstaclesOf(const std::vector<TriangleMesh>& meshes) {
  std::vector<Obstacle> out;
  for (const TriangleMesh& m : meshes) {
    if (m.vertices.cols() == 0) continue;
    // flat on the floor (a mat, a plane at floor level): the robot drives over it
    if (m.vertices.row(2).maxCoeff() < 0.05f) continue;
    Obstacle o;
    o.lo = m.vertices.topRows<2>().rowwise().minCoeff().cast<double>();
    o.hi = m.vertices.topRows<2>().rowwise().maxCoeff().cast<double>();
    out.push_back(o);
  }
  return out;
}

CameraPose SensorState::pose() const {
  const Eigen::Vector3d f(std::cos(pitch_rad) * std::cos(yaw_rad),
                          std::cos(pitch_rad) * std::sin(yaw_rad), std::sin(pitch_rad));
  return CameraPose::LookAt(position, position + f);
}

SensorState SensorState::Looking(const Eigen::Vector3d& position, const Eigen::Vector3d& target) {
  SensorState s;
  s.position = position;
  const Eigen::Vector3d d = target - position;
  s.yaw_rad = std::atan2(d.y(), d.x());
  s.pitch_rad = std::atan2(d.z(), std::hypot(d.x(), d.y()));
  return s;
}

bool PositionAllowed(const Eigen::Vector3d& p, const Eigen::Vector3d& person,
                     const RobotLimits& limits, const std::vector<Obstacle>& obstacles) {
  if (!p.allFinite()) return false;
  if (p.z() < limits.min_height_m - 1e-9 || p.z() > limits.max_height_m + 1e-9) return false;
  if (Horizontal(p, person) < limits.min_distance_m - 1e-9) return false;
  const double c = limits.clearance_m;
  for (const Obstacle& o : obstacles)
    if (p.x() > o.lo.x() - c && p.x() < o.hi.x() + c && p.y() > o.lo.y() - c &&
        p.y() < o.hi.y() + c)
      return false;
  return true;
}

SensorState StepSensor(const SensorState& s, const Eigen::Vector3d& target,
                       const Eigen::Vector3d& aim, const Eigen::Vector3d& person, double dt,
                       const RobotLimits& limits, const std::vector<Obstacle>& obstacles) {
  SensorState out = s;
  const double reach = limits.max_speed_mps * dt;
  Eigen::Vector3d goal = target;
  goal.z() = std::clamp(goal.z(), limits.min_height_m, limits.max_height_m);
  // along the arc around the person from the sensor's bearing and distance to the goal's, as
  // far as the speed allows: circling keeps the distance where a chord would cut inside
  Eigen::Vector3d d = goal - s.position;
  const Eigen::Vector2d a = (s.position - person).head<2>(), b = (goal - person).head<2>();
  if (a.norm() > 1e-6 && b.norm() > 1e-6) {
    const double r0 = a.norm(), r1 = b.norm(), t0 = std::atan2(a.y(), a.x());
    const double dt_arc = Wrap(std::atan2(b.y(), b.x()) - t0);
    auto arc = [&](double f) -> Eigen::Vector3d {
      const double r = r0 + f * (r1 - r0), t = t0 + f * dt_arc;
      return Eigen::Vector3d(person.x() + r * std::cos(t), person.y() + r * std::sin(t),
                             s.position.z() + f * (goal.z() - s.position.z())) -
             s.position;
    };
    double lo = 0, hi = 1;
    if (arc(1).norm() > reach) {
      for (int it = 0; it < 40; ++it) {
        const double mid = 0.5 * (lo + hi);
        (arc(mid).norm() <= reach ? lo : hi) = mid;
      }
      hi = lo;
    }
    d = arc(hi);
  }
  if (d.norm() > reach) d *= reach / d.norm();
  // the step, else the step turned about the vertical by 15, 30, .. 90 degrees
  auto turned = [](const Eigen::Vector3d& v, double a) {
    return Eigen::Vector3d(std::cos(a) * v.x() - std::sin(a) * v.y(),
                           std::sin(a) * v.x() + std::cos(a) * v.y(), v.z());
  };
  bool moved = false;
  for (int k = 0; k <= 12 && !moved && d.squaredNorm() > 0; ++k) {
    const Eigen::Vector3d p = s.position + turned(d, (k + 1) / 2 * (M_PI / 12) * (k % 2 ? 1 : -1));
    if (PositionAllowed(p, person, limits, obstacles)) {
      out.position = p;
      moved = true;
    }
  }
  if (!moved && Horizontal(s.position, person) < limits.min_distance_m) {
    // the person came too close: back away, along the line from the person or turned from it
    // up to 90 degrees, to where no obstacle is
    Eigen::Vector3d away = s.position - person;
    away.z() = 0;
    if (away.norm() < 1e-9) away = Eigen::Vector3d::UnitX();
    away = away.normalized() * reach;
    RobotLimits free = limits;
    free.min_distance_m = 0;
    for (int k = 0; k <= 12 && !moved; ++k) {
      const Eigen::Vector3d p =
          s.position + turned(away, (k + 1) / 2 * (M_PI / 12) * (k % 2 ? 1 : -1));
      if (Horizontal(p, person) > Horizontal(s.position, person) &&
          PositionAllowed(p, person, free, obstacles)) {
        out.position = p;
        moved = true;
      }
    }
  }
  // turn towards the aim
  const SensorState want = SensorState::Looking(out.position, aim);
  const double turn = limits.max_turn_dps * M_PI / 180 * dt;
  out.yaw_rad = Wrap(s.yaw_rad + std::clamp(Wrap(want.yaw_rad - s.yaw_rad), -turn, turn));
  out.pitch_rad = s.pitch_rad + std::clamp(want.pitch_rad - s.pitch_rad, -turn, turn);
  return out;
}

}  // namespace posecast
