#include "posecast/estimators/kinematic.h"

#include <algorithm>
#include <optional>

#include <Eigen/Geometry>

namespace posecast {
namespace {

const Eigen::Vector3d kUp(0, 0, 1);

Eigen::Vector4d ToVector(Eigen::Quaterniond q) {
  q.normalize();
  if (q.w() < 0) q.coeffs() = -q.coeffs();
  return Eigen::Vector4d(q.w(), q.x(), q.y(), q.z());
}

Eigen::Quaterniond ToQuaternion(const Eigen::Vector4d& v) {
  Eigen::Quaterniond q(v(0), v(1), v(2), v(3));
  const double n = q.norm();
  if (!(n > 0)) return Eigen::Quaterniond::Identity();
  q.coeffs() /= n;
  return q;
}

const Eigen::Vector3d& J(const Pose15& p, Joint j) { return p[static_cast<int>(j)]; }

// every part's absolute orientation (the shortest rotation from up to its direction)
std::array<Eigen::Quaterniond, 14> AbsoluteOrientations(const Pose15& pose) {
  const auto& parts = KinematicParts();
  std::array<Eigen::Quaterniond, 14> q;
  for (size_t s = 0; s < parts.size(); ++s) {
    const Eigen::Vector3d d = J(pose, parts[s].to) - J(pose, parts[s].from);
    if (d.norm() > 1e-9) {
      q[s] = Eigen::Quaterniond::FromTwoVectors(kUp, d);
    } else {
      q[s] = parts[s].parent >= 0 ? q[parts[s].parent] : Eigen::Quaterniond::Identity();
    }
  }
  return q;
}

}  // namespace

const std::array<KinematicPart, 14>& KinematicParts() {
  using B = BodyPart;
  using Jt = Joint;
  static const std::array<KinematicPart, 14> parts = {{
      {B::kTorso, Jt::kHipCentre, Jt::kNeck, -1},
      {B::kHead, Jt::kNeck, Jt::kHead, 0},
      {B::kLeftShoulder, Jt::kNeck, Jt::kLeftShoulder, 0},
      {B::kLeftUpperArm, Jt::kLeftShoulder, Jt::kLeftElbow, 2},
      {B::kLeftLowerArm, Jt::kLeftElbow, Jt::kLeftWrist, 3},
      {B::kRightShoulder, Jt::kNeck, Jt::kRightShoulder, 0},
      {B::kRightUpperArm, Jt::kRightShoulder, Jt::kRightElbow, 5},
      {B::kRightLowerArm, Jt::kRightElbow, Jt::kRightWrist, 6},
      {B::kLeftHip, Jt::kHipCentre, Jt::kLeftHip, 0},
      {B::kLeftUpperLeg, Jt::kLeftHip, Jt::kLeftKnee, 8},
      {B::kLeftLowerLeg, Jt::kLeftKnee, Jt::kLeftAnkle, 9},
      {B::kRightHip, Jt::kHipCentre, Jt::kRightHip, 0},
      {B::kRightUpperLeg, Jt::kRightHip, Jt::kRightKnee, 11},
      {B::kRightLowerLeg, Jt::kRightKnee, Jt::kRightAnkle, 12},
  }};
  return parts;
}

std::array<Eigen::Vector4d, 14> RelativeOrientations(const Pose15& pose) {
  const auto& parts = KinematicParts();
  const std::array<Eigen::Quaterniond, 14> q = AbsoluteOrientations(pose);
  std::array<Eigen::Vector4d, 14> rel;
  for (size_t s = 0; s < parts.size(); ++s)
    rel[s] = ToVector(parts[s].parent < 0 ? q[s] : q[parts[s].parent].conjugate() * q[s]);
  return rel;
}

Pose15 PoseFromOrientations(const std::array<Eigen::Vector4d, 14>& relative,
                            const Pose15& lengths_from) {
  const auto& parts = KinematicParts();
  Pose15 out = lengths_from;
  std::array<Eigen::Quaterniond, 14> q;
  for (size_t s = 0; s < parts.size(); ++s) {
    const Eigen::Quaterniond r = ToQuaternion(relative[s]);
    q[s] = parts[s].parent < 0 ? r : q[parts[s].parent] * r;
    const double length = (J(lengths_from, parts[s].to) - J(lengths_from, parts[s].from)).norm();
    // parents come first, so `from` is already placed (the hip centre stays where it is)
    out[static_cast<int>(parts[s].to)] =
        out[static_cast<int>(parts[s].from)] + length * (q[s] * kUp);
  }
  return out;
}

StatusOr<KinematicModel> KinematicModel::FromTree(GaussianTree tree,
                                                  const KinematicOptions& options) {
  const auto& parts = KinematicParts();
  if (tree.nodes().size() != parts.size())
    return InvalidArgumentError("kinematic model: expected a tree of 14 parts, got " +
                                std::to_string(tree.nodes().size()));
  for (size_t s = 0; s < parts.size(); ++s)
    if (tree.nodes()[s].parent != parts[s].parent || tree.nodes()[s].b.size() != 4)
      return InvalidArgumentError("kinematic model: node " + std::to_string(s) +
                                  " is not the 4-value quaternion of part " +
                                  std::string(kBodyPartNames[static_cast<int>(parts[s].part)]));
  KinematicModel m;
  m.tree_ = std::move(tree);
  m.options_ = options;
  for (size_t s = 0; s < parts.size(); ++s)
    m.evidential_[s] = std::find(options.non_evidential.begin(), options.non_evidential.end(),
                                 parts[s].part) == options.non_evidential.end();
  return m;
}

StatusOr<KinematicModel> KinematicModel::Fit(const std::vector<Pose15>& poses,
                                             const KinematicOptions& options) {
  if (poses.size() < 2)
    return InvalidArgumentError("kinematic model: at least 2 refinement poses are needed, got " +
                                std::to_string(poses.size()));
  const auto& parts = KinematicParts();
  std::vector<Eigen::MatrixXd> samples(parts.size(), Eigen::MatrixXd(poses.size(), 4));
  for (size_t n = 0; n < poses.size(); ++n) {
    for (const Eigen::Vector3d& j : poses[n])
      if (!j.allFinite())
        return InvalidArgumentError("kinematic model: refinement pose " + std::to_string(n) +
                                    " has a joint that is not finite");
    const auto rel = RelativeOrientations(poses[n]);
    for (size_t s = 0; s < parts.size(); ++s) samples[s].row(n) = rel[s].transpose();
  }
  std::vector<int> parents;
  for (const KinematicPart& p : parts) parents.push_back(p.parent);
  POSECAST_ASSIGN_OR_RETURN(GaussianTree tree, GaussianTree::Fit(parents, samples, options.ridge));
  return FromTree(std::move(tree), options);
}

Pose15 KinematicModel::MostLikelyPose(const Pose15& estimate) const {
  const auto rel = RelativeOrientations(estimate);
  std::vector<std::optional<Eigen::VectorXd>> evidence(rel.size());
  for (size_t s = 0; s < rel.size(); ++s)
    if (evidential_[s]) evidence[s] = Eigen::VectorXd(rel[s]);
  StatusOr<std::vector<Eigen::VectorXd>> map = tree_.MostLikely(evidence);
  if (!map.ok()) return estimate;  // sizes are checked at construction: cannot happen
  std::array<Eigen::Vector4d, 14> out;
  for (size_t s = 0; s < rel.size(); ++s) out[s] = (*map)[s];
  return PoseFromOrientations(out, estimate);
}

Pose15 KinematicModel::Refine(const Pose15& estimate) const {
  const Pose15 kinematic = MostLikelyPose(estimate);
  Pose15 out;
  for (int j = 0; j < kJointCount; ++j) out[j] = 0.5 * (estimate[j] + kinematic[j]);
  return out;
}

}  // namespace posecast
