#include "posecast/scenarios/scenario.h"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <set>
#include <sstream>

#include "posecast/core/file_read.h"
#include "posecast/core/message_text.h"
#include "posecast/scenarios/occluders.h"
#include "scenario_parser.h"

namespace posecast {

const char* OccluderKindName(OccluderKind kind) {
  switch (kind) {
    case OccluderKind::kBox: return "box";
    case OccluderKind::kCylinder: return "cylinder";
    case OccluderKind::kWall: return "wall";
    case OccluderKind::kDoorframe: return "doorframe";
    case OccluderKind::kFurniture: return "furniture";
    case OccluderKind::kPerson: return "person";
  }
  return "unknown";
}

namespace scenario_parsing {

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
                 "noise", "occluders", "random_occluders", "occlusion", "outputs"}));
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
  if (root["occlusion"]) POSECAST_RETURN_IF_ERROR(ParseOcclusion(root["occlusion"], &s));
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
          CheckKeys(n, path, {"type", "name", "position", "size_m", "yaw_deg", "motion"}));
    } else if (type == "plane") {
      o.type = OccluderType::kPlane;
      POSECAST_RETURN_IF_ERROR(
          CheckKeys(n, path, {"type", "name", "position", "size_m", "normal", "motion"}));
    } else if (type == "mesh") {
      o.type = OccluderType::kMesh;
      POSECAST_RETURN_IF_ERROR(
          CheckKeys(n, path, {"type", "name", "position", "yaw_deg", "file", "scale", "motion"}));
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
    if (n["motion"]) {
      POSECAST_ASSIGN_OR_RETURN(o.motion, ParseOccluderMotion(n["motion"], path + ".motion"));
    }
    // a path of waypoints gives the position (and the yaw, when it has one) at t = 0
    const bool waypoints = o.motion.kind == OccluderMotion::Kind::kWaypoints;
    if (waypoints && n["position"]) {
      return Error(n["position"], path + ".position",
                   "must be omitted when 'motion.waypoints' gives the positions (the path at "
                   "t = 0 places the occluder)");
    }
    if (waypoints && o.motion.waypoint_yaw && n["yaw_deg"]) {
      return Error(n["yaw_deg"], path + ".yaw_deg",
                   "must be omitted when the waypoints of 'motion.waypoints' give yaw_deg");
    }
    if (waypoints) OccluderWaypointPoseAt(o.motion, 0, &o.position, &o.yaw_deg);
    if (n["yaw_deg"]) {
      POSECAST_ASSIGN_OR_RETURN(o.yaw_deg, Number(n["yaw_deg"], path + ".yaw_deg"));
    }
    if (o.type == OccluderType::kMesh) {
      POSECAST_ASSIGN_OR_RETURN(YAML::Node file, Required(n, path, "file"));
      POSECAST_ASSIGN_OR_RETURN(o.file, Path(file, path + ".file"));
      if (n["position"] && !waypoints) {
        POSECAST_ASSIGN_OR_RETURN(o.position, Vector(n["position"], path + ".position", 3));
      }
      if (n["scale"]) {
        POSECAST_ASSIGN_OR_RETURN(o.scale,
                                  NumberIn(n["scale"], path + ".scale", 0, inf, true, true, ""));
      }
    } else {
      if (!waypoints) {
        POSECAST_ASSIGN_OR_RETURN(YAML::Node pos, Required(n, path, "position"));
        POSECAST_ASSIGN_OR_RETURN(o.position, Vector(pos, path + ".position", 3));
      }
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
    if (n["normal"]) {
      POSECAST_ASSIGN_OR_RETURN(o.normal, Vector(n["normal"], path + ".normal", 3));
      if (o.normal.norm() < 1e-9) return Error(n["normal"], path + ".normal", "must be non-zero");
      o.normal.normalize();
    }
    if (o.type == OccluderType::kPlane && waypoints) {
      // the normal is written for yaw 0: turn it to the path's yaw at t = 0
      o.normal = Eigen::AngleAxisd(o.yaw_deg * M_PI / 180, Eigen::Vector3d::UnitZ()) * o.normal;
      o.yaw_deg = 0;
    }
    s->occluders.push_back(std::move(o));
  }
  return Status::Ok();
}

StatusOr<OccluderMotion> Parser::ParseOccluderMotion(const YAML::Node& n,
                                                     const std::string& path) const {
  POSECAST_RETURN_IF_ERROR(RequireMap(n, path));
  POSECAST_RETURN_IF_ERROR(CheckKeys(n, path, {"velocity_m_s", "waypoints"}));
  if (n["velocity_m_s"].IsDefined() == n["waypoints"].IsDefined()) {
    return Error(n, path, "needs exactly one of 'velocity_m_s' and 'waypoints'");
  }
  OccluderMotion m;
  m.line = n.Mark().line + 1;
  if (n["velocity_m_s"]) {
    m.kind = OccluderMotion::Kind::kVelocity;
    POSECAST_ASSIGN_OR_RETURN(m.velocity_m_s, Vector(n["velocity_m_s"], path + ".velocity_m_s", 3));
    return m;
  }
  m.kind = OccluderMotion::Kind::kWaypoints;
  const YAML::Node list = n["waypoints"];
  POSECAST_RETURN_IF_ERROR(RequireList(list, path + ".waypoints"));
  for (size_t i = 0; i < list.size(); ++i) {
    const YAML::Node w = list[i];
    const std::string wp = path + ".waypoints[" + std::to_string(i) + "]";
    POSECAST_RETURN_IF_ERROR(RequireMap(w, wp));
    POSECAST_RETURN_IF_ERROR(CheckKeys(w, wp, {"time_s", "position", "yaw_deg"}));
    OccluderWaypoint p;
    POSECAST_ASSIGN_OR_RETURN(YAML::Node time, Required(w, wp, "time_s"));
    POSECAST_ASSIGN_OR_RETURN(p.time_s, Number(time, wp + ".time_s"));
    if (i > 0 && !(p.time_s > m.waypoints.back().time_s)) {
      return Error(time, wp + ".time_s",
                   "must be greater than the previous waypoint's time_s (" +
                       list[i - 1]["time_s"].Scalar() + "), got " + time.Scalar());
    }
    POSECAST_ASSIGN_OR_RETURN(YAML::Node pos, Required(w, wp, "position"));
    POSECAST_ASSIGN_OR_RETURN(p.position, Vector(pos, wp + ".position", 3));
    // yaw on every waypoint or on none, so that no waypoint's yaw has to be guessed
    if (i == 0) m.waypoint_yaw = w["yaw_deg"].IsDefined();
    if (w["yaw_deg"].IsDefined() != m.waypoint_yaw) {
      return Error(
          w, wp,
          std::string(m.waypoint_yaw ? "needs 'yaw_deg' as waypoints[0] has one"
                                     : "must not give 'yaw_deg' as waypoints[0] has none") +
              " (give it on every waypoint or on none)");
    }
    if (m.waypoint_yaw) {
      POSECAST_ASSIGN_OR_RETURN(p.yaw_deg, Number(w["yaw_deg"], wp + ".yaw_deg"));
    }
    m.waypoints.push_back(p);
  }
  return m;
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
      {"depth_png", &o.depth_png},   {"labels_png", &o.labels_png},
      {"joints_csv", &o.joints_csv}, {"camera_json", &o.camera_json},
      {"meta_json", &o.meta_json},   {"cloud_pcd", &o.cloud_pcd},
      {"itop_h5", &o.itop_h5},       {"itop_resample", &o.itop_resample},
      {"previews", &o.previews}};
  std::vector<std::string> allowed;
  for (const auto& f : fields) allowed.push_back(f.first);
  allowed.push_back("occlusion_png");
  POSECAST_RETURN_IF_ERROR(CheckKeys(n, "outputs", allowed));
  if (n["occlusion_png"]) {
    POSECAST_ASSIGN_OR_RETURN(o.occlusion_png, Bool(n["occlusion_png"], "outputs.occlusion_png"));
  }
  for (const auto& f : fields) {
    if (n[f.first]) {
      POSECAST_ASSIGN_OR_RETURN(*f.second, Bool(n[f.first], "outputs." + f.first));
    }
  }
  return Status::Ok();
}

}  // namespace scenario_parsing

namespace fs = std::filesystem;

StatusOr<Scenario> ParseScenario(const std::string& yaml_text, const std::string& source,
                                 const ScenarioParseOptions& options) {
  try {
    scenario_parsing::Parser parser(source, options);
    StatusOr<Scenario> scenario = parser.Parse(yaml_text);
    // values the messages quote are the file's text: no control character reaches a terminal
    if (!scenario.ok())
      return Status(scenario.status().code(),
                    EscapeForMessage(scenario.status().message(), size_t{1} << 16));
    return scenario;
  } catch (const YAML::Exception& e) {
    std::ostringstream os;
    os << source << ":" << e.mark.line + 1 << ":" << e.mark.column + 1 << ": " << e.msg;
    return InvalidArgumentError(EscapeForMessage(os.str(), size_t{1} << 16));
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
  // a scenario is a page of YAML; 64 MiB is far above any real one (a folder, a device or a
  // FIFO is refused by name)
  constexpr uint64_t kMaxScenarioBytes = uint64_t{64} << 20;
  POSECAST_ASSIGN_OR_RETURN(const std::string text,
                            ReadInputFile(path, kMaxScenarioBytes, "scenario"));
  return ParseScenario(text, path);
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
