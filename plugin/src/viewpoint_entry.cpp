// ABI 1.4's entry points: load_viewmodel() and suggest_viewpoint(), one step of the
// moving-sensor loop's discrete-best and continuous-best policies (viewpoint_loop.cpp's
// RunViewpointLoop) made from the public viewpoint API.
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <deque>
#include <string>
#include <utility>
#include <vector>

#include "instance.h"
#include "posecast/viewpoint/motion.h"
#include "posecast/viewpoint/view_model.h"
#include "posecast/viewpoint/viewpoint_loop.h"
#include "posecast/viewpoint/viewpoints.h"

namespace posecast::plugin {
namespace {

static_assert(POSECAST_PREDICT_NONE == static_cast<uint32_t>(PredictorKind::kNone) &&
                  POSECAST_PREDICT_CONSTANT_VELOCITY ==
                      static_cast<uint32_t>(PredictorKind::kConstantVelocity) &&
                  POSECAST_PREDICT_MOTION_MATCHING ==
                      static_cast<uint32_t>(PredictorKind::kMotionMatching),
              "the ABI's predictor values are PredictorKind's");

using History = std::deque<std::pair<double, Pose15>>;

std::string Number(double v) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%g", v);
  return buffer;
}

// records (t, estimate): a repeated estimate is not recorded again (a host repeating its last
// good estimate on a failed frame, whose frame the loop does not observe), a call at the last
// time replaces that record, and a time before it starts the history anew
void Observe(History* history, double t, const Pose15& estimate) {
  if (!history->empty() && t < history->back().first) history->clear();
  if (!history->empty() && history->back().second == estimate) return;
  if (!history->empty() && history->back().first == t) {
    history->back().second = estimate;
    return;
  }
  history->emplace_back(t, estimate);
  if (history->size() > kVelocityHistory) history->pop_front();
}

// one limit: 0 = the default, else positive and finite
Failure ReadLimit(const char* name, double value, double fallback, const char* unit, double* out) {
  if (value == 0) {
    *out = fallback;
    return {};
  }
  if (!std::isfinite(value) || value < 0)
    return Failure::Invalid(std::string("constraints->") + name +
                            " must be finite and >= 0 (0 = the default " + Number(fallback) + " " +
                            unit + "), got " + Number(value));
  *out = value;
  return {};
}

Failure ReadLimits(const posecast_viewpoint_constraints& c, RobotLimits* out, double* travel_cost) {
  const RobotLimits d;
  RobotLimits l;
  const struct {
    const char* name;
    double value, fallback;
    const char* unit;
    double* to;
  } fields[] = {
      {"max_speed_mps", c.max_speed_mps, d.max_speed_mps, "m/s", &l.max_speed_mps},
      {"max_turn_dps", c.max_turn_dps, d.max_turn_dps, "degrees/s", &l.max_turn_dps},
      {"min_distance_m", c.min_distance_m, d.min_distance_m, "m", &l.min_distance_m},
      {"min_height_m", c.min_height_m, d.min_height_m, "m", &l.min_height_m},
      {"max_height_m", c.max_height_m, d.max_height_m, "m", &l.max_height_m},
      {"clearance_m", c.clearance_m, d.clearance_m, "m", &l.clearance_m},
      {"travel_cost", c.travel_cost, LoopOptions{}.travel_cost, "m per m", travel_cost},
  };
  for (const auto& f : fields) {
    Failure bad = ReadLimit(f.name, f.value, f.fallback, f.unit, f.to);
    if (bad.code != POSECAST_OK) return bad;
  }
  if (l.min_height_m > l.max_height_m)
    return Failure::Invalid("constraints: the height band [" + Number(l.min_height_m) + ", " +
                            Number(l.max_height_m) +
                            "] m is empty (min_height_m > max_height_m, 0 = 0.3 and 2.0 m)");
  const Status s = l.Validate();
  if (!s.ok()) return Failure::Of(s.WithContext("constraints"));
  *out = l;
  return {};
}

Failure ReadObstacles(const posecast_instance& instance, const posecast_viewpoint_constraints& c,
                      std::vector<Obstacle>* out) {
  if (c.scenario_obstacles > 1)
    return Failure::Invalid("constraints->scenario_obstacles must be 0 or 1, got " +
                            std::to_string(c.scenario_obstacles));
  if (c.obstacle_count > 0 && c.obstacles_xy == nullptr)
    return Failure::Invalid("constraints->obstacles_xy is NULL, obstacle_count is " +
                            std::to_string(c.obstacle_count));
  std::vector<Obstacle> obstacles;
  if (c.scenario_obstacles == 1)
    obstacles = ObstaclesOf(instance.simulation->occluders(instance.sequence));
  for (uint32_t i = 0; i < c.obstacle_count; ++i) {
    const double* b = c.obstacles_xy + 4 * static_cast<size_t>(i);
    const std::string which = "constraints->obstacles_xy box " + std::to_string(i);
    for (int k = 0; k < 4; ++k)
      if (!std::isfinite(b[k])) return Failure::Invalid(which + " has a non-finite value");
    if (b[0] > b[2] || b[1] > b[3])
      return Failure::Invalid(which + " is not (x_lo, y_lo, x_hi, y_hi) with lo <= hi: (" +
                              Number(b[0]) + ", " + Number(b[1]) + ", " + Number(b[2]) + ", " +
                              Number(b[3]) + ")");
    Obstacle o;
    o.lo = Eigen::Vector2d(b[0], b[1]);
    o.hi = Eigen::Vector2d(b[2], b[3]);
    obstacles.push_back(o);
  }
  *out = std::move(obstacles);
  return {};
}

// the robot's state of a camera pose: its centre, and the yaw and pitch of its optical axis
SensorState StateOf(const CameraPose& pose) {
  const Eigen::Vector3d z = pose.R.row(2).transpose();
  SensorState s;
  s.position = pose.centre;
  s.yaw_rad = std::atan2(z.y(), z.x());
  s.pitch_rad = std::atan2(z.z(), std::hypot(z.x(), z.y()));
  return s;
}

Failure CheckArguments(const posecast_instance& instance, const double* estimate,
                       const posecast_viewpoint_constraints* c, const posecast_pose* pose_out) {
  if (!instance.view_model)
    return Failure::Invalid(
        "no viewpoint model is loaded; call load_viewmodel() with a file of `posecast viewpoint "
        "train` first");
  if (estimate == nullptr) return Failure::Invalid("'estimate_world_m' is NULL");
  if (c == nullptr) return Failure::Invalid("'constraints' is NULL");
  if (pose_out == nullptr) return Failure::Invalid("'pose_out' is NULL");
  if (!SizeOk(c)) return Failure::Invalid(SizeMessage("posecast_viewpoint_constraints", c));
  if (!SizeOk(&c->current))
    return Failure::Invalid("constraints->current: " + SizeMessage("posecast_pose", &c->current));
  if (!SizeOk(pose_out))
    return Failure::Invalid("pose_out: " + SizeMessage("posecast_pose", pose_out));
  static const char* const kNames[POSECAST_JOINT_COUNT] = POSECAST_JOINT_NAMES;
  for (int i = 0; i < 3 * POSECAST_JOINT_COUNT; ++i)
    if (!std::isfinite(estimate[i]))
      return Failure::Invalid("estimate_world_m[" + std::to_string(i) + "] (joint '" +
                              kNames[i / 3] + "', " + "xyz"[i % 3] + ") is not finite");
  if (auto why = CheckRotation(c->current))
    return Failure::Invalid("constraints->current: " + *why);
  if (!std::isfinite(c->dt_s) || c->dt_s <= 0)
    return Failure::Invalid("constraints->dt_s must be finite and > 0 s, got " + Number(c->dt_s));
  if (c->mode > POSECAST_VIEWPOINT_DISCRETE)
    return Failure::Invalid("constraints->mode must be 0 (continuous) or 1 (discrete), got " +
                            std::to_string(c->mode));
  if (c->predictor > POSECAST_PREDICT_MOTION_MATCHING)
    return Failure::Invalid(
        "constraints->predictor must be 0 (none), 1 (constant velocity) or 2 (motion "
        "matching), got " +
        std::to_string(c->predictor));
  return {};
}

}  // namespace

posecast_status LoadViewModelEntry(posecast_instance* instance, const char* path) {
  return Guard(instance, "load_viewmodel", [&]() -> Failure {
    ClearModels(instance);
    if (path == nullptr) return Failure::Invalid("'path' is NULL");
    if (*path == '\0') return Failure::Invalid("'path' is empty, expected a viewpoint model file");
    StatusOr<ViewModel> view = LoadViewModel(path);
    if (!view.ok()) return Failure::Of(view.status());
    StatusOr<PoseModel> model = view->LoadPoseModel();
    if (!model.ok()) return Failure::Of(model.status().WithContext(path));
    Failure f = InstallModel(instance, std::move(*model), path);
    if (f.code != POSECAST_OK) {
      ClearModels(instance);
      return f;
    }
    instance->view_model = std::make_unique<ViewModel>(std::move(*view));
    instance->view_model_path = path;
    return {};
  });
}

posecast_status SuggestViewpoint(posecast_instance* instance, const double* estimate_world_m,
                                 const posecast_viewpoint_constraints* constraints,
                                 posecast_pose* pose_out) {
  return Guard(instance, "suggest_viewpoint", [&]() -> Failure {
    Failure bad = CheckArguments(*instance, estimate_world_m, constraints, pose_out);
    if (bad.code != POSECAST_OK) return bad;
    const posecast_viewpoint_constraints& c = *constraints;
    RobotLimits limits;
    double travel_cost = 0;
    bad = ReadLimits(c, &limits, &travel_cost);
    if (bad.code != POSECAST_OK) return bad;
    std::vector<Obstacle> obstacles;
    bad = ReadObstacles(*instance, c, &obstacles);
    if (bad.code != POSECAST_OK) return bad;

    Pose15 known;
    for (int j = 0; j < kJointCount; ++j)
      known[j] = Eigen::Vector3d(estimate_world_m[3 * j], estimate_world_m[3 * j + 1],
                                 estimate_world_m[3 * j + 2]);
    History history = instance->history;
    Observe(&history, instance->time_s, known);
    const ViewModel& model = *instance->view_model;

    // forecast, select, move: RunViewpointLoop's discrete-best and continuous-best step
    Pose15 predicted = known;
    if (c.predictor == POSECAST_PREDICT_CONSTANT_VELOCITY)
      predicted = PredictConstantVelocity(history, known, model.horizon_s);
    else if (c.predictor == POSECAST_PREDICT_MOTION_MATCHING)
      predicted = model.PredictByMatching(known);
    const PersonFrame next = PersonFrameOf(predicted);
    const PersonFrame here = PersonFrameOf(known);
    const SensorState state = StateOf(FromAbiPose(c.current));
    const Eigen::Vector3d target =
        BestViewpointTarget(model, predicted, c.mode != POSECAST_VIEWPOINT_DISCRETE, state.position,
                            limits, obstacles, travel_cost);
    const SensorState moved =
        StepSensor(state, target, next.aim_point(), here.origin, c.dt_s, limits, obstacles);
    const CameraPose pose = moved.pose();
    if (!pose.R.allFinite() || !pose.centre.allFinite())
      return Failure::Invalid("the step is not finite: the estimate or the pose is too large");
    instance->history = std::move(history);
    ToAbiPose(pose, pose_out);
    return {};
  });
}

}  // namespace posecast::plugin
