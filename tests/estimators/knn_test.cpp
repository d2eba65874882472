#include "posecast/estimators/knn.h"

#include <gtest/gtest.h>

#include "posecast/core/rng.h"

namespace posecast {
namespace {

FeatureMatrix RandomFeatures(int n, int d, uint64_t seed, double scale = 1.0) {
  Rng rng(seed);
  FeatureMatrix f(n, d);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < d; ++j) f(i, j) = static_cast<float>(scale * rng.Uniform());
  return f;
}

Pose15 ConstantPose(double v) {
  Pose15 p;
  for (int j = 0; j < kJointCount; ++j) p[j] = Eigen::Vector3d(v, 2 * v + j, -v);
  return p;
}

void ExpectSame(const std::vector<std::vector<Neighbour>>& a,
                const std::vector<std::vector<Neighbour>>& b) {
  ASSERT_EQ(a.size(), b.size());
  for (size_t q = 0; q < a.size(); ++q) {
    ASSERT_EQ(a[q].size(), b[q].size()) << "query " << q;
    for (size_t i = 0; i < a[q].size(); ++i) {
      EXPECT_EQ(a[q][i].index, b[q][i].index) << "query " << q << " rank " << i;
      EXPECT_EQ(a[q][i].distance_sq, b[q][i].distance_sq) << "query " << q << " rank " << i;
    }
  }
}

TEST(Knn, MatchesBruteForceOnRandomData) {
  const FeatureMatrix db = RandomFeatures(3000, 97, 1);
  const FeatureMatrix q = RandomFeatures(150, 97, 2);
  const auto ref = NearestNeighboursBruteForce(db, q, 5);
  for (int threads : {1, 2}) {
    KnnSearchOptions o;
    o.threads = threads;
    o.query_block = 32;  // several blocks, the last one partial
    o.database_chunk = 256;
    ExpectSame(NearestNeighbours(db, q, 5, o), ref);
  }
}

TEST(Knn, ExactWhenNeighboursAreNearlyTied) {
  // large offsets make ||q||^2 + ||f||^2 - 2 q.f lose precision in float: the exact re-scoring
  // must still find the same order as the double-precision reference
  FeatureMatrix db = RandomFeatures(500, 64, 3, 1e-3);
  db.array() += 100.0f;
  FeatureMatrix q = RandomFeatures(20, 64, 4, 1e-3);
  q.array() += 100.0f;
  ExpectSame(NearestNeighbours(db, q, 7), NearestNeighboursBruteForce(db, q, 7));
}

TEST(Knn, TiesGoToTheLowerIndex) {
  FeatureMatrix db(6, 2);
  db << 1, 0,  // 0
      0, 1,    // 1: same distance as 0 from the origin
      5, 5,    // 2
      1, 0,    // 3: duplicate of 0
      0, -1,   // 4
      -1, 0;   // 5
  FeatureMatrix q(1, 2);
  q << 0, 0;
  const auto r = NearestNeighbours(db, q, 4);
  ASSERT_EQ(r[0].size(), 4u);
  EXPECT_EQ(r[0][0].index, 0);
  EXPECT_EQ(r[0][1].index, 1);
  EXPECT_EQ(r[0][2].index, 3);
  EXPECT_EQ(r[0][3].index, 4);
  EXPECT_DOUBLE_EQ(r[0][3].distance_sq, 1.0);
}

TEST(Knn, KLargerThanDatabaseReturnsAll) {
  const FeatureMatrix db = RandomFeatures(3, 4, 5);
  const FeatureMatrix q = RandomFeatures(2, 4, 6);
  const auto r = NearestNeighbours(db, q, 10);
  EXPECT_EQ(r[0].size(), 3u);
  ExpectSame(r, NearestNeighboursBruteForce(db, q, 10));
}

TEST(KnnPoseEstimator, AveragesTheNearestPoses) {
  FeatureMatrix f(4, 1);
  f << 0, 1, 2, 10;
  std::vector<Pose15> poses = {ConstantPose(0), ConstantPose(1), ConstantPose(2), ConstantPose(10)};
  auto knn = KnnPoseEstimator::Train(f, poses, 2);
  ASSERT_TRUE(knn.ok()) << knn.status().ToString();
  FeatureMatrix q(2, 1);
  q << 0.4f, 9.0f;
  auto est = knn->Estimate(q);
  ASSERT_TRUE(est.ok());
  // 0.4 -> rows 0 and 1 (mean 0.5); 9 -> rows 3 and 2 (mean 6)
  EXPECT_NEAR((*est)[0][3].x(), 0.5, 1e-12);
  EXPECT_NEAR((*est)[0][3].y(), 2 * 0.5 + 3, 1e-12);
  EXPECT_NEAR((*est)[1][0].x(), 6.0, 1e-12);
  EXPECT_NEAR((*est)[1][14].z(), -6.0, 1e-12);
}

TEST(KnnPoseEstimator, RejectsBadInput) {
  FeatureMatrix f(2, 3);
  f.setZero();
  std::vector<Pose15> poses = {ConstantPose(0), ConstantPose(1)};
  EXPECT_FALSE(KnnPoseEstimator::Train(f, poses, 0).ok());
  EXPECT_FALSE(KnnPoseEstimator::Train(f, poses, 3).ok());
  EXPECT_FALSE(KnnPoseEstimator::Train(f, {ConstantPose(0)}, 1).ok());
  FeatureMatrix bad = f;
  bad(1, 2) = std::numeric_limits<float>::quiet_NaN();
  auto s = KnnPoseEstimator::Train(bad, poses, 1);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.status().message().find("row 1"), std::string::npos) << s.status().message();

  auto knn = KnnPoseEstimator::Train(f, poses, 1);
  ASSERT_TRUE(knn.ok());
  FeatureMatrix wrong(1, 4);
  wrong.setZero();
  auto e = knn->Estimate(wrong);
  ASSERT_FALSE(e.ok());
  EXPECT_NE(e.status().message().find("expects 3"), std::string::npos);
  FeatureMatrix nan_q(1, 3);
  nan_q << 0, std::numeric_limits<float>::infinity(), 0;
  EXPECT_FALSE(knn->Estimate(nan_q).ok());
}

}  // namespace
}  // namespace posecast
