// ViewpointScorer and TrainViewModel: rendering views and scoring the pose model there.
#include <algorithm>
#include <cmath>
#include <limits>

#include "posecast/core/parallel.h"
#include "posecast/estimators/pose_model.h"
#include "posecast/viewpoint/viewpoint_loop.h"

namespace posecast {
namespace {

int BodyPixels(const SimulatedFrame& f) {
  int n = 0;
  for (size_t i = 0; i < f.depth.valid.size(); ++i)
    n += f.depth.valid[i] && f.depth.body_part[i] != 0;
  return n;
}

const char* KindName(const PoseModel& m) {
  switch (m.kind) {
    case ModelKind::kKnn: return "knn";
    case ModelKind::kSvm: return "svm";
    case ModelKind::kAmm: return m.kinematic ? "amm+kinematic" : "amm";
    case ModelKind::kNeural: return "nn";
  }
  return "?";
}

// the centroid of every valid reading, camera frame
std::optional<Eigen::Vector3d> CloudCentroid(const DepthImage& view) {
  const CameraIntrinsics& k = view.camera.intrinsics;
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  int64_t n = 0;
  for (int v = 0; v < view.height; ++v)
    for (int u = 0; u < view.width; ++u) {
      const float z = view.depth_m[static_cast<size_t>(v) * view.width + u];
      if (!(z > 0) || !std::isfinite(z)) continue;
      sum += z * k.Unproject(u, v);
      ++n;
    }
  if (n == 0) return std::nullopt;
  return sum / static_cast<double>(n);
}

Eigen::Vector3d JointCentroidCamera(const Pose15& world, const CameraPose& pose) {
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (const Eigen::Vector3d& j : world) c += pose.WorldToCamera(j);
  return c / kJointCount;
}

}  // namespace

Pose15 AnchorEstimate(const Pose15& estimate, const DepthImage& view,
                      const Eigen::Vector3d& offset_camera) {
  const std::optional<Eigen::Vector3d> cloud = CloudCentroid(view);
  if (!cloud) return estimate;
  const CameraPose& pose = view.camera.pose;
  const Eigen::Vector3d shift_camera =
      (*cloud - offset_camera) - JointCentroidCamera(estimate, pose);
  const Eigen::Vector3d shift_world = pose.R.transpose() * shift_camera;
  Pose15 out = estimate;
  for (Eigen::Vector3d& j : out) j += shift_world;
  return out;
}

std::optional<Eigen::Vector3d> AnchorOffset(const Pose15& truth, const DepthImage& view) {
  const std::optional<Eigen::Vector3d> cloud = CloudCentroid(view);
  if (!cloud) return std::nullopt;
  return *cloud - JointCentroidCamera(truth, view.camera.pose);
}

struct ViewpointScorer::Impl {
  Simulation* simulation = nullptr;
  const PoseModel* model = nullptr;
  int threads = 1;
  int min_body_pixels = 200;
  std::vector<std::unique_ptr<FeatureExtractor>> extractors;  // one per thread
  std::vector<SimulatedFrame> frames;                         // reused buffers
  std::optional<Eigen::Vector3d> anchor;

  Status RenderCandidates(int sequence, double time_s, const ViewpointGrid& grid, int noise_index) {
    POSECAST_ASSIGN_OR_RETURN(const Pose15 truth, simulation->JointsAt(sequence, time_s));
    const PersonFrame person = PersonFrameOf(truth);
    if (static_cast<int>(frames.size()) < grid.size()) frames.resize(grid.size());
    for (int c = 0; c < grid.size(); ++c) {
      const CameraPose pose = ViewpointPose(person, grid.candidate(c));
      POSECAST_RETURN_IF_ERROR(
          simulation->RenderAtInto(sequence, time_s, &pose, noise_index, &frames[c]));
    }
    return Status::Ok();
  }

  ViewEstimate Score(const SimulatedFrame& f, const FeatureExtractor& extractor) const {
    ViewEstimate v;
    v.truth = f.joints_world;
    v.body_pixels = BodyPixels(f);
    if (v.body_pixels < min_body_pixels) {
      v.failure = true;
      return v;
    }
    const DepthImage view = ToDepthImage(f);
    StatusOr<Pose15> e = EstimateWorldPose(*model, extractor, view);
    if (!e.ok()) {
      v.failure = true;
      return v;
    }
    v.estimate = anchor ? AnchorEstimate(*e, view, *anchor) : *e;
    v.error_m = MeanJointDistance(v.estimate, v.truth);
    return v;
  }
};

ViewpointScorer::ViewpointScorer(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
ViewpointScorer::~ViewpointScorer() = default;
Simulation& ViewpointScorer::simulation() { return *impl_->simulation; }
void ViewpointScorer::set_anchor(const std::optional<Eigen::Vector3d>& offset) {
  impl_->anchor = offset;
}

StatusOr<std::vector<Eigen::Vector3d>> ViewpointScorer::CandidateAnchorOffsets(
    int sequence, double time_s, const ViewpointGrid& grid, int noise_index) {
  Impl& m = *impl_;
  POSECAST_RETURN_IF_ERROR(m.RenderCandidates(sequence, time_s, grid, noise_index));
  std::vector<Eigen::Vector3d> out;
  for (int c = 0; c < grid.size(); ++c) {
    const std::optional<Eigen::Vector3d> o =
        AnchorOffset(m.frames[c].joints_world, ToDepthImage(m.frames[c]));
    if (o) out.push_back(*o);
  }
  return out;
}

StatusOr<std::unique_ptr<ViewpointScorer>> ViewpointScorer::Create(Simulation& simulation,
                                                                   const PoseModel& model,
                                                                   int threads,
                                                                   int min_body_pixels) {
  if (min_body_pixels < 1)
    return InvalidArgumentError("the minimum body pixel count of a view must be >= 1, got " +
                                std::to_string(min_body_pixels));
  auto impl = std::make_unique<Impl>();
  impl->simulation = &simulation;
  impl->model = &model;
  impl->threads = std::max(1, threads > 0 ? threads : DefaultThreadCount());
  impl->min_body_pixels = min_body_pixels;
  for (int t = 0; t < impl->threads; ++t) {
    POSECAST_ASSIGN_OR_RETURN(std::unique_ptr<FeatureExtractor> e, ModelFeatureExtractor(model));
    impl->extractors.push_back(std::move(e));
  }
  // a single view uses every thread inside its extraction
  impl->extractors[0]->set_threads(impl->threads);
  return std::unique_ptr<ViewpointScorer>(new ViewpointScorer(std::move(impl)));
}

StatusOr<ViewEstimate> ViewpointScorer::View(int sequence, double time_s, const CameraPose& pose,
                                             int noise_index) {
  Impl& m = *impl_;
  if (m.frames.empty()) m.frames.resize(1);
  POSECAST_RETURN_IF_ERROR(
      m.simulation->RenderAtInto(sequence, time_s, &pose, noise_index, &m.frames[0]));
  return m.Score(m.frames[0], *m.extractors[0]);
}

StatusOr<Eigen::VectorXf> ViewpointScorer::CandidateErrors(int sequence, double time_s,
                                                           const ViewpointGrid& grid,
                                                           int noise_index) {
  Impl& m = *impl_;
  const int n = grid.size();
  POSECAST_RETURN_IF_ERROR(m.RenderCandidates(sequence, time_s, grid, noise_index));
  Eigen::VectorXf out(n);
  m.extractors[0]->set_threads(1);
  ParallelFor(
      m.threads,
      [&](size_t begin, size_t end) {
        for (size_t w = begin; w < end; ++w)
          for (int c = static_cast<int>(w); c < n; c += m.threads) {
            const ViewEstimate v = m.Score(m.frames[c], *m.extractors[w]);
            out[c] =
                v.failure ? std::numeric_limits<float>::quiet_NaN() : static_cast<float>(v.error_m);
          }
      },
      m.threads, 1);
  m.extractors[0]->set_threads(m.threads);
  return out;
}

StatusOr<ViewModel> TrainViewModel(ViewpointScorer& scorer, const PoseModel& model,
                                   const ViewTrainOptions& o, MappingValidation* validation) {
  POSECAST_RETURN_IF_ERROR(o.grid.Validate());
  if (o.every < 1) return InvalidArgumentError("viewpoint training: 'every' must be >= 1");
  if (!(o.horizon_s > 0 && o.horizon_s <= 60))
    return InvalidArgumentError("viewpoint training: the horizon must be in (0, 60] s");
  Simulation& sim = scorer.simulation();
  ViewModel vm;
  vm.grid = o.grid;
  vm.mapping = o.mapping;
  vm.horizon_s = o.horizon_s;
  vm.estimator = model.feature_name + ":" + KindName(model);
  POSECAST_ASSIGN_OR_RETURN(vm.pose_model_bytes, SerializeModel(model));
  std::vector<std::pair<int, int>> todo;
  for (size_t s = 0; s < sim.sequences().size(); ++s) {
    const SequenceSpec& q = sim.sequences()[s];
    int taken = 0;
    for (int f = 0; f < q.frame_count; f += o.every) {
      if (o.max_frames > 0 && taken >= o.max_frames) break;
      todo.emplace_back(static_cast<int>(s), f);
      ++taken;
    }
    if (std::find(vm.actions.begin(), vm.actions.end(), q.action) == vm.actions.end())
      vm.actions.push_back(q.action);
  }
  if (todo.empty()) return InvalidArgumentError("viewpoint training: the scenario has no frame");
  if (o.tune && todo.front().first == todo.back().first)
    return InvalidArgumentError(
        "viewpoint training: the mappings' tuning leaves one sequence out at a time and needs "
        "two sequences with frames; this scenario has one (add a clip, or train without tuning)");
  const int n = static_cast<int>(todo.size());
  // the anchor offset: the median over the views of up to 24 poses spread over the set
  {
    std::vector<std::vector<double>> axis(3);
    const int calib = std::min(n, 24);
    for (int i = 0; i < calib; ++i) {
      const auto [s, f] = todo[static_cast<size_t>(i) * n / calib];
      const SequenceSpec& q = sim.sequences()[s];
      POSECAST_ASSIGN_OR_RETURN(std::vector<Eigen::Vector3d> offsets,
                                scorer.CandidateAnchorOffsets(s, f / q.fps, o.grid, f));
      for (const Eigen::Vector3d& d : offsets)
        for (int k = 0; k < 3; ++k) axis[k].push_back(d[k]);
    }
    for (int k = 0; k < 3; ++k) {
      if (axis[k].empty()) continue;
      std::nth_element(axis[k].begin(), axis[k].begin() + axis[k].size() / 2, axis[k].end());
      vm.anchor_offset[k] = axis[k][axis[k].size() / 2];
    }
    scorer.set_anchor(vm.anchor_offset);
  }
  vm.descriptors.resize(n, 3 * kJointCount);
  vm.successors.resize(n, 3 * kJointCount);
  vm.errors.resize(n, o.grid.size());
  vm.action.resize(n);
  for (int i = 0; i < n; ++i) {
    const auto [s, f] = todo[i];
    const SequenceSpec& q = sim.sequences()[s];
    const double t = f / q.fps;
    POSECAST_ASSIGN_OR_RETURN(const Pose15 now, sim.JointsAt(s, t));
    POSECAST_ASSIGN_OR_RETURN(
        const Pose15 later,
        sim.JointsAt(s, std::min(t + o.horizon_s, (q.frame_count - 1) / q.fps)));
    const PersonFrame person = PersonFrameOf(now);
    vm.descriptors.row(i) = PoseDescriptor(now, person).transpose();
    vm.successors.row(i) = PoseDescriptor(later, person).transpose();
    POSECAST_ASSIGN_OR_RETURN(Eigen::VectorXf e, scorer.CandidateErrors(s, t, o.grid, f));
    vm.errors.row(i) = e.transpose();
    vm.action[i] = static_cast<int>(std::find(vm.actions.begin(), vm.actions.end(), q.action) -
                                    vm.actions.begin());
    if (o.progress) o.progress(i + 1, n);
  }
  POSECAST_RETURN_IF_ERROR(vm.Validate());
  if (o.tune) {
    std::vector<int> group(n);
    for (int i = 0; i < n; ++i) group[i] = todo[i].first;
    POSECAST_ASSIGN_OR_RETURN(MappingValidation v, TuneViewMapping(&vm, group));
    if (validation) *validation = v;
  }
  return vm;
}

}  // namespace posecast
