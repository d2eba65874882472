// The moving-sensor loop: render, estimate, predict, select, move.
#include "posecast/viewpoint/viewpoint_loop.h"

#include <algorithm>
#include <cmath>
#include <deque>

#include "posecast/core/rng.h"

namespace posecast {
namespace {

constexpr const char* kPolicyNames[kViewpointPolicyCount] = {
    "fixed-front",   "fixed-random",    "orbit", "random-walk",
    "discrete-best", "continuous-best", "oracle"};
constexpr const char* kPredictorNames[3] = {"none", "constant-velocity", "motion-matching"};

Eigen::Vector3d Direction(double yaw_rad) {
  return Eigen::Vector3d(std::cos(yaw_rad), std::sin(yaw_rad), 0);
}

// the last kVelocityHistory estimates the loop observed
class ConstantVelocity {
 public:
  void Observe(double t, const Pose15& p) {
    history_.emplace_back(t, p);
    if (history_.size() > kVelocityHistory) history_.pop_front();
  }
  Pose15 Predict(const Pose15& now, double horizon) const {
    return PredictConstantVelocity(history_, now, horizon);
  }

 private:
  std::deque<std::pair<double, Pose15>> history_;
};

}  // namespace

Pose15 PredictConstantVelocity(const std::deque<std::pair<double, Pose15>>& history,
                               const Pose15& now, double horizon) {
  if (history.size() < 2) return now;
  double tm = 0;
  for (const auto& h : history) tm += h.first;
  tm /= history.size();
  Pose15 out = now;
  for (int j = 0; j < kJointCount; ++j) {
    Eigen::Vector3d pm = Eigen::Vector3d::Zero();
    for (const auto& h : history) pm += h.second[j];
    pm /= static_cast<double>(history.size());
    Eigen::Vector3d num = Eigen::Vector3d::Zero();
    double den = 0;
    for (const auto& h : history) {
      num += (h.first - tm) * (h.second[j] - pm);
      den += (h.first - tm) * (h.first - tm);
    }
    if (den > 0) out[j] = now[j] + num / den * horizon;
  }
  return out;
}

const char* PolicyName(ViewpointPolicy p) { return kPolicyNames[static_cast<int>(p)]; }

StatusOr<ViewpointPolicy> ParsePolicy(const std::string& name) {
  std::string all;
  for (int i = 0; i < kViewpointPolicyCount; ++i) {
    if (name == kPolicyNames[i]) return static_cast<ViewpointPolicy>(i);
    all += (i ? ", " : "") + std::string(kPolicyNames[i]);
  }
  return InvalidArgumentError("unknown viewpoint policy '" + name + "' (expected one of " + all +
                              ")");
}

const char* PredictorName(PredictorKind k) { return kPredictorNames[static_cast<int>(k)]; }

StatusOr<PredictorKind> ParsePredictor(const std::string& name) {
  for (int i = 0; i < 3; ++i)
    if (name == kPredictorNames[i]) return static_cast<PredictorKind>(i);
  return InvalidArgumentError("unknown pose predictor '" + name +
                              "' (expected none, constant-velocity or motion-matching)");
}

StatusOr<TruthTable> ComputeTruthTable(ViewpointScorer& scorer, const ViewpointGrid& grid,
                                       int sequence, int every) {
  if (every < 1) return InvalidArgumentError("the oracle's interval must be >= 1 frame");
  const SequenceSpec& q = scorer.simulation().sequences().at(sequence);
  TruthTable t;
  t.every = every;
  for (int f = 0; f < q.frame_count; f += every) {
    POSECAST_ASSIGN_OR_RETURN(Eigen::VectorXf e,
                              scorer.CandidateErrors(sequence, f / q.fps, grid, f));
    t.errors.push_back(std::move(e));
  }
  return t;
}

Eigen::Vector3d BestViewpointTarget(const ViewModel& model, const Pose15& predicted,
                                    bool continuous, const Eigen::Vector3d& sensor,
                                    const RobotLimits& limits,
                                    const std::vector<Obstacle>& obstacles, double travel_cost) {
  const PersonFrame next = PersonFrameOf(predicted);
  auto allowed = [&](const Viewpoint& c) {
    return PositionAllowed(ViewpointPosition(next, c), next.origin, limits, obstacles);
  };
  auto travel = [&](const Viewpoint& c) {
    return travel_cost * (ViewpointPosition(next, c) - sensor).norm();
  };
  const Eigen::VectorXd descriptor = PoseDescriptor(predicted, next);
  if (continuous) {
    Viewpoint best;
    if (BestContinuous(model.grid, model.mapping, model.ContinuousErrors(descriptor), allowed,
                       &best, travel))
      return ViewpointPosition(next, best);
    return sensor;
  }
  const int c = BestCandidate(model.grid, model.DiscreteErrors(descriptor), allowed, travel);
  return c >= 0 ? ViewpointPosition(next, model.grid.candidate(c)) : sensor;
}

StatusOr<std::vector<LoopFrame>> RunViewpointLoop(ViewpointScorer& scorer, const ViewModel& model,
                                                  int sequence, ViewpointPolicy policy,
                                                  const LoopOptions& o, const TruthTable* truth) {
  POSECAST_RETURN_IF_ERROR(o.limits.Validate());
  if (!(o.travel_cost >= 0) || !std::isfinite(o.travel_cost))
    return InvalidArgumentError("viewpoint loop: the travel cost must be >= 0");
  if (!std::isfinite(o.start.azimuth_deg) || !(o.start.distance_m > 0) ||
      !std::isfinite(o.start.distance_m) || !std::isfinite(o.start.height_m))
    return InvalidArgumentError(
        "viewpoint loop: the start viewpoint must be finite with a "
        "positive distance");
  if (!std::isfinite(o.orbit_dps) || !std::isfinite(o.walk_dps) || o.walk_dps < 0)
    return InvalidArgumentError(
        "viewpoint loop: the orbit's and the random walk's angular "
        "speeds must be finite (the walk's >= 0)");
  if (!(o.oracle_reach_s > 0) || !std::isfinite(o.oracle_reach_s))
    return InvalidArgumentError("viewpoint loop: the oracle's reach time must be > 0 s");
  if (static_cast<int>(o.predictor) > 2)
    return InvalidArgumentError("viewpoint loop: unknown predictor");
  POSECAST_RETURN_IF_ERROR(model.Validate());
  Simulation& sim = scorer.simulation();
  if (sequence < 0 || sequence >= static_cast<int>(sim.sequences().size()))
    return InvalidArgumentError("viewpoint loop: no sequence " + std::to_string(sequence));
  const SequenceSpec& q = sim.sequences()[sequence];
  if (policy == ViewpointPolicy::kOracle && (!truth || truth->errors.empty()))
    return InvalidArgumentError("viewpoint loop: the oracle needs the sequence's truth table");
  if (truth) {
    if (truth->every < 1)
      return InvalidArgumentError("viewpoint loop: the truth table's interval must be >= 1");
    for (const Eigen::VectorXf& row : truth->errors)
      if (row.size() != model.grid.size())
        return InvalidArgumentError("viewpoint loop: the truth table has " +
                                    std::to_string(row.size()) + " candidates, the model's grid " +
                                    std::to_string(model.grid.size()));
  }
  const double dt = 1.0 / q.fps;
  const double horizon = model.horizon_s;
  const std::vector<Obstacle> obstacles =
      o.use_obstacles ? ObstaclesOf(sim.occluders(sequence)) : std::vector<Obstacle>{};
  Rng rng = Rng::Stream(o.seed, static_cast<uint64_t>(sequence), static_cast<uint64_t>(policy));

  // the robot starts knowing where the person is and which way they face
  POSECAST_ASSIGN_OR_RETURN(const Pose15 first, sim.JointsAt(sequence, 0.0));
  const PersonFrame person0 = PersonFrameOf(first);
  Viewpoint start = o.start;
  if (policy == ViewpointPolicy::kFixedRandom) start.azimuth_deg = rng.Uniform(-180, 180);
  // fixed policies and the orbit keep a world azimuth around the person's position
  double world_azimuth = person0.facing_rad + start.azimuth_deg * M_PI / 180;
  double walk_rate = 0;  // random walk's angular speed, rad/s
  SensorState state = SensorState::Looking(ViewpointPosition(person0, start), person0.aim_point());
  if (!PositionAllowed(state.position, person0.origin, o.limits, obstacles))
    return InvalidArgumentError(
        "viewpoint loop: sequence '" + q.name + "': the start (" +
        std::to_string(start.azimuth_deg) + " degrees, " + std::to_string(start.distance_m) +
        " m, " + std::to_string(start.height_m) +
        " m high) is inside an obstacle's footprint or outside the robot's limits (min distance, "
        "height band)");
  // the pose the robot knows: the last estimate, or at first the training mean at the start
  Pose15 known;
  {
    Eigen::VectorXd mean = model.descriptors.colwise().mean().transpose();
    for (int j = 0; j < kJointCount; ++j) known[j] = person0.ToWorld(mean.segment<3>(3 * j));
  }
  ConstantVelocity velocity;
  Viewpoint oracle_view = start;
  std::vector<LoopFrame> out;
  out.reserve(q.frame_count);
  double travelled = 0;
  for (int f = 0; f < q.frame_count; ++f) {
    const double t = f * dt;
    POSECAST_ASSIGN_OR_RETURN(ViewEstimate v, scorer.View(sequence, t, state.pose(), f));
    LoopFrame lf;
    lf.frame = f;
    lf.time_s = t;
    lf.sensor = state.position;
    lf.sensor_pose = state.pose();
    const PersonFrame true_person = PersonFrameOf(v.truth);
    lf.relative = ViewpointOf(true_person, state.position);
    lf.person_offset = state.position - true_person.origin;
    lf.failure = v.failure;
    if (!v.failure) {
      known = v.estimate;
      velocity.Observe(t, known);
    }
    for (int j = 0; j < kJointCount; ++j) lf.joint_error_m[j] = (known[j] - v.truth[j]).norm();
    lf.error_m = MeanJointDistance(known, v.truth);
    lf.travelled_m = travelled;
    out.push_back(lf);

    // forecast, select, move
    Pose15 predicted = known;
    if (o.predictor == PredictorKind::kConstantVelocity)
      predicted = velocity.Predict(known, horizon);
    else if (o.predictor == PredictorKind::kMotionMatching)
      predicted = model.PredictByMatching(known);
    const PersonFrame next = PersonFrameOf(predicted);
    const PersonFrame here = PersonFrameOf(known);
    Eigen::Vector3d target = state.position;
    const double dist = start.distance_m, height = start.height_m;
    switch (policy) {
      case ViewpointPolicy::kFixedFront:
      case ViewpointPolicy::kFixedRandom:
        target = next.origin + dist * Direction(world_azimuth) + Eigen::Vector3d(0, 0, height);
        break;
      case ViewpointPolicy::kOrbit:
        world_azimuth += o.orbit_dps * M_PI / 180 * dt;
        target = next.origin + dist * Direction(world_azimuth) + Eigen::Vector3d(0, 0, height);
        break;
      case ViewpointPolicy::kRandomWalk: {
        // an Ornstein-Uhlenbeck angular speed with a 1 s time constant
        const double sigma = o.walk_dps * M_PI / 180;
        walk_rate += -walk_rate * dt + sigma * std::sqrt(2 * dt) * rng.Normal();
        world_azimuth += walk_rate * dt;
        target = next.origin + dist * Direction(world_azimuth) + Eigen::Vector3d(0, 0, height);
        break;
      }
      case ViewpointPolicy::kDiscreteBest:
      case ViewpointPolicy::kContinuousBest:
        target = BestViewpointTarget(model, predicted, policy == ViewpointPolicy::kContinuousBest,
                                     state.position, o.limits, obstacles, o.travel_cost);
        break;
      case ViewpointPolicy::kOracle: {
        const size_t row = static_cast<size_t>(f / truth->every);
        if (f % truth->every == 0 && row < truth->errors.size()) {
          const double reach = o.limits.max_speed_mps * o.oracle_reach_s;
          auto reachable = [&](const Viewpoint& c) {
            const Eigen::Vector3d p = ViewpointPosition(true_person, c);
            return (p - state.position).norm() <= reach &&
                   PositionAllowed(p, true_person.origin, o.limits, obstacles);
          };
          const int c = BestCandidate(model.grid, truth->errors[row].cast<double>(), reachable);
          oracle_view = c >= 0 ? model.grid.candidate(c) : ViewpointOf(true_person, state.position);
        }
        // the oracle knows where the person is
        target = ViewpointPosition(true_person, oracle_view);
        break;
      }
    }
    const Eigen::Vector3d aim =
        policy == ViewpointPolicy::kOracle ? true_person.aim_point() : next.aim_point();
    const Eigen::Vector3d person_at =
        policy == ViewpointPolicy::kOracle ? true_person.origin : here.origin;
    const SensorState moved = StepSensor(state, target, aim, person_at, dt, o.limits, obstacles);
    travelled += (moved.position - state.position).norm();
    state = moved;
  }
  return out;
}

}  // namespace posecast
