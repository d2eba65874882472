// Training a viewpoint model and running the moving-sensor loop (Sec. 5.2 and its future work).
//
// ViewpointScorer renders a scenario's sequences from any sensor pose and scores the pose
// model's estimate there against the ground truth: what training (every training pose from
// every candidate), the oracle and the loop share. The loop, at each frame: the sensor renders
// from where it is, the model estimates, a predictor forecasts the pose horizon_s ahead, the
// policy picks where the sensor should be, and the robot (motion.h) moves towards it within its
// limits. A frame whose depth shows fewer than min_body_pixels body pixels, or whose estimate
// fails, is a failure: it counts, with the error of the pose the robot last knew.
#pragma once

#include <array>
#include <cstdint>
#include <deque>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "posecast/estimators/feature.h"
#include "posecast/estimators/model_file.h"
#include "posecast/scenarios/simulation.h"
#include "posecast/viewpoint/motion.h"
#include "posecast/viewpoint/view_model.h"
#include "posecast/viewpoint/viewpoints.h"

namespace posecast {

/// A pose model learns camera-frame joints at the distances and places of its training views;
/// a moving sensor sees the person nearer, farther and off-centre. Anchoring moves an estimate
/// so that its joint centroid lies where the view's point cloud centroid (Eq. 2.7, every valid
/// reading) says, less `offset_camera`, the typical camera-frame offset from the joint centroid
/// to the visible surface's centroid (learned by TrainViewModel). Returns the estimate as it is
/// when the image has no reading.
Pose15 AnchorEstimate(const Pose15& estimate_world, const DepthImage& view,
                      const Eigen::Vector3d& offset_camera);
/// That offset for one view with known joints: cloud centroid minus joint centroid, camera
/// frame; nullopt when the image has no reading.
std::optional<Eigen::Vector3d> AnchorOffset(const Pose15& truth_world, const DepthImage& view);

/// What one rendered view gave.
struct ViewEstimate {
  bool failure = false;  ///< too few body pixels, or the estimator failed
  int body_pixels = 0;   ///< valid pixels labelled as body
  double error_m = 0;    ///< zeta_1 of the frame (mean joint error), when not a failure
  Pose15 estimate{};     ///< world frame, when not a failure
  Pose15 truth{};        ///< world frame
};

/// Renders and scores views of a Simulation's sequences with one pose model.
class ViewpointScorer {
 public:
  /// `threads` estimators run side by side on CandidateErrors(); 0 = DefaultThreadCount().
  static StatusOr<std::unique_ptr<ViewpointScorer>> Create(Simulation& simulation,
                                                           const PoseModel& model, int threads = 0,
                                                           int min_body_pixels = 200);
  ~ViewpointScorer();

  Simulation& simulation();
  /// Places every estimate where the view's point cloud is (AnchorEstimate) with this offset;
  /// none = the estimates as the model gives them.
  void set_anchor(const std::optional<Eigen::Vector3d>& offset_camera);
  /// The anchor offsets (AnchorOffset) of every grid candidate's view of the true person at
  /// `time_s`, rendered, not estimated.
  StatusOr<std::vector<Eigen::Vector3d>> CandidateAnchorOffsets(int sequence, double time_s,
                                                                const ViewpointGrid& grid,
                                                                int noise_index);
  /// The frame of `sequence` at `time_s` seen from `pose`; `noise_index` selects the noise.
  StatusOr<ViewEstimate> View(int sequence, double time_s, const CameraPose& pose, int noise_index);
  /// The error of every grid candidate around the true person at `time_s` (NaN = failure).
  StatusOr<Eigen::VectorXf> CandidateErrors(int sequence, double time_s, const ViewpointGrid& grid,
                                            int noise_index);

 private:
  struct Impl;
  explicit ViewpointScorer(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

/// What `posecast viewpoint train` does.
struct ViewTrainOptions {
  ViewpointGrid grid;
  ViewMappingOptions mapping;
  double horizon_s = 0.5;
  int every = 5;       ///< every N-th frame of each sequence is a training pose
  int max_frames = 0;  ///< at most N training poses per sequence (0 = all)
  int threads = 0;
  /// Choose the mappings' k and shrinkage by leaving one sequence out at a time
  /// (TuneViewMapping; needs two sequences); else `mapping` as given.
  bool tune = true;
  std::function<void(int64_t, int64_t)> progress;
};

/// Renders every selected frame of every sequence from every candidate and builds the model;
/// with options.tune, *validation (if given) receives what the tuning measured.
StatusOr<ViewModel> TrainViewModel(ViewpointScorer& scorer, const PoseModel& model,
                                   const ViewTrainOptions& options,
                                   MappingValidation* validation = nullptr);

/// The policies compared by `posecast viewpoint evaluate`.
enum class ViewpointPolicy : uint8_t {
  kFixedFront = 0,  ///< stays at the start viewpoint (in front), following the person
  kFixedRandom,     ///< stays at a random start azimuth (seeded), following the person
  kOrbit,           ///< circles the person at a constant angular speed
  kRandomWalk,      ///< a random walk in azimuth around the person
  kDiscreteBest,    ///< the discrete mapping's best candidate for the predicted pose
  kContinuousBest,  ///< the continuous mapping's best viewpoint for the predicted pose
  kOracle,          ///< the reachable candidate with the lowest true error, re-decided at
                    ///< every row of the sequence's TruthTable
};
inline constexpr int kViewpointPolicyCount = 7;
/// "fixed-front", "fixed-random", "orbit", "random-walk", "discrete-best", "continuous-best",
/// "oracle".
const char* PolicyName(ViewpointPolicy policy);
StatusOr<ViewpointPolicy> ParsePolicy(const std::string& name);

/// How the loop forecasts the pose horizon_s ahead.
enum class PredictorKind : uint8_t {
  kNone = 0,          ///< the current estimate
  kConstantVelocity,  ///< every joint at its velocity over the last frames
  kMotionMatching,    ///< the current estimate matched in the known motion (ViewModel)
};
const char* PredictorName(PredictorKind kind);
StatusOr<PredictorKind> ParsePredictor(const std::string& name);

/// The estimates the constant-velocity predictor fits: the last five.
inline constexpr size_t kVelocityHistory = 5;
/// The constant-velocity predictor: every joint of `now` moved on by `horizon` seconds at its
/// least-squares velocity over `history` ((time, estimate), oldest first); `now` itself with
/// fewer than two estimates.
Pose15 PredictConstantVelocity(const std::deque<std::pair<double, Pose15>>& history,
                               const Pose15& now, double horizon);

/// The loop's parameters.
struct LoopOptions {
  RobotLimits limits;
  PredictorKind predictor = PredictorKind::kMotionMatching;
  Viewpoint start{0, 3.0, 1.0};  ///< every policy but fixed-random starts here
  double orbit_dps = 20;         ///< orbit's angular speed
  double walk_dps = 30;          ///< random walk: the spread of its angular speed
  /// The oracle chooses among the candidates the robot reaches within this time at its max
  /// speed (straight-line distance); when none is, it holds where it is around the person.
  double oracle_reach_s = 1.0;
  /// The best-viewpoint policies add this error (m) per metre between the sensor and a
  /// viewpoint: a far viewpoint must be better by what getting there costs (the views on the
  /// way, the time).
  double travel_cost = 0.02;
  bool use_obstacles = true;  ///< the sequence's occluders are obstacles
  uint64_t seed = 2014;
};

/// One frame of a loop.
struct LoopFrame {
  int frame = 0;
  double time_s = 0;
  Eigen::Vector3d sensor = Eigen::Vector3d::Zero();  ///< world position
  CameraPose sensor_pose;                            ///< the pose the frame was rendered from
  Viewpoint relative;  ///< the sensor around the true person (azimuth from the facing)
  Eigen::Vector3d person_offset = Eigen::Vector3d::Zero();  ///< sensor minus person origin
  double error_m = 0;  ///< zeta_1 of the pose the loop reports for the frame
  std::array<double, kJointCount> joint_error_m{};  ///< per joint, the same pose
  bool failure = false;
  double travelled_m = 0;  ///< path length so far
};

/// The true candidate errors of a sequence every `every` frames (the oracle's knowledge).
struct TruthTable {
  int every = 5;
  std::vector<Eigen::VectorXf> errors;  ///< [frame / every]
};

/// The best-viewpoint policies' decision of one frame (RunViewpointLoop's discrete-best and
/// continuous-best, and the plug-in's suggest_viewpoint()): the viewpoint around the person of
/// `predicted` whose mapped error (the continuous or the discrete mapping) plus `travel_cost`
/// per metre from `sensor` is least, among those whose positions keep the limits and the
/// obstacles around that person; `sensor` itself when none does.
Eigen::Vector3d BestViewpointTarget(const ViewModel& model, const Pose15& predicted,
                                    bool continuous, const Eigen::Vector3d& sensor,
                                    const RobotLimits& limits,
                                    const std::vector<Obstacle>& obstacles, double travel_cost);

/// Runs one policy over frames 0 .. frame_count - 1 of `sequence`. The oracle needs `truth`.
StatusOr<std::vector<LoopFrame>> RunViewpointLoop(ViewpointScorer& scorer, const ViewModel& model,
                                                  int sequence, ViewpointPolicy policy,
                                                  const LoopOptions& options,
                                                  const TruthTable* truth = nullptr);
/// The truth table of a sequence (CandidateErrors every `every` frames).
StatusOr<TruthTable> ComputeTruthTable(ViewpointScorer& scorer, const ViewpointGrid& grid,
                                       int sequence, int every);

}  // namespace posecast
