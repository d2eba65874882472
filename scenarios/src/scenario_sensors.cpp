// The sensors of a scenario: name, preset, overrides and where the sensor is over time (a
// fixed pose, waypoints or an orbit).
#include "scenario_parser.h"

#include <limits>
#include <set>

namespace posecast::scenario_parsing {
namespace {

// a trajectory constructor's message, placed at the node that produced it
Status AtNode(const Parser& p, const YAML::Node& n, const std::string& path, const Status& s) {
  return p.Error(n, path, s.message());
}

}  // namespace

StatusOr<SensorTrajectory> Parser::ParsePose(const YAML::Node& n, const std::string& path,
                                             bool check_keys) const {
  POSECAST_RETURN_IF_ERROR(RequireMap(n, path));
  if (check_keys) POSECAST_RETURN_IF_ERROR(CheckKeys(n, path, {"position", "look_at"}));
  POSECAST_ASSIGN_OR_RETURN(YAML::Node pos, Required(n, path, "position"));
  POSECAST_ASSIGN_OR_RETURN(Eigen::Vector3d position, Vector(pos, path + ".position", 3));
  POSECAST_ASSIGN_OR_RETURN(YAML::Node look, Required(n, path, "look_at"));
  POSECAST_ASSIGN_OR_RETURN(Eigen::Vector3d look_at, Vector(look, path + ".look_at", 3));
  auto t = SensorTrajectory::Fixed(position, look_at);
  if (!t.ok()) return AtNode(*this, look, path + ".look_at", t.status());
  return t;
}

StatusOr<SensorTrajectory> Parser::ParseTrajectory(const YAML::Node& n,
                                                   const std::string& path) const {
  POSECAST_RETURN_IF_ERROR(RequireMap(n, path));
  POSECAST_ASSIGN_OR_RETURN(YAML::Node type_node, Required(n, path, "type"));
  POSECAST_ASSIGN_OR_RETURN(std::string type, String(type_node, path + ".type"));
  if (type == "fixed") {
    POSECAST_RETURN_IF_ERROR(CheckKeys(n, path, {"type", "position", "look_at"}));
    return ParsePose(n, path, false);
  }
  if (type == "waypoints") {
    POSECAST_RETURN_IF_ERROR(CheckKeys(n, path, {"type", "waypoints"}));
    POSECAST_ASSIGN_OR_RETURN(YAML::Node list, Required(n, path, "waypoints"));
    POSECAST_RETURN_IF_ERROR(RequireList(list, path + ".waypoints"));
    std::vector<SensorWaypoint> points;
    for (size_t i = 0; i < list.size(); ++i) {
      const YAML::Node w = list[i];
      const std::string wp = path + ".waypoints[" + std::to_string(i) + "]";
      POSECAST_RETURN_IF_ERROR(RequireMap(w, wp));
      POSECAST_RETURN_IF_ERROR(CheckKeys(w, wp, {"time_s", "position", "look_at", "orientation"}));
      SensorWaypoint p;
      POSECAST_ASSIGN_OR_RETURN(YAML::Node time, Required(w, wp, "time_s"));
      POSECAST_ASSIGN_OR_RETURN(p.time_s, Number(time, wp + ".time_s"));
      if (i > 0 && !(p.time_s > points.back().time_s)) {
        return Error(time, wp + ".time_s", "must be greater than the previous waypoint's time_s");
      }
      POSECAST_ASSIGN_OR_RETURN(YAML::Node pos, Required(w, wp, "position"));
      POSECAST_ASSIGN_OR_RETURN(p.position, Vector(pos, wp + ".position", 3));
      if (w["look_at"].IsDefined() == w["orientation"].IsDefined()) {
        return Error(w, wp, "needs exactly one of 'look_at' and 'orientation'");
      }
      if (w["look_at"]) {
        POSECAST_ASSIGN_OR_RETURN(p.look_at, Vector(w["look_at"], wp + ".look_at", 3));
        if ((*p.look_at - p.position).norm() < 1e-9) {
          return Error(w["look_at"], wp + ".look_at", "must differ from 'position'");
        }
      } else {
        const YAML::Node q = w["orientation"];
        const std::string key = wp + ".orientation";
        if (!q.IsSequence() || q.size() != 4) {
          return Error(q, key, "must be a quaternion [w, x, y, z]");
        }
        double c[4];
        for (int k = 0; k < 4; ++k) {
          POSECAST_ASSIGN_OR_RETURN(c[k], Number(q[k], key + "[" + std::to_string(k) + "]"));
        }
        Eigen::Quaterniond quat(c[0], c[1], c[2], c[3]);
        if (quat.norm() < 1e-9) return Error(q, key, "must be a non-zero quaternion");
        p.orientation = quat.normalized();
      }
      points.push_back(p);
    }
    auto t = SensorTrajectory::Waypoints(std::move(points));
    if (!t.ok()) return AtNode(*this, list, path + ".waypoints", t.status());
    return t;
  }
  if (type == "orbit") {
    POSECAST_RETURN_IF_ERROR(CheckKeys(
        n, path,
        {"type", "centre", "radius_m", "height_m", "speed_deg_s", "start_deg", "direction"}));
    POSECAST_ASSIGN_OR_RETURN(YAML::Node c, Required(n, path, "centre"));
    POSECAST_ASSIGN_OR_RETURN(Eigen::Vector3d centre, Vector(c, path + ".centre", 3));
    POSECAST_ASSIGN_OR_RETURN(YAML::Node r, Required(n, path, "radius_m"));
    const double inf = std::numeric_limits<double>::infinity();
    POSECAST_ASSIGN_OR_RETURN(double radius,
                              NumberIn(r, path + ".radius_m", 0, inf, true, true, "m"));
    double height = centre.z(), speed = 0, start = -90;
    if (n["height_m"]) {
      POSECAST_ASSIGN_OR_RETURN(height, Number(n["height_m"], path + ".height_m"));
    }
    if (n["speed_deg_s"]) {
      POSECAST_ASSIGN_OR_RETURN(speed, Number(n["speed_deg_s"], path + ".speed_deg_s"));
    }
    if (n["start_deg"]) {
      POSECAST_ASSIGN_OR_RETURN(start, Number(n["start_deg"], path + ".start_deg"));
    }
    auto dir = SensorTrajectory::Direction::kCounterClockwise;
    if (n["direction"]) {
      POSECAST_ASSIGN_OR_RETURN(std::string d, String(n["direction"], path + ".direction"));
      if (d == "cw") {
        dir = SensorTrajectory::Direction::kClockwise;
      } else if (d != "ccw") {
        return Error(n["direction"], path + ".direction", "must be ccw or cw, got '" + d + "'");
      }
    }
    auto t = SensorTrajectory::Orbit(centre, radius, height, speed, start, dir);
    if (!t.ok()) return AtNode(*this, n, path, t.status());
    return t;
  }
  return Error(type_node, path + ".type", "must be fixed, waypoints or orbit, got '" + type + "'");
}

Status Parser::ParseSensors(const YAML::Node& list, Scenario* s) const {
  POSECAST_RETURN_IF_ERROR(RequireList(list, "sensors"));
  std::set<std::string> names;
  for (size_t i = 0; i < list.size(); ++i) {
    const YAML::Node n = list[i];
    const std::string path = "sensors[" + std::to_string(i) + "]";
    POSECAST_RETURN_IF_ERROR(RequireMap(n, path));
    POSECAST_RETURN_IF_ERROR(
        CheckKeys(n, path, {"name", "preset", "overrides", "pose", "trajectory", "follow"}));
    ScenarioSensor sensor;
    sensor.line = n.Mark().line + 1;
    POSECAST_ASSIGN_OR_RETURN(YAML::Node name, Required(n, path, "name"));
    POSECAST_ASSIGN_OR_RETURN(sensor.name, Identifier(name, path + ".name"));
    if (!names.insert(sensor.name).second) {
      return Error(name, path + ".name",
                   "'" + sensor.name + "' is already the name of another sensor");
    }
    POSECAST_ASSIGN_OR_RETURN(YAML::Node preset, Required(n, path, "preset"));
    POSECAST_ASSIGN_OR_RETURN(sensor.preset, Identifier(preset, path + ".preset"));
    if (n["overrides"]) {
      const YAML::Node o = n["overrides"];
      POSECAST_RETURN_IF_ERROR(RequireMap(o, path + ".overrides"));
      for (auto it = o.begin(); it != o.end(); ++it) {
        POSECAST_ASSIGN_OR_RETURN(std::string key, Identifier(it->first, path + ".overrides"));
        const std::string full = path + ".overrides." + key;
        POSECAST_ASSIGN_OR_RETURN(ScenarioValue v, Scalar(it->second, full));
        const YAML::Mark m = it->first.Mark();
        v.line = m.line + 1;
        v.column = m.column + 1;
        if (!sensor.overrides.emplace(key, v).second) {
          return Error(it->first, full, "appears more than once");
        }
      }
    }
    if (n["follow"]) {
      POSECAST_ASSIGN_OR_RETURN(sensor.follow, Bool(n["follow"], path + ".follow"));
    }
    const bool has_pose = n["pose"].IsDefined(), has_traj = n["trajectory"].IsDefined();
    if (has_pose == has_traj) {
      return Error(n, path, "needs exactly one of 'pose' and 'trajectory'");
    }
    if (has_pose) {
      POSECAST_ASSIGN_OR_RETURN(sensor.trajectory, ParsePose(n["pose"], path + ".pose"));
    } else {
      POSECAST_ASSIGN_OR_RETURN(sensor.trajectory,
                                ParseTrajectory(n["trajectory"], path + ".trajectory"));
    }
    s->sensors.push_back(std::move(sensor));
  }
  return Status::Ok();
}

}  // namespace posecast::scenario_parsing
