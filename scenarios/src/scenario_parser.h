// The scenario parser, private to the scenarios module. Its pieces live in three files:
// scenario.cpp (the top level, bodies, clips, noise, occluders, outputs), scenario_sensors.cpp
// (sensors, poses and trajectories) and scenario_yaml.cpp (the checked reads of YAML nodes that
// all of them use).
#pragma once

#include <yaml-cpp/yaml.h>

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "posecast/core/status.h"
#include "posecast/scenarios/scenario.h"
#include "posecast/scenarios/trajectory.h"

namespace posecast::scenario_parsing {

/// What a node is, for messages: "a scalar", "a list", "a map", "nothing (null)".
const char* TypeName(const YAML::Node& n);

/// Reads one scenario text; every error names source:line:column and the key path.
class Parser {
 public:
  Parser(std::string source, ScenarioParseOptions options)
      : source_(std::move(source)), options_(std::move(options)) {}

  /// The whole scenario (scenario.cpp).
  StatusOr<Scenario> Parse(const std::string& text);

  // checked reads of YAML nodes (scenario_yaml.cpp): `key` is the key path that messages name,
  // and each error is placed at the node's line and column

  /// "<source>:<line>:<column>: '<key>' <what>" at node `at`.
  Status Error(const YAML::Node& at, const std::string& key, const std::string& what) const;
  /// Unknown and repeated keys of a map, in the order written.
  Status CheckKeys(const YAML::Node& map, const std::string& path,
                   const std::vector<std::string>& allowed) const;
  Status RequireMap(const YAML::Node& n, const std::string& key) const;
  /// A non-empty list; an optional one may be omitted instead.
  Status RequireList(const YAML::Node& n, const std::string& key, bool optional = false) const;
  /// The value of a required key, or an error at the map.
  StatusOr<YAML::Node> Required(const YAML::Node& map, const std::string& path,
                                const std::string& key) const;
  /// "path.key", or "key" at the top level.
  static std::string Join(const std::string& path, const std::string& key);
  StatusOr<std::string> String(const YAML::Node& n, const std::string& key) const;
  /// A name of letters, digits, '_', '-' and '.'.
  StatusOr<std::string> Identifier(const YAML::Node& n, const std::string& key) const;
  /// A finite number.
  StatusOr<double> Number(const YAML::Node& n, const std::string& key) const;
  /// A number in [lo, hi] (open ends when the flags say so; hi may be infinite).
  StatusOr<double> NumberIn(const YAML::Node& n, const std::string& key, double lo, double hi,
                            bool lo_open, bool hi_open, const std::string& unit) const;
  StatusOr<uint64_t> Unsigned(const YAML::Node& n, const std::string& key) const;
  StatusOr<int64_t> Integer(const YAML::Node& n, const std::string& key, int64_t lo,
                            int64_t hi) const;
  /// true / false in YAML's three spellings each; nullopt for anything else.
  static std::optional<bool> BoolText(const std::string& s);
  StatusOr<bool> Bool(const YAML::Node& n, const std::string& key) const;
  /// A list of `size` (2 or 3) numbers; the rest of the vector is zero.
  StatusOr<Eigen::Vector3d> Vector(const YAML::Node& n, const std::string& key, int size) const;
  /// Any scalar, as text with its line and column.
  StatusOr<ScenarioValue> Scalar(const YAML::Node& n, const std::string& key) const;
  /// A file path resolved against the scenario's folder, then the shipped data folder.
  StatusOr<std::string> Path(const YAML::Node& n, const std::string& key) const;

 private:
  // the sections (scenario.cpp) and the sensors (scenario_sensors.cpp)
  Status ParseBodies(const YAML::Node& n, Scenario* s) const;
  Status ParseClips(const YAML::Node& n, Scenario* s) const;
  Status ParseSensors(const YAML::Node& n, Scenario* s) const;
  StatusOr<SensorTrajectory> ParseTrajectory(const YAML::Node& n, const std::string& path) const;
  StatusOr<SensorTrajectory> ParsePose(const YAML::Node& n, const std::string& path,
                                       bool check_keys = true) const;
  Status ParseNoise(const YAML::Node& n, Scenario* s) const;
  Status ParseOccluders(const YAML::Node& n, Scenario* s) const;
  /// An occluder's `motion` map at key path `path` (velocity or waypoints).
  StatusOr<OccluderMotion> ParseOccluderMotion(const YAML::Node& n, const std::string& path) const;
  Status ParseRandomOccluders(const YAML::Node& n, Scenario* s) const;
  /// The occlusion block (scenario_occlusion.cpp).
  Status ParseOcclusion(const YAML::Node& n, Scenario* s) const;
  Status ParseOutputs(const YAML::Node& n, Scenario* s) const;

  std::string source_;
  ScenarioParseOptions options_;
};

}  // namespace posecast::scenario_parsing
