#include "posecast/experiments/predictions.h"

#include <atomic>
#include <cstdio>
#include <memory>

#include "posecast/core/parallel.h"
#include "posecast/estimators/pose_model.h"

namespace posecast {

StatusOr<std::vector<FrameEstimate>> EstimateDataset(
    const PoseModel& model, const Dataset& dataset, int threads,
    const std::function<void(int64_t, int64_t)>& progress) {
  std::vector<FrameEstimate> out;
  std::vector<std::pair<int, int>> at;  // (sequence index, frame) of each estimate
  const std::vector<DatasetSequence>& seqs = dataset.sequences();
  for (size_t s = 0; s < seqs.size(); ++s)
    for (int f : seqs[s].frames) {
      out.push_back({seqs[s].name, f, Status::Ok(), {}});
      at.emplace_back(static_cast<int>(s), f);
    }
  if (out.empty()) return InvalidArgumentError(dataset.root() + ": no frames to estimate");
  // the model's extractor checks the model; one per worker
  POSECAST_RETURN_IF_ERROR(ModelFeatureExtractor(model).status());
  const int workers = std::max(
      1, std::min<int>(threads > 0 ? threads : DefaultThreadCount(), static_cast<int>(out.size())));
  const int dim = model.dimension();
  FeatureMatrix features(static_cast<Eigen::Index>(out.size()), dim);
  std::vector<Camera> cameras(out.size());
  std::vector<char> extracted(out.size(), 0);
  std::atomic<int64_t> done{0};
  ParallelFor(
      static_cast<size_t>(workers),
      [&](size_t begin, size_t end) {
        for (size_t w = begin; w < end; ++w) {
          StatusOr<std::unique_ptr<FeatureExtractor>> extractor = ModelFeatureExtractor(model);
          for (size_t i = w; i < out.size(); i += static_cast<size_t>(workers)) {
            FrameEstimate& e = out[i];
            StatusOr<DepthImage> input = dataset.ReadFrame(at[i].first, at[i].second);
            if (!input.ok()) {
              e.status = input.status();
            } else {
              cameras[i] = input->camera;
              // as EstimateWorldPose decides: no person, else the feature's own failure
              StatusOr<Eigen::VectorXf> f = ExtractForEstimate(model, **extractor, *input);
              e.status = f.status();
              if (e.status.ok()) {
                features.row(static_cast<Eigen::Index>(i)) = f->transpose();
                extracted[i] = 1;
              }
            }
            const int64_t n = ++done;
            if (progress && w == 0) progress(n, static_cast<int64_t>(out.size()));
          }
        }
      },
      workers, 1);
  // the poses of the frames that have a feature, in one batch
  std::vector<int> rows;
  for (size_t i = 0; i < out.size(); ++i)
    if (extracted[i]) rows.push_back(static_cast<int>(i));
  if (!rows.empty()) {
    FeatureMatrix q(static_cast<Eigen::Index>(rows.size()), dim);
    for (size_t r = 0; r < rows.size(); ++r)
      q.row(static_cast<Eigen::Index>(r)) = features.row(rows[r]);
    POSECAST_ASSIGN_OR_RETURN(std::vector<Pose15> poses, model.Estimate(q, threads));
    for (size_t r = 0; r < rows.size(); ++r) {
      FrameEstimate& e = out[static_cast<size_t>(rows[r])];
      for (int j = 0; j < kJointCount; ++j)
        e.world[j] = cameras[static_cast<size_t>(rows[r])].pose.CameraToWorld(poses[r][j]);
    }
  }
  if (progress) progress(static_cast<int64_t>(out.size()), static_cast<int64_t>(out.size()));
  return out;
}

std::string PredictionsCsv(const std::vector<FrameEstimate>& estimates) {
  std::string csv = "sequence,frame,joint,world_x,world_y,world_z,status\n";
  char line[256];
  for (const FrameEstimate& e : estimates) {
    const char* status = e.status.ok()                              ? "ok"
                         : e.status.code() == StatusCode::kNoPerson ? "no_person"
                                                                    : "error";
    for (int j = 0; j < kJointCount; ++j) {
      const std::string joint(kJointNames[j]);
      if (e.status.ok()) {
        std::snprintf(line, sizeof line, "%s,%d,%s,%.9g,%.9g,%.9g,ok\n", e.sequence.c_str(),
                      e.frame, joint.c_str(), e.world[j].x(), e.world[j].y(), e.world[j].z());
      } else {
        std::snprintf(line, sizeof line, "%s,%d,%s,,,,%s\n", e.sequence.c_str(), e.frame,
                      joint.c_str(), status);
      }
      csv += line;
    }
  }
  return csv;
}

}  // namespace posecast
