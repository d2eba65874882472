// What the plug-in's entry points share (instance.h).
#include "instance.h"

#include <cmath>

#include "posecast/estimators/pose_model.h"

namespace posecast::plugin {

posecast_status ToCode(StatusCode code) {
  switch (code) {
    case StatusCode::kOk: return POSECAST_OK;
    case StatusCode::kInvalidArgument: return POSECAST_ERROR_INVALID_ARGUMENT;
    case StatusCode::kNotFound: return POSECAST_ERROR_NOT_FOUND;
    case StatusCode::kIoError: return POSECAST_ERROR_IO;
    case StatusCode::kUnsupported: return POSECAST_ERROR_UNSUPPORTED;
    case StatusCode::kInternal: return POSECAST_ERROR_INTERNAL;
    case StatusCode::kNoPerson: return POSECAST_ERROR_NO_PERSON;
  }
  return POSECAST_ERROR_INTERNAL;
}

posecast_status Record(posecast_instance* instance, const char* function, const Failure& f) {
  try {
    instance->error =
        f.code == POSECAST_OK ? std::string() : std::string(function) + ": " + f.message;
  } catch (...) {
    instance->error.clear();
  }
  return f.code;
}

void ToAbiPose(const CameraPose& pose, posecast_pose* out) {
  out->struct_size = sizeof(posecast_pose);
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) out->R[3 * r + c] = pose.R(r, c);
  for (int i = 0; i < 3; ++i) out->centre[i] = pose.centre[i];
}

CameraPose FromAbiPose(const posecast_pose& pose) {
  CameraPose p;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) p.R(r, c) = pose.R[3 * r + c];
  p.centre = Eigen::Vector3d(pose.centre[0], pose.centre[1], pose.centre[2]);
  return p;
}

std::optional<std::string> CheckRotation(const posecast_pose& p) {
  for (double v : p.R)
    if (!std::isfinite(v)) return "R has a non-finite element";
  for (double v : p.centre)
    if (!std::isfinite(v)) return "centre has a non-finite element";
  Eigen::Matrix3d R;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) R(r, c) = p.R[3 * r + c];
  if ((R * R.transpose() - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() > 1e-6)
    return "R is not orthonormal (R R^T differs from I by more than 1e-6)";
  if (R.determinant() < 0) return "R is a reflection (det R = -1), expected a rotation";
  return std::nullopt;
}

void ClearModels(posecast_instance* instance) {
  instance->model.reset();
  instance->extractor.reset();
  instance->model_path.clear();
  instance->model_actions.clear();
  instance->action_votes.resize(0);
  instance->view_model.reset();
  instance->view_model_path.clear();
  instance->history.clear();
}

Failure InstallModel(posecast_instance* instance, PoseModel model, const std::string& path) {
  StatusOr<std::unique_ptr<FeatureExtractor>> extractor = ModelFeatureExtractor(model);
  if (!extractor.ok()) return Failure::Of(extractor.status().WithContext(path));
  instance->model = std::make_unique<PoseModel>(std::move(model));
  instance->extractor = std::move(*extractor);
  instance->extractor->set_threads(instance->threads);  // the same vector for any count
  instance->model_path = path;
  instance->model_actions = instance->model->actions();
  return {};
}

}  // namespace posecast::plugin
