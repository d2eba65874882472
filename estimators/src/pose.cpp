#include "posecast/estimators/pose.h"

#include "posecast/core/status.h"

namespace posecast {

Pose15 MeanPose(const std::vector<Pose15>& poses, const std::vector<int>& indices) {
  POSECAST_CHECK(!indices.empty());
  Pose15 mean;
  for (auto& j : mean) j.setZero();
  for (int i : indices) {
    POSECAST_CHECK(i >= 0 && static_cast<size_t>(i) < poses.size());
    for (int j = 0; j < kJointCount; ++j) mean[j] += poses[i][j];
  }
  for (auto& j : mean) j /= static_cast<double>(indices.size());
  return mean;
}

double MeanJointDistance(const Pose15& a, const Pose15& b) {
  double s = 0;
  for (int j = 0; j < kJointCount; ++j) s += (a[j] - b[j]).norm();
  return s / kJointCount;
}

Eigen::Matrix<double, 45, 1> FlattenPose(const Pose15& pose) {
  Eigen::Matrix<double, 45, 1> v;
  for (int j = 0; j < kJointCount; ++j) v.segment<3>(3 * j) = pose[j];
  return v;
}

Pose15 UnflattenPose(const Eigen::Ref<const Eigen::VectorXd>& values) {
  POSECAST_CHECK(values.size() == 3 * kJointCount);
  Pose15 pose;
  for (int j = 0; j < kJointCount; ++j) pose[j] = values.segment<3>(3 * j);
  return pose;
}

TrainingSet SelectRows(const TrainingSet& set, const std::vector<int>& rows) {
  TrainingSet out;
  out.features.resize(static_cast<Eigen::Index>(rows.size()), set.features.cols());
  const bool meta = set.meta.size() == set.size();
  for (size_t i = 0; i < rows.size(); ++i) {
    out.features.row(static_cast<Eigen::Index>(i)) = set.features.row(rows[i]);
    out.poses.push_back(set.poses[rows[i]]);
    if (meta) out.meta.push_back(set.meta[rows[i]]);
  }
  return out;
}

}  // namespace posecast
