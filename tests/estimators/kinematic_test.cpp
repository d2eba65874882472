#include "posecast/estimators/kinematic.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include "posecast/core/rng.h"

namespace posecast {
namespace {

Eigen::Vector3d& At(Pose15& p, Joint j) { return p[static_cast<int>(j)]; }

// a standing skeleton, arms and legs swung by the given angles (radians, about the x axis)
Pose15 Skeleton(double arm, double forearm, double leg, double shin, Rng* rng = nullptr) {
  Pose15 p;
  auto jitter = [&](double s) { return rng ? s * rng->Normal() : 0.0; };
  At(p, Joint::kHipCentre) = {0, 0, 1.0};
  At(p, Joint::kNeck) = {jitter(0.02), jitter(0.02), 1.5};
  At(p, Joint::kHead) = At(p, Joint::kNeck) + Eigen::Vector3d(0, jitter(0.02), 0.25);
  for (int side : {-1, 1}) {
    const Joint sh = side < 0 ? Joint::kRightShoulder : Joint::kLeftShoulder;
    const Joint el = side < 0 ? Joint::kRightElbow : Joint::kLeftElbow;
    const Joint wr = side < 0 ? Joint::kRightWrist : Joint::kLeftWrist;
    const Joint hp = side < 0 ? Joint::kRightHip : Joint::kLeftHip;
    const Joint kn = side < 0 ? Joint::kRightKnee : Joint::kLeftKnee;
    const Joint an = side < 0 ? Joint::kRightAnkle : Joint::kLeftAnkle;
    const double a = side * arm, l = -side * leg;
    At(p, sh) = At(p, Joint::kNeck) + Eigen::Vector3d(side * 0.2, 0, -0.05);
    At(p, el) = At(p, sh) + 0.3 * Eigen::Vector3d(0, std::sin(a), -std::cos(a));
    At(p, wr) =
        At(p, el) + 0.25 * Eigen::Vector3d(0, std::sin(a + forearm), -std::cos(a + forearm));
    At(p, hp) = At(p, Joint::kHipCentre) + Eigen::Vector3d(side * 0.1, 0, -0.05);
    At(p, kn) = At(p, hp) + 0.45 * Eigen::Vector3d(0, std::sin(l), -std::cos(l));
    At(p, an) = At(p, kn) + 0.42 * Eigen::Vector3d(0, std::sin(l - shin), -std::cos(l - shin));
  }
  return p;
}

TEST(Kinematic, OrientationsRoundTripToThePose) {
  Rng rng(1);
  for (int k = 0; k < 20; ++k) {
    const Pose15 p = Skeleton(rng.Uniform(-1, 1), rng.Uniform(0, 1.5), rng.Uniform(-0.6, 0.6),
                              rng.Uniform(0, 1), &rng);
    const auto rel = RelativeOrientations(p);
    for (const auto& q : rel) {
      EXPECT_NEAR(q.norm(), 1.0, 1e-12);
      EXPECT_GE(q(0), 0.0);
    }
    const Pose15 back = PoseFromOrientations(rel, p);
    for (int j = 0; j < kJointCount; ++j) EXPECT_LT((back[j] - p[j]).norm(), 1e-9) << j;
  }
}

TEST(Kinematic, TheTorsoIsMeasuredFromTheFloorNormal) {
  const auto rel = RelativeOrientations(Skeleton(0, 0, 0, 0));
  // an upright torso: the identity rotation
  EXPECT_NEAR(rel[0](0), 1.0, 1e-12);
  // the head continues the torso: identity relative to it
  EXPECT_NEAR(rel[1](0), 1.0, 1e-12);
}

TEST(Kinematic, RefinementPullsAWrongForearmHalfwayToTheLearnedOne) {
  // training poses whose forearm bend follows the upper arm's swing exactly (bend = swing / 2)
  Rng rng(3);
  std::vector<Pose15> train;
  for (int k = 0; k < 400; ++k) {
    const double arm = rng.Uniform(-0.8, 0.8), leg = rng.Uniform(-0.5, 0.5);
    train.push_back(Skeleton(arm, 0.5 + 0.5 * arm, leg, 0.3 + 0.5 * leg, &rng));
  }
  auto model = KinematicModel::Fit(train);
  ASSERT_TRUE(model.ok()) << model.status().ToString();
  const Pose15 truth = Skeleton(0.4, 0.7, 0.2, 0.4);
  Pose15 estimate = truth;
  // an estimate whose wrists and ankles are off: bent the wrong way
  estimate = Skeleton(0.4, -0.5, 0.2, -0.3);
  const Pose15 kinematic = model->MostLikelyPose(estimate);
  const Pose15 refined = model->Refine(estimate);
  for (Joint j : {Joint::kLeftWrist, Joint::kRightWrist, Joint::kLeftAnkle, Joint::kRightAnkle}) {
    const int i = static_cast<int>(j);
    // the inferred forearm and shin are the learned ones, to within the fit
    EXPECT_LT((kinematic[i] - truth[i]).norm(), 0.02) << JointName(j);
    EXPECT_LT((refined[i] - 0.5 * (truth[i] + estimate[i])).norm(), 0.01) << JointName(j);
  }
  // evidential joints are kept
  for (Joint j : {Joint::kHead, Joint::kLeftElbow, Joint::kRightKnee, Joint::kNeck})
    EXPECT_LT((refined[static_cast<int>(j)] - estimate[static_cast<int>(j)]).norm(), 1e-9);
}

TEST(Kinematic, RejectsTooFewPosesAndNonFiniteJoints) {
  EXPECT_FALSE(KinematicModel::Fit({Skeleton(0, 0, 0, 0)}).ok());
  Pose15 bad = Skeleton(0, 0, 0, 0);
  bad[3].x() = std::nan("");
  EXPECT_FALSE(KinematicModel::Fit({Skeleton(0, 0, 0, 0), bad}).ok());
}

}  // namespace
}  // namespace posecast
