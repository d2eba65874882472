// The viewpoint model: what `posecast viewpoint train` learns and `viewpoint evaluate`, the
// plug-in's suggest_viewpoint() and the moving-sensor loop use (Sec. 5.2's viewpoint
// evaluation, which maps a human pose directly to its best viewpoint).
//
// Training renders every training pose from every candidate of a ViewpointGrid and records the
// estimator's error there: one row of candidate errors per pose, beside the pose's descriptor
// (viewpoints.h) and, for the pose predictor, where the same body is `horizon_s` later in the
// person frame of now. The mappings read those rows:
// - discrete (the paper's): the mean error row of the k nearest training poses, minimised over
//   the grid;
// - continuous: a Gaussian-weighted mean row over more neighbours (a smooth function of the
//   pose), interpolated between grid points (periodic Catmull-Rom in azimuth, linear in
//   distance and height: it passes through the grid values) and minimised over a fine sampling
//   of azimuth and distance.
// The model file embeds the pose model it was trained with, so a viewpoint model is all a
// user or the plug-in needs.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "posecast/core/status.h"
#include "posecast/estimators/model_file.h"
#include "posecast/estimators/pose.h"
#include "posecast/viewpoint/viewpoints.h"

namespace posecast {

/// The mappings' parameters.
struct ViewMappingOptions {
  int discrete_k = 5;     ///< neighbours of the discrete mapping
  int continuous_k = 15;  ///< neighbours of the continuous mapping's kernel mean
  /// Both mappings blend their neighbours' row with the mean row of every training pose:
  /// (1 - shrinkage) neighbours + shrinkage all. A pose's own errors are noisy (which
  /// training frame the estimator happens to match); the blend keeps what generalises.
  double shrinkage = 0;
  /// The continuous mapping's sampling: azimuth step (degrees) and steps per distance interval.
  double azimuth_step_deg = 1;
  int distance_steps = 8;
};

/// A learned viewpoint model.
struct ViewModel {
  ViewpointGrid grid;
  ViewMappingOptions mapping;
  double horizon_s = 0.5;        ///< how far ahead `successors` look
  std::string estimator;         ///< the pose model's "FEATURE:MODEL", for reports
  std::string pose_model_bytes;  ///< the pose model's file bytes (SerializeModel)
  std::vector<std::string> actions;
  /// AnchorEstimate's offset (viewpoint_loop.h), camera frame, metres: the median over the
  /// training views.
  Eigen::Vector3d anchor_offset = Eigen::Vector3d::Zero();
  /// Per training pose: descriptor (45), candidate errors (grid.size(), metres; NaN where the
  /// estimator failed), action index, and the pose horizon_s later in this pose's person
  /// frame (45 values, PoseDescriptor layout).
  Eigen::MatrixXd descriptors;  ///< rows x 45
  Eigen::MatrixXf errors;       ///< rows x grid.size()
  std::vector<int> action;
  Eigen::MatrixXd successors;  ///< rows x 45

  int rows() const { return static_cast<int>(descriptors.rows()); }
  /// Checks shapes and values; the message names what is wrong.
  Status Validate() const;
  /// The embedded pose model.
  StatusOr<PoseModel> LoadPoseModel() const;

  /// Indices of the k nearest training descriptors, nearest first (ties by index).
  std::vector<int> Nearest(const Eigen::VectorXd& descriptor, int k) const;
  /// The discrete mapping's error row for a pose descriptor.
  Eigen::VectorXd DiscreteErrors(const Eigen::VectorXd& descriptor) const;
  /// The continuous mapping's error row (kernel-weighted).
  Eigen::VectorXd ContinuousErrors(const Eigen::VectorXd& descriptor) const;
  /// The pose `horizon_s` after `joints` (world), by matching it in the known motion.
  Pose15 PredictByMatching(const Pose15& joints) const;
};

/// Interpolates a grid error row at any viewpoint: periodic Catmull-Rom over azimuth, linear
/// over distance and height, clamped outside their ranges. Equals row[i] at candidate i.
double InterpolateError(const ViewpointGrid& grid, const Eigen::VectorXd& row,
                        const Viewpoint& viewpoint);

/// Whether a viewpoint may be chosen (e.g. outside obstacles, within the height band).
using ViewpointFilter = std::function<bool(const Viewpoint&)>;
/// A cost (metres of error, >= 0) added to a viewpoint's error when choosing, e.g. for the
/// travel it takes to get there.
using ViewpointPenalty = std::function<double(const Viewpoint&)>;

/// The grid candidate with the lowest error (plus penalty) among those the filter allows (all
/// when empty); -1 when none is allowed. NaN errors are never chosen.
int BestCandidate(const ViewpointGrid& grid, const Eigen::VectorXd& row,
                  const ViewpointFilter& allowed = {}, const ViewpointPenalty& penalty = {});
/// The continuous minimum of InterpolateError (plus penalty) over the sampling of `mapping`
/// (azimuth every azimuth_step_deg, distance_steps per distance interval, the grid's
/// heights). Returns false when nothing is allowed.
bool BestContinuous(const ViewpointGrid& grid, const ViewMappingOptions& mapping,
                    const Eigen::VectorXd& row, const ViewpointFilter& allowed, Viewpoint* out,
                    const ViewpointPenalty& penalty = {});

/// What TuneViewMapping found: mean true error (m) of the viewpoint each choice picks for the
/// training poses, each scored with the mapping built from the other groups' poses only.
struct MappingValidation {
  double front_m = 0;       ///< always candidate 0 (azimuth 0, first distance and height)
  double best_fixed_m = 0;  ///< the one candidate best over every pose
  double mapping_m = 0;     ///< the discrete mapping at the chosen k and shrinkage
  double oracle_m = 0;      ///< each pose's own best candidate
  int k = 0;
  double shrinkage = 0;
};
/// Chooses the discrete mapping's k (the continuous mapping's is max(k, 3)) and the shrinkage
/// by leaving out one group of training poses at a time (group[i] of pose i: its sequence), on
/// k in {1, 3, 5, 10, 20, 40} and shrinkage in {0, 0.25, 0.5, 0.75, 1}; writes them into
/// model->mapping. Fails with fewer than two groups.
StatusOr<MappingValidation> TuneViewMapping(ViewModel* model, const std::vector<int>& group);

/// Writes a viewpoint model atomically ("POSECASTVPM" header, version, payload size, CRC-32).
Status SaveViewModel(const std::string& path, const ViewModel& model);
/// Reads and checks a viewpoint model; errors name the file and the field.
StatusOr<ViewModel> LoadViewModel(const std::string& path);
StatusOr<std::string> SerializeViewModel(const ViewModel& model);
StatusOr<ViewModel> ParseViewModel(const std::string& bytes, const std::string& name);

}  // namespace posecast
