// A scenario: which bodies perform which motion-capture clips, seen by which sensors, with
// which noise, occluders and outputs. Scenarios are YAML files; ParseScenario() checks every
// key and reports the first problem as "<file>:<line>:<column>: '<key>' <what was expected>"
// (1-based line and column).
//
// Schema, version 1. Units are in the key names (_m metres, _s seconds, _deg degrees). World
// frame: right-handed, Z up, metres, floor at z = 0 (posecast/core/camera.h).
//
//   key                         type            default     meaning
//   schema_version              int             required    must be 1
//   name                        string          required    [A-Za-z0-9_.-]+, names the dataset
//   seed                        uint64          0           the run's one random seed
//   fps                         number          preset      frames per second, (0, 1000];
//                                                           absent = the sensor preset's rate
//   frames                      int             all         cap on frames per sequence, >= 1
//   bodies                      list            required    non-empty
//     - name                    string          required    unique
//       file                    path            required    .glb/.gltf/.fbx rigged mesh
//   clips                       list            required    non-empty
//     - file                    path            required    .bvh motion capture
//       action                  string          required    action label, e.g. walk
//       body                    string          all bodies  a body's name
//       start_s                 number          0           first second used, >= 0
//       end_s                   number          clip end    last second used, > start_s
//   sensors                     list            required    non-empty
//     - name                    string          required    unique
//       preset                  string          required    sensor preset, e.g. sr4000
//       overrides               map             none        preset key -> scalar, passed
//                                                           through to the renderer
//       pose                    map             (one of pose / trajectory is required)
//         position              [x, y, z]       required    camera centre, m
//         look_at               [x, y, z]       required    point on the optical axis, m
//       trajectory              map
//         type                  string          required    fixed | waypoints | orbit
//         (fixed)      position, look_at        as pose
//         (waypoints)  waypoints: list of {time_s, position, look_at | orientation
//                      [w, x, y, z] (camera-to-world quaternion)}, times increasing; linear
//                      centre, slerp orientation, clamped outside [first, last]
//         (orbit)      centre [x, y, z] required (looked at), radius_m > 0 required,
//                      height_m (camera z, default centre z), speed_deg_s (default 0),
//                      start_deg (default -90: on the -Y side), direction ccw | cw (ccw)
//       follow                  bool            false       pose/trajectory relative to the
//                                                           ground point under the person's
//                                                           hips (moves with the person)
//   noise                       map             all on      ToF effects:
//     enabled                   bool            true        master switch
//     axial | mixed_pixels | dropouts | phase_wrapping | range_limits | quantisation |
//     wiggling | motion_blur | outliers:  bool, number, or a map of name -> bool/number
//                                                           (kept as "effect.name")
//   occluders                   list            none        non-empty when present
//     - type                    string          required    box | plane | mesh
//       name                    string          "" (unique when given)
//       position                [x, y, z]       required    centre (box, plane); origin (mesh)
//       size_m   box: [x, y, z] > 0 required; plane: [width, height] > 0 required
//       normal   plane: [x, y, z] non-zero, default [0, -1, 0]
//       yaw_deg  box, mesh: rotation about world Z, default 0
//       file     mesh: path required;  scale  mesh: > 0, default 1
//       motion                  map             static      exactly one of:
//         velocity_m_s          [x, y, z]                   m/s, from position at t = 0
//         waypoints             list of {time_s, position, yaw_deg (optional: all or none)},
//                               times increasing; linear, clamped outside [first, last]; the
//                               occluder's own position (and yaw_deg, when the waypoints give
//                               it) must then be omitted: the path at t = 0 gives them. A
//                               plane's normal is its normal at yaw 0
//   random_occluders            map             none        boxes placed per sequence
//     count                     int             required    [1, 100]
//     target_fraction           number          0.3         body pixels to hide, (0, 1]
//     seed_offset               uint64          0           added to seed for their RNG
//     size_range_m              [min, max]      [0.2, 0.6]  box edge, 0 < min <= max
//   occlusion                   map             none        controlled occlusion, per frame
//                                                           (scenarios/README.md, occlusion.h)
//     target                    number | [lo, hi] | map  required  occluded fraction of the
//                               body's pixels, [0, 0.95]; [lo, hi] is uniform; a map
//                               {distribution: uniform|normal, low, high | mean, std}
//     per                       frame | sequence  frame     when the target and the
//                                                           occluder's shape are drawn
//     parts                     list of names   whole body  Fig. 3.10 parts or groups
//                                                           (OcclusionPartGroups()) to hide
//     kinds                     list of names   [box]       box cylinder wall doorframe
//                                                           furniture person
//     tolerance                 number          0.02        |measured - target| the placement
//                                                           aims within, (0, 0.5]
//     distance_range            [lo, hi]        [0.35, 0.75] where on the line of sight the
//                                                           occluder stands (share of the way)
//     furniture                 list of paths   shipped props  .glb/.gltf/.obj meshes (metres)
//     person                    map             first body  {body: name, clip: path.bvh}
//     seed_offset               uint64          0           added to seed for the placement
//   outputs                     map
//     depth_png labels_png joints_csv camera_json meta_json itop_h5: bool, default true
//     occlusion_png: bool, default true when the scenario has occluders or occlusion
//     cloud_pcd previews: bool, default false
//     itop_resample: bool, default false: the ITOP pair's frames reprojected (nearest
//       neighbour) into ITOP's camera, 320 x 240, f = 285.71 (datasets/itop_camera.h)
//
// Paths: absolute, or relative to the scenario file's folder, then to each folder of the data
// search path, the user's before the shipped data (posecast/core/data_paths.h); the file must
// exist. Unknown keys, duplicate keys
// and names, wrong types, out-of-range values, missing required keys and empty lists are
// errors.
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "posecast/core/status.h"
#include "posecast/renderer/sensor_preset.h"
#include "posecast/scenarios/trajectory.h"

namespace posecast {

/// A scalar as written in the scenario, with where it was written (1-based).
struct ScenarioValue {
  std::string value;  ///< the scalar's text, e.g. "0.02", "true", "sr4000"
  int line = 0;
  int column = 0;
  /// Who set the value when it is not in the scenario text, as messages name it (e.g. "config
  /// key 'sensor.width'"); empty = the scenario, at line and column.
  std::string origin;
};

/// A rigged body mesh.
struct ScenarioBody {
  std::string name;
  std::string file;  ///< resolved path of the mesh
  int line = 0;
};

/// One motion-capture clip with its action label.
struct ScenarioClip {
  std::string file;             ///< resolved path of the .bvh
  std::string action;           ///< label, e.g. "walk"
  std::string body;             ///< a ScenarioBody name, or empty for every body
  double start_s = 0;           ///< first second of the clip used
  std::optional<double> end_s;  ///< last second used; absent = the clip's end
  int line = 0;
};

/// One sensor: a preset, its overrides, and where it is over time.
struct ScenarioSensor {
  std::string name;
  std::string preset;  ///< e.g. "sr4000"
  /// preset key (a SensorPresetKeys() name) -> value; checked by ResolveSensorPreset
  std::map<std::string, ScenarioValue> overrides;
  SensorTrajectory trajectory;
  /// When true, the pose or trajectory is relative to the person: it moves with the ground
  /// point under the person's hip joints (a robot that keeps its station around the person).
  bool follow = false;
  int line = 0;
};

/// The ToF noise switches, as written. ResolveSensorPreset turns each effect into the preset keys
/// it sets; ScenarioMotionBlurSubframes reads motion_blur.
struct ScenarioNoise {
  bool enabled = true;  ///< master switch
  /// effect (or "effect.parameter") -> value; an absent effect keeps the preset's default.
  std::map<std::string, ScenarioValue> effects;
};

/// The ToF effects a noise map may name (besides "enabled"). Each but motion_blur is a preset
/// switch: true / false sets it ("dropouts" sets noise.dropout), a number turns it on and sets
/// its strength (axial: noise.anchor_sigma_m of a shot-noise preset, else noise.sigma_ref_m,
/// mixed_pixels: noise.subsamples, dropouts: noise.dropout_amplitude, quantisation: depth_step_m,
/// wiggling: noise.wiggling_amplitude_m, outliers: noise.outlier_probability), and
/// "effect.parameter" sets the preset key noise.parameter, or parameter when there is no such noise
/// key.
const std::vector<std::string>& ScenarioNoiseEffects();

enum class OccluderType { kBox, kPlane, kMesh };

/// One waypoint of a moving occluder's path.
struct OccluderWaypoint {
  double time_s = 0;                                   ///< seconds from the sequence's start
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  ///< the occluder's `position`, world m
  double yaw_deg = 0;  ///< its yaw about world Z (0 when the waypoints give none)
};

/// How a scenario occluder moves; OccluderMotionAt (occluders.h) evaluates it.
struct OccluderMotion {
  enum class Kind { kStatic, kVelocity, kWaypoints };
  Kind kind = Kind::kStatic;
  /// kVelocity: world metres per second, from `position` at t = 0.
  Eigen::Vector3d velocity_m_s = Eigen::Vector3d::Zero();
  /// kWaypoints: at least one, times strictly increasing; linear between them, clamped outside.
  std::vector<OccluderWaypoint> waypoints;
  bool waypoint_yaw = false;  ///< the waypoints give yaw_deg (every one of them does)
  int line = 0;
};

/// An occluder of the scenario: static, or moving (motion). Which fields apply depends on type
/// (see the schema above); they describe its pose at t = 0.
struct ScenarioOccluder {
  OccluderType type = OccluderType::kBox;
  std::string name;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  ///< world metres
  Eigen::Vector3d size_m = Eigen::Vector3d::Zero();    ///< box x, y, z; plane width, height, 0
  Eigen::Vector3d normal = Eigen::Vector3d(0, -1, 0);  ///< plane, unit length
  double yaw_deg = 0;                                  ///< box, mesh
  std::string file;                                    ///< mesh, resolved path
  double scale = 1;                                    ///< mesh
  OccluderMotion motion;                               ///< static by default
  int line = 0;

  /// True when the occluder has a velocity or waypoints.
  bool moving() const { return motion.kind != OccluderMotion::Kind::kStatic; }
};

/// Randomly placed box occluders between each sensor and the body.
struct ScenarioRandomOccluders {
  int count = 0;
  double target_fraction = 0.3;  ///< fraction of the body's pixels to hide
  uint64_t seed_offset = 0;
  double size_min_m = 0.2, size_max_m = 0.6;
  int line = 0;
};

/// How a target occluded fraction is chosen.
struct OcclusionTarget {
  enum class Kind { kFixed, kUniform, kNormal };
  Kind kind = Kind::kFixed;
  double value = 0;             ///< kFixed
  double low = 0, high = 0;     ///< kUniform: [low, high]; kNormal: the truncation bounds
  double mean = 0, stddev = 0;  ///< kNormal
};

/// What occludes in a controlled placement.
enum class OccluderKind { kBox, kCylinder, kWall, kDoorframe, kFurniture, kPerson };
/// "box", "cylinder", "wall", "doorframe", "furniture", "person".
const char* OccluderKindName(OccluderKind kind);

/// Controlled occlusion: occluders placed between each frame's sensor and person so that the
/// measured occluded fraction hits a target (scenarios/occlusion.h).
struct ScenarioOcclusion {
  OcclusionTarget target;
  bool per_frame = true;  ///< false: the target and the occluder's shape are drawn per sequence
  /// BodyPart values the occluder aims at (groups expanded, sorted, unique); empty = the body
  std::vector<uint8_t> parts;
  std::vector<std::string> part_names;  ///< as written, for meta.json
  std::vector<OccluderKind> kinds = {OccluderKind::kBox};
  double tolerance = 0.02;
  double distance_min = 0.35, distance_max = 0.75;
  std::vector<std::string> furniture;  ///< resolved paths; empty = the shipped props
  std::string person_body;             ///< a body's name; empty = the first body
  std::string person_clip;  ///< resolved .bvh; empty = the scenario's clip after the sequence's own
  uint64_t seed_offset = 0;
  int line = 0;
};

/// Which files a run writes.
struct ScenarioOutputs {
  bool depth_png = true;
  bool labels_png = true;
  bool joints_csv = true;
  bool camera_json = true;
  bool meta_json = true;
  bool cloud_pcd = false;
  bool itop_h5 = true;
  /// the ITOP pair's frames resampled into ITOP's camera (320 x 240, f = 285.71)
  bool itop_resample = false;
  bool previews = false;
  /// occlusion/NNNNNN.png masks; absent = on when the scenario has occluders or occlusion
  std::optional<bool> occlusion_png;
};

/// A parsed, checked scenario. Plain data.
struct Scenario {
  int schema_version = 1;
  std::string name;
  uint64_t seed = 0;
  std::optional<double> fps;      ///< absent = the sensor preset's rate
  std::optional<int64_t> frames;  ///< cap on frames per sequence
  std::vector<ScenarioBody> bodies;
  std::vector<ScenarioClip> clips;
  std::vector<ScenarioSensor> sensors;
  ScenarioNoise noise;
  std::vector<ScenarioOccluder> occluders;
  std::optional<ScenarioRandomOccluders> random_occluders;
  std::optional<ScenarioOcclusion> occlusion;
  ScenarioOutputs outputs;

  std::string source;     ///< the name used in messages (usually the file path)
  std::string text_hash;  ///< ScenarioTextHash of the YAML text
};

/// How ParseScenario resolves relative paths.
struct ScenarioParseOptions {
  /// Folder tried first for relative paths; empty = the shipped data folder only.
  std::string base_dir;
  /// When false, paths are resolved but not required to exist (for tooling and tests).
  bool check_files_exist = true;
};

/// Parses scenario YAML. `source` names the text in messages, and its folder (or "." when it
/// has none) is the base for relative paths.
StatusOr<Scenario> ParseScenario(const std::string& yaml_text, const std::string& source);
/// As above with explicit path options.
StatusOr<Scenario> ParseScenario(const std::string& yaml_text, const std::string& source,
                                 const ScenarioParseOptions& options);

/// Reads and parses a scenario file.
StatusOr<Scenario> LoadScenario(const std::string& path);

/// The scenario posecast ships (scenarios/default.yaml, embedded at build time).
const char* DefaultScenarioYaml();
/// DefaultScenarioYaml() parsed, with paths resolved against the shipped data folder.
StatusOr<Scenario> DefaultScenario();

/// The preset a sensor renders with: LoadSensorPreset, then the sensor's overrides (width and
/// height first, which scale the intrinsics, then the rest in key order), then the noise map's
/// effects (ScenarioNoiseEffects()) in key order, each value set and checked
/// by ApplySensorOverride. An override error names the scenario file, the override's line and
/// column, and its key (or the override's origin); a noise error names the file, line, column and
/// 'noise.<effect>'.
StatusOr<SensorPreset> ResolveSensorPreset(const Scenario& scenario, const ScenarioSensor& sensor);

/// Sub-frames per exposure that the noise map's motion_blur asks for: 1 without motion blur,
/// 3 for `true`, or the number given (`motion_blur: 5`, `motion_blur: {subframes: 5}`) in
/// [1, 16]. Errors name the file, line, column and key.
StatusOr<int> ScenarioMotionBlurSubframes(const Scenario& scenario);

/// Frames per second of a sequence: the scenario's `fps` when given, else the preset's rate.
double ScenarioFps(const Scenario& scenario, const SensorPreset& preset);

/// A stable 64-bit FNV-1a hash of a scenario's text, as 16 lowercase hex digits. Datasets
/// record it so that a resumed run can tell whether the scenario changed.
std::string ScenarioTextHash(std::string_view text);

}  // namespace posecast
