#include "posecast/estimators/svm.h"

#include <gtest/gtest.h>

#include "posecast/core/rng.h"

namespace posecast {
namespace {

// 4 pose families; the feature is a noisy one-hot of the family plus junk dimensions, so an SVM
// should classify it perfectly and the estimate should be the family's prototype
struct Toy {
  FeatureMatrix features;
  std::vector<Pose15> poses;
  std::vector<int> family;
};

Toy MakeToy(int n, uint64_t seed) {
  Rng rng(seed);
  Toy t;
  t.features.resize(n, 12);
  for (int i = 0; i < n; ++i) {
    const int f = i % 4;
    t.family.push_back(f);
    for (int d = 0; d < 12; ++d) t.features(i, d) = static_cast<float>(0.05 * rng.Normal());
    t.features(i, f) += 1.0f;
    t.features(i, 11) = 7.0f;  // constant dimension: scaled to 0
    Pose15 p;
    for (int j = 0; j < kJointCount; ++j)
      p[j] = Eigen::Vector3d(f * 0.5 + 0.01 * rng.Normal(), j * 0.1, 2.0 + 0.01 * rng.Normal());
    t.poses.push_back(p);
  }
  return t;
}

TEST(Svm, DefaultPrototypeCount) {
  EXPECT_EQ(DefaultPrototypeCount(2), 2);
  EXPECT_EQ(DefaultPrototypeCount(100), 25);
  EXPECT_EQ(DefaultPrototypeCount(6560), 1500);
  EXPECT_EQ(DefaultPrototypeCount(100000), 1500);
}

TEST(Svm, LearnsPoseFamilies) {
  const Toy train = MakeToy(200, 1), test = MakeToy(40, 2);
  SvmOptions o;
  o.prototypes = 4;
  auto svm = SvmPoseEstimator::Train(train.features, train.poses, o);
  ASSERT_TRUE(svm.ok()) << svm.status().ToString();
  ASSERT_EQ(svm->prototypes().size(), 4u);
  EXPECT_EQ(svm->scale()[11], 0.0);
  auto est = svm->Estimate(test.features, 2);
  ASSERT_TRUE(est.ok());
  for (size_t i = 0; i < est->size(); ++i) {
    // the prototype of family f sits at x = 0.5 f
    EXPECT_NEAR((*est)[i][0].x(), 0.5 * test.family[i], 0.01) << "frame " << i;
    EXPECT_NEAR((*est)[i][5].y(), 0.5, 0.01);
  }
  // the libsvm text is libsvm's own format and rebuilds an identical classifier
  EXPECT_NE(svm->libsvm_model_text().find("svm_type c_svc"), std::string::npos);
  EXPECT_NE(svm->libsvm_model_text().find("kernel_type rbf"), std::string::npos);
  auto copy = SvmPoseEstimator::FromParts(svm->prototypes(), svm->offset(), svm->scale(),
                                          svm->libsvm_model_text());
  ASSERT_TRUE(copy.ok()) << copy.status().ToString();
  EXPECT_EQ(*copy->Classify(test.features, 1), *svm->Classify(test.features, 2));
}

TEST(Svm, DeterministicTraining) {
  const Toy train = MakeToy(120, 3);
  SvmOptions o;
  auto a = SvmPoseEstimator::Train(train.features, train.poses, o);
  auto b = SvmPoseEstimator::Train(train.features, train.poses, o);
  ASSERT_TRUE(a.ok() && b.ok());
  EXPECT_EQ(a->prototypes().size(), 30u);  // DefaultPrototypeCount(120)
  EXPECT_EQ(a->libsvm_model_text(), b->libsvm_model_text());
}

TEST(Svm, RejectsBadInput) {
  const Toy t = MakeToy(20, 4);
  SvmOptions o;
  o.prototypes = 21;
  EXPECT_FALSE(SvmPoseEstimator::Train(t.features, t.poses, o).ok());
  o.prototypes = 3;
  o.c = -1;
  auto s = SvmPoseEstimator::Train(t.features, t.poses, o);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.status().message().find("C <= 0"), std::string::npos) << s.status().message();
  EXPECT_FALSE(SvmPoseEstimator::Train(t.features.topRows(1), {t.poses[0]}, {}).ok());
  EXPECT_FALSE(SvmPoseEstimator::FromParts(t.poses, Eigen::VectorXd::Zero(12),
                                           Eigen::VectorXd::Zero(12), "not a model")
                   .ok());
  o.c = 10;
  auto svm = SvmPoseEstimator::Train(t.features, t.poses, o);
  ASSERT_TRUE(svm.ok());
  EXPECT_FALSE(svm->Estimate(FeatureMatrix::Zero(1, 5)).ok());
}

TEST(Svm, AMalformedLibsvmTextIsRefusedWithoutLibsvmPrinting) {
  const Toy t = MakeToy(40, 5);
  SvmOptions o;
  o.prototypes = 4;
  auto svm = SvmPoseEstimator::Train(t.features, t.poses, o);
  ASSERT_TRUE(svm.ok());
  const std::string good = svm->libsvm_model_text();
  auto with = [&](const std::string& from, const std::string& to) {
    std::string text = good;
    const size_t at = text.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    if (at != std::string::npos) text.replace(at, from.size(), to);
    return text;
  };
  const std::pair<std::string, std::string> cases[] = {
      {"not a model", "'not' is not a key"},
      {with("kernel_type rbf", "kernel_type nope"), "'kernel_type' must be one of"},
      {with("gamma ", "gamma x"), "'gamma' must be one number"},
      {with("nr_class 4", "nr_class 5"), "'rho' must hold 10 values (nr_class 5), found 6"},
      {with("label 0", "label zero"), "'label' holds 'zero', expected an integer"},
      {good.substr(0, good.find("\nSV\n") + 1), "no 'SV' line"},
      {with("\nSV\n", "\n"), "is not a key of a libsvm model"},
      {"svm_type c_svc\nrho 1\nSV\n", "'rho' comes before 'nr_class'"},
      {with("svm_type", "svm_\x1btype"), "line 1: holds the control byte 0x1b"}};
  for (const auto& [text, message] : cases) {
    ::testing::internal::CaptureStderr();
    auto loaded = SvmPoseEstimator::FromParts(svm->prototypes(), svm->offset(), svm->scale(), text);
    const std::string printed = ::testing::internal::GetCapturedStderr();
    ASSERT_FALSE(loaded.ok()) << message;
    EXPECT_NE(loaded.status().message().find(message), std::string::npos)
        << loaded.status().message();
    EXPECT_EQ(printed, "") << message;
  }
  // the text libsvm wrote passes, and libsvm reads it silently
  ::testing::internal::CaptureStderr();
  EXPECT_TRUE(
      SvmPoseEstimator::FromParts(svm->prototypes(), svm->offset(), svm->scale(), good).ok());
  EXPECT_EQ(::testing::internal::GetCapturedStderr(), "");
}

}  // namespace
}  // namespace posecast
