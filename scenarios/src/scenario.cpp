#include "posecast/scenarios/scenario.h"

#include <yaml-cpp/yaml.h>

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <set>
#include <sstream>

#include "posecast/core/data_paths.h"

namespace posecast {
namespace {

namespace fs = std::filesystem;

const char* TypeName(const YAML::Node& n) {
  switch (n.Type()) {
    case YAML::NodeType::Null: return "nothing (null)";
    case YAML::NodeType::Scalar: return "a scalar";
    case YAML::NodeType::Sequence: return "a list";
    case YAML::NodeType::Map: return "a map";
    default: return "an undefined node";
  }
}

// Reads one scenario text; every error names source:line:column and the key path.
class Parser {
 public:
  Parser(std::string source, ScenarioParseOptions options)
      : source_(std::move(source)), options_(std::move(options)) {}

  Status Error(const YAML::Node& at, const std::string& key, const std::string& what) const {
    const YAML::Mark m = at.Mark();
    std::ostringstream os;
    os << source_;
    if (!m.is_null()) os << ":" << m.line + 1 << ":" << m.column + 1;
    os << ": '" << key << "' " << what;
    return InvalidArgumentError(os.str());
  }

  // unknown and repeated keys of a map, in the order written
  Status CheckKeys(const YAML::Node& map, const std::string& path,
                   const std::vector<std::string>& allowed) const {
    std::set<std::string> seen;
    for (auto it = map.begin(); it != map.end(); ++it) {
      const std::string key = it->first.IsScalar() ? it->first.Scalar() : std::string("?");
      const std::string full = path.empty() ? key : path + "." + key;
      if (!it->first.IsScalar()) return Error(it->first, full, "is not a valid key");
      bool known = false;
      for (const auto& a : allowed) known = known || a == key;
      if (!known) {
        std::string list;
        for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
        return Error(it->first, full,
                     "is not a known key" + std::string(path.empty() ? "" : " of '" + path + "'") +
                         " (expected one of: " + list + ")");
      }
      if (!seen.insert(key).second) return Error(it->first, full, "appears more than once");
    }
    return Status::Ok();
  }

  Status RequireMap(const YAML::Node& n, const std::string& key) const {
    if (!n.IsMap()) return Error(n, key, std::string("must be a map, got ") + TypeName(n));
    return Status::Ok();
  }

  // a non-empty list; an optional one may be omitted instead
  Status RequireList(const YAML::Node& n, const std::string& key, bool optional = false) const {
    if (!n.IsSequence()) return Error(n, key, std::string("must be a list, got ") + TypeName(n));
    if (n.size() == 0) {
      return Error(n, key,
                   optional ? "must not be an empty list (omit the key for none)"
                            : "must list at least one entry, got an empty list");
    }
    return Status::Ok();
  }

  // the value of a required key, or an error at the map
  StatusOr<YAML::Node> Required(const YAML::Node& map, const std::string& path,
                                const std::string& key) const {
    YAML::Node n = map[key];
    if (!n.IsDefined()) {
      return Error(map, Join(path, key),
                   "is required" + std::string(path.empty() ? "" : " in '" + path + "'"));
    }
    return n;
  }

  static std::string Join(const std::string& path, const std::string& key) {
    return path.empty() ? key : path + "." + key;
  }

  StatusOr<std::string> String(const YAML::Node& n, const std::string& key) const {
    if (!n.IsScalar()) return Error(n, key, std::string("must be a string, got ") + TypeName(n));
    return n.Scalar();
  }

  StatusOr<std::string> Identifier(const YAML::Node& n, const std::string& key) const {
    POSECAST_ASSIGN_OR_RETURN(std::string s, String(n, key));
    bool ok = !s.empty();
    for (char c : s)
      ok = ok && (std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-' || c == '.');
    if (!ok)
      return Error(n, key, "must be a name of letters, digits, '_', '-' or '.', got '" + s + "'");
    return s;
  }

  StatusOr<double> Number(const YAML::Node& n, const std::string& key) const {
    if (!n.IsScalar()) return Error(n, key, std::string("must be a number, got ") + TypeName(n));
    const std::string& s = n.Scalar();
    errno = 0;
    char* end = nullptr;
    const double v = std::strtod(s.c_str(), &end);
    if (s.empty() || end != s.c_str() + s.size() || errno == ERANGE || !std::isfinite(v)) {
      return Error(n, key, "must be a finite number, got '" + s + "'");
    }
    return v;
  }

  // a number in [lo, hi] (open ends when the flags say so)
  StatusOr<double> NumberIn(const YAML::Node& n, const std::string& key, double lo, double hi,
                            bool lo_open, bool hi_open, const std::string& unit) const {
    POSECAST_ASSIGN_OR_RETURN(double v, Number(n, key));
    const bool ok = (lo_open ? v > lo : v >= lo) && (hi_open ? v < hi : v <= hi);
    if (!ok) {
      std::ostringstream os;
      os << "must be in " << (lo_open ? "(" : "[") << lo << ", ";
      if (std::isinf(hi))
        os << "inf)";
      else
        os << hi << (hi_open ? ")" : "]");
      if (!unit.empty()) os << " " << unit;
      os << ", got " << n.Scalar();
      return Error(n, key, os.str());
    }
    return v;
  }

  StatusOr<uint64_t> Unsigned(const YAML::Node& n, const std::string& key) const {
    if (!n.IsScalar()) return Error(n, key, std::string("must be an integer, got ") + TypeName(n));
    const std::string& s = n.Scalar();
    bool digits = !s.empty() && s.size() <= 20;
    for (char c : s) digits = digits && c >= '0' && c <= '9';
    errno = 0;
    const unsigned long long v = digits ? std::strtoull(s.c_str(), nullptr, 10) : 0;
    if (!digits || errno == ERANGE) {
      return Error(n, key, "must be an integer in [0, 2^64 - 1], got '" + s + "'");
    }
    return static_cast<uint64_t>(v);
  }

  StatusOr<int64_t> Integer(const YAML::Node& n, const std::string& key, int64_t lo,
                            int64_t hi) const {
    if (!n.IsScalar()) return Error(n, key, std::string("must be an integer, got ") + TypeName(n));
    const std::string& s = n.Scalar();
    errno = 0;
    char* end = nullptr;
    const long long v = std::strtoll(s.c_str(), &end, 10);
    if (s.empty() || end != s.c_str() + s.size() || errno == ERANGE) {
      return Error(n, key, "must be an integer, got '" + s + "'");
    }
    if (v < lo || v > hi) {
      return Error(n, key,
                   "must be in [" + std::to_string(lo) + ", " + std::to_string(hi) + "], got " + s);
    }
    return static_cast<int64_t>(v);
  }

  static std::optional<bool> BoolText(const std::string& s) {
    if (s == "true" || s == "True" || s == "TRUE") return true;
    if (s == "false" || s == "False" || s == "FALSE") return false;
    return std::nullopt;
  }

  StatusOr<bool> Bool(const YAML::Node& n, const std::string& key) const {
    if (n.IsScalar()) {
      if (auto b = BoolText(n.Scalar())) return *b;
    }
    return Error(n, key,
                 "must be true or false, got " +
                     (n.IsScalar() ? "'" + n.Scalar() + "'" : std::string(TypeName(n))));
  }

  StatusOr<Eigen::Vector3d> Vector(const YAML::Node& n, const std::string& key, int size) const {
    if (!n.IsSequence() || static_cast<int>(n.size()) != size) {
      return Error(
          n, key,
          "must be a list of " + std::to_string(size) + " numbers, got " +
              (n.IsSequence() ? std::to_string(n.size()) + " items" : std::string(TypeName(n))));
    }
    Eigen::Vector3d v = Eigen::Vector3d::Zero();
    for (int i = 0; i < size; ++i) {
      POSECAST_ASSIGN_OR_RETURN(v[i], Number(n[i], key + "[" + std::to_string(i) + "]"));
    }
    return v;
  }

  StatusOr<ScenarioValue> Scalar(const YAML::Node& n, const std::string& key) const {
    if (!n.IsScalar()) return Error(n, key, std::string("must be a scalar, got ") + TypeName(n));
    const YAML::Mark m = n.Mark();
    return ScenarioValue{n.Scalar(), m.line + 1, m.column + 1, ""};
  }

  // resolves a path against the scenario's folder, then the shipped data folder
  StatusOr<std::string> Path(const YAML::Node& n, const std::string& key) const {
    POSECAST_ASSIGN_OR_RETURN(std::string s, String(n, key));
    if (s.empty()) return Error(n, key, "must be a file path, got an empty string");
    std::vector<std::string> tried;
    if (fs::path(s).is_absolute()) {
      tried.push_back(s);
    } else {
      if (!options_.base_dir.empty()) tried.push_back((fs::path(options_.base_dir) / s).string());
      tried.push_back(DataPath(s));
    }
    if (!options_.check_files_exist) return tried.front();
    for (const auto& t : tried) {
      std::error_code ec;
      if (fs::is_regular_file(t, ec)) return t;
    }
    std::string list;
    for (const auto& t : tried) list += (list.empty() ? "" : ", ") + t;
    return Error(n, key, "names a file that does not exist (tried " + list + ")");
  }

  StatusOr<Scenario> Parse(const std::string& text);

 private:
  Status ParseBodies(const YAML::Node& n, Scenario* s) const;
  Status ParseClips(const YAML::Node& n, Scenario* s) const;
  Status ParseSensors(const YAML::Node& n, Scenario* s) const;
  StatusOr<SensorTrajectory> ParseTrajectory(const YAML::Node& n, const std::string& path) const;
  StatusOr<SensorTrajectory> ParsePose(const YAML::Node& n, const std::string& path,
                                       bool check_keys = true) const;
  Status ParseNoise(const YAML::Node& n, Scenario* s) const;
  Status ParseOccluders(const YAML::Node& n, Scenario* s) const;
  Status ParseRandomOccluders(const YAML::Node& n, Scenario* s) const;
  Status ParseOutputs(const YAML::Node& n, Scenario* s) const;

  std::string source_;
  ScenarioParseOptions options_;
};

// a trajectory constructor's message, placed at the node that produced it
Status AtNode(const Parser& p, const YAML::Node& n, const std::string& path, const Status& s) {
  return p.Error(n, path, s.message());
}

StatusOr<Scenario> Parser::Parse(const std::string& text) {
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    std::ostringstream os;
    os << source_ << ":" << e.mark.line + 1 << ":" << e.mark.column + 1
       << ": YAML syntax error: " << e.msg;
    return InvalidArgumentError(os.str());
  }
  if (!root.IsMap()) {
    return InvalidArgumentError(source_ + ": a scenario must be a YAML map of keys, got " +
                                TypeName(root));
  }
  POSECAST_RETURN_IF_ERROR(
      CheckKeys(root, "",
                {"schema_version", "name", "seed", "fps", "frames", "bodies", "clips", "sensors",
                 "noise", "occluders", "random_occluders", "outputs"}));
  Scenario s;
  s.source = source_;
  s.text_hash = ScenarioTextHash(text);

  POSECAST_ASSIGN_OR_RETURN(YAML::Node version, Required(root, "", "schema_version"));
  POSECAST_ASSIGN_OR_RETURN(int64_t v, Integer(version, "schema_version", 0, 1 << 30));
  if (v != 1) {
    return Error(version, "schema_version",
                 "is " + std::to_string(v) + "; this posecast reads schema_version 1 only");
  }
  s.schema_version = 1;
  POSECAST_ASSIGN_OR_RETURN(YAML::Node name, Required(root, "", "name"));
  POSECAST_ASSIGN_OR_RETURN(s.name, Identifier(name, "name"));
  if (root["seed"]) {
    POSECAST_ASSIGN_OR_RETURN(s.seed, Unsigned(root["seed"], "seed"));
  }
  if (root["fps"]) {
    POSECAST_ASSIGN_OR_RETURN(s.fps, NumberIn(root["fps"], "fps", 0, 1000, true, false, "Hz"));
  }
  if (root["frames"]) {
    POSECAST_ASSIGN_OR_RETURN(
        s.frames, Integer(root["frames"], "frames", 1, std::numeric_limits<int32_t>::max()));
  }
  POSECAST_ASSIGN_OR_RETURN(YAML::Node bodies, Required(root, "", "bodies"));
  POSECAST_RETURN_IF_ERROR(ParseBodies(bodies, &s));
  POSECAST_ASSIGN_OR_RETURN(YAML::Node clips, Required(root, "", "clips"));
  POSECAST_RETURN_IF_ERROR(ParseClips(clips, &s));
  POSECAST_ASSIGN_OR_RETURN(YAML::Node sensors, Required(root, "", "sensors"));
  POSECAST_RETURN_IF_ERROR(ParseSensors(sensors, &s));
  if (root["noise"]) POSECAST_RETURN_IF_ERROR(ParseNoise(root["noise"], &s));
  if (root["occluders"]) POSECAST_RETURN_IF_ERROR(ParseOccluders(root["occluders"], &s));
  if (root["random_occluders"]) {
    POSECAST_RETURN_IF_ERROR(ParseRandomOccluders(root["random_occluders"], &s));
  }
  if (root["outputs"]) POSECAST_RETURN_IF_ERROR(ParseOutputs(root["outputs"], &s));
  return s;
}

Status Parser::ParseBodies(const YAML::Node& list, Scenario* s) const {
  POSECAST_RETURN_IF_ERROR(RequireList(list, "bodies"));
  std::set<std::string> names;
  for (size_t i = 0; i < list.size(); ++i) {
    const YAML::Node n = list[i];
    const std::string path = "bodies[" + std::to_string(i) + "]";
    POSECAST_RETURN_IF_ERROR(RequireMap(n, path));
    POSECAST_RETURN_IF_ERROR(CheckKeys(n, path, {"name", "file"}));
    ScenarioBody b;
    b.line = n.Mark().line + 1;
    POSECAST_ASSIGN_OR_RETURN(YAML::Node name, Required(n, path, "name"));
    POSECAST_ASSIGN_OR_RETURN(b.name, Identifier(name, path + ".name"));
    if (!names.insert(b.name).second) {
      return Error(name, path + ".name", "'" + b.name + "' is already the name of another body");
    }
    POSECAST_ASSIGN_OR_RETURN(YAML::Node file, Required(n, path, "file"));
    POSECAST_ASSIGN_OR_RETURN(b.file, Path(file, path + ".file"));
    s->bodies.push_back(std::move(b));
  }
  return Status::Ok();
}

Status Parser::ParseClips(const YAML::Node& list, Scenario* s) const {
  POSECAST_RETURN_IF_ERROR(RequireList(list, "clips"));
  for (size_t i = 0; i < list.size(); ++i) {
    const YAML::Node n = list[i];
    const std::string path = "clips[" + std::to_string(i) + "]";
    POSECAST_RETURN_IF_ERROR(RequireMap(n, path));
    POSECAST_RETURN_IF_ERROR(CheckKeys(n, path, {"file", "action", "body", "start_s", "end_s"}));
    ScenarioClip c;
    c.line = n.Mark().line + 1;
    POSECAST_ASSIGN_OR_RETURN(YAML::Node file, Required(n, path, "file"));
    POSECAST_ASSIGN_OR_RETURN(c.file, Path(file, path + ".file"));
    POSECAST_ASSIGN_OR_RETURN(YAML::Node action, Required(n, path, "action"));
    POSECAST_ASSIGN_OR_RETURN(c.action, Identifier(action, path + ".action"));
    if (n["body"]) {
      POSECAST_ASSIGN_OR_RETURN(c.body, Identifier(n["body"], path + ".body"));
      bool found = false;
      for (const auto& b : s->bodies) found = found || b.name == c.body;
      if (!found) {
        return Error(n["body"], path + ".body", "names no body in 'bodies', got '" + c.body + "'");
      }
    }
    const double inf = std::numeric_limits<double>::infinity();
    if (n["start_s"]) {
      POSECAST_ASSIGN_OR_RETURN(
          c.start_s, NumberIn(n["start_s"], path + ".start_s", 0, inf, false, true, "s"));
    }
    if (n["end_s"]) {
      POSECAST_ASSIGN_OR_RETURN(
          c.end_s, NumberIn(n["end_s"], path + ".end_s", c.start_s, inf, true, true, "s"));
    }
    s->clips.push_back(std::move(c));
  }
  return Status::Ok();
}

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

Status Parser::ParseNoise(const YAML::Node& n, Scenario* s) const {
  POSECAST_RETURN_IF_ERROR(RequireMap(n, "noise"));
  std::vector<std::string> allowed = ScenarioNoiseEffects();
  allowed.insert(allowed.begin(), "enabled");
  POSECAST_RETURN_IF_ERROR(CheckKeys(n, "noise", allowed));
  // a bool or a number, as text
  auto value = [&](const YAML::Node& v, const YAML::Node& key_node,
                   const std::string& key) -> StatusOr<ScenarioValue> {
    POSECAST_ASSIGN_OR_RETURN(ScenarioValue out, Scalar(v, key));
    if (!BoolText(out.value)) {
      auto num = Number(v, key);
      if (!num.ok())
        return Error(v, key, "must be true, false or a number, got '" + out.value + "'");
    }
    const YAML::Mark m = key_node.Mark();
    out.line = m.line + 1;
    out.column = m.column + 1;
    return out;
  };
  for (auto it = n.begin(); it != n.end(); ++it) {
    const std::string key = it->first.Scalar();
    const std::string full = "noise." + key;
    if (key == "enabled") {
      POSECAST_ASSIGN_OR_RETURN(s->noise.enabled, Bool(it->second, full));
    } else if (it->second.IsMap()) {
      for (auto p = it->second.begin(); p != it->second.end(); ++p) {
        POSECAST_ASSIGN_OR_RETURN(std::string param, Identifier(p->first, full));
        POSECAST_ASSIGN_OR_RETURN(ScenarioValue v, value(p->second, p->first, full + "." + param));
        if (!s->noise.effects.emplace(key + "." + param, v).second) {
          return Error(p->first, full + "." + param, "appears more than once");
        }
      }
    } else {
      POSECAST_ASSIGN_OR_RETURN(ScenarioValue v, value(it->second, it->first, full));
      s->noise.effects[key] = v;
    }
  }
  return Status::Ok();
}

Status Parser::ParseOccluders(const YAML::Node& list, Scenario* s) const {
  POSECAST_RETURN_IF_ERROR(RequireList(list, "occluders", true));
  std::set<std::string> names;
  const double inf = std::numeric_limits<double>::infinity();
  for (size_t i = 0; i < list.size(); ++i) {
    const YAML::Node n = list[i];
    const std::string path = "occluders[" + std::to_string(i) + "]";
    POSECAST_RETURN_IF_ERROR(RequireMap(n, path));
    ScenarioOccluder o;
    o.line = n.Mark().line + 1;
    POSECAST_ASSIGN_OR_RETURN(YAML::Node type_node, Required(n, path, "type"));
    POSECAST_ASSIGN_OR_RETURN(std::string type, String(type_node, path + ".type"));
    if (type == "box") {
      o.type = OccluderType::kBox;
      POSECAST_RETURN_IF_ERROR(
          CheckKeys(n, path, {"type", "name", "position", "size_m", "yaw_deg"}));
    } else if (type == "plane") {
      o.type = OccluderType::kPlane;
      POSECAST_RETURN_IF_ERROR(
          CheckKeys(n, path, {"type", "name", "position", "size_m", "normal"}));
    } else if (type == "mesh") {
      o.type = OccluderType::kMesh;
      POSECAST_RETURN_IF_ERROR(
          CheckKeys(n, path, {"type", "name", "position", "yaw_deg", "file", "scale"}));
    } else {
      return Error(type_node, path + ".type", "must be box, plane or mesh, got '" + type + "'");
    }
    if (n["name"]) {
      POSECAST_ASSIGN_OR_RETURN(o.name, Identifier(n["name"], path + ".name"));
      if (!names.insert(o.name).second) {
        return Error(n["name"], path + ".name",
                     "'" + o.name + "' is already the name of another occluder");
      }
    }
    if (o.type == OccluderType::kMesh) {
      POSECAST_ASSIGN_OR_RETURN(YAML::Node file, Required(n, path, "file"));
      POSECAST_ASSIGN_OR_RETURN(o.file, Path(file, path + ".file"));
      if (n["position"]) {
        POSECAST_ASSIGN_OR_RETURN(o.position, Vector(n["position"], path + ".position", 3));
      }
      if (n["scale"]) {
        POSECAST_ASSIGN_OR_RETURN(o.scale,
                                  NumberIn(n["scale"], path + ".scale", 0, inf, true, true, ""));
      }
    } else {
      POSECAST_ASSIGN_OR_RETURN(YAML::Node pos, Required(n, path, "position"));
      POSECAST_ASSIGN_OR_RETURN(o.position, Vector(pos, path + ".position", 3));
      POSECAST_ASSIGN_OR_RETURN(YAML::Node size, Required(n, path, "size_m"));
      const int dims = o.type == OccluderType::kBox ? 3 : 2;
      POSECAST_ASSIGN_OR_RETURN(o.size_m, Vector(size, path + ".size_m", dims));
      for (int k = 0; k < dims; ++k) {
        if (!(o.size_m[k] > 0)) {
          return Error(size[k], path + ".size_m[" + std::to_string(k) + "]",
                       "must be a positive number of metres, got " + size[k].Scalar());
        }
      }
    }
    if (n["yaw_deg"]) {
      POSECAST_ASSIGN_OR_RETURN(o.yaw_deg, Number(n["yaw_deg"], path + ".yaw_deg"));
    }
    if (n["normal"]) {
      POSECAST_ASSIGN_OR_RETURN(o.normal, Vector(n["normal"], path + ".normal", 3));
      if (o.normal.norm() < 1e-9) return Error(n["normal"], path + ".normal", "must be non-zero");
      o.normal.normalize();
    }
    s->occluders.push_back(std::move(o));
  }
  return Status::Ok();
}

Status Parser::ParseRandomOccluders(const YAML::Node& n, Scenario* s) const {
  const std::string path = "random_occluders";
  POSECAST_RETURN_IF_ERROR(RequireMap(n, path));
  POSECAST_RETURN_IF_ERROR(
      CheckKeys(n, path, {"count", "target_fraction", "seed_offset", "size_range_m"}));
  ScenarioRandomOccluders r;
  r.line = n.Mark().line + 1;
  POSECAST_ASSIGN_OR_RETURN(YAML::Node count, Required(n, path, "count"));
  POSECAST_ASSIGN_OR_RETURN(int64_t c, Integer(count, path + ".count", 1, 100));
  r.count = static_cast<int>(c);
  if (n["target_fraction"]) {
    POSECAST_ASSIGN_OR_RETURN(
        r.target_fraction,
        NumberIn(n["target_fraction"], path + ".target_fraction", 0, 1, true, false, ""));
  }
  if (n["seed_offset"]) {
    POSECAST_ASSIGN_OR_RETURN(r.seed_offset, Unsigned(n["seed_offset"], path + ".seed_offset"));
  }
  if (n["size_range_m"]) {
    const YAML::Node range = n["size_range_m"];
    POSECAST_ASSIGN_OR_RETURN(Eigen::Vector3d v, Vector(range, path + ".size_range_m", 2));
    if (!(v[0] > 0) || !(v[1] >= v[0])) {
      return Error(range, path + ".size_range_m", "must be [min, max] metres with 0 < min <= max");
    }
    r.size_min_m = v[0];
    r.size_max_m = v[1];
  }
  s->random_occluders = r;
  return Status::Ok();
}

Status Parser::ParseOutputs(const YAML::Node& n, Scenario* s) const {
  POSECAST_RETURN_IF_ERROR(RequireMap(n, "outputs"));
  ScenarioOutputs& o = s->outputs;
  const std::vector<std::pair<std::string, bool*>> fields = {
      {"depth_png", &o.depth_png},     {"labels_png", &o.labels_png}, {"joints_csv", &o.joints_csv},
      {"camera_json", &o.camera_json}, {"meta_json", &o.meta_json},   {"cloud_pcd", &o.cloud_pcd},
      {"itop_h5", &o.itop_h5},         {"previews", &o.previews}};
  std::vector<std::string> allowed;
  for (const auto& f : fields) allowed.push_back(f.first);
  POSECAST_RETURN_IF_ERROR(CheckKeys(n, "outputs", allowed));
  for (const auto& f : fields) {
    if (n[f.first]) {
      POSECAST_ASSIGN_OR_RETURN(*f.second, Bool(n[f.first], "outputs." + f.first));
    }
  }
  return Status::Ok();
}

}  // namespace

StatusOr<Scenario> ParseScenario(const std::string& yaml_text, const std::string& source,
                                 const ScenarioParseOptions& options) {
  try {
    Parser parser(source, options);
    return parser.Parse(yaml_text);
  } catch (const YAML::Exception& e) {
    std::ostringstream os;
    os << source << ":" << e.mark.line + 1 << ":" << e.mark.column + 1 << ": " << e.msg;
    return InvalidArgumentError(os.str());
  } catch (const std::exception& e) {
    return InternalError(source + ": " + e.what());
  }
}

StatusOr<Scenario> ParseScenario(const std::string& yaml_text, const std::string& source) {
  ScenarioParseOptions options;
  const fs::path parent = fs::path(source).parent_path();
  options.base_dir = parent.empty() ? "." : parent.string();
  return ParseScenario(yaml_text, source, options);
}

StatusOr<Scenario> LoadScenario(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return NotFoundError(path + ": cannot open the scenario file");
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) return IoError(path + ": read failed");
  return ParseScenario(text.str(), path);
}

StatusOr<Scenario> DefaultScenario() {
  return ParseScenario(DefaultScenarioYaml(), "default.yaml", ScenarioParseOptions{});
}

std::string ScenarioTextHash(std::string_view text) {
  uint64_t h = 0xcbf29ce484222325ull;  // FNV-1a 64 offset basis
  for (unsigned char c : text) {
    h ^= c;
    h *= 0x100000001b3ull;  // FNV 64 prime
  }
  char buf[17];
  std::snprintf(buf, sizeof(buf), "%016llx", static_cast<unsigned long long>(h));
  return buf;
}

}  // namespace posecast
