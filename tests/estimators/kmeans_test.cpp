#include "posecast/estimators/kmeans.h"

#include <gtest/gtest.h>

#include <set>

#include "posecast/core/rng.h"

namespace posecast {
namespace {

// three well separated blobs of 40 points each in 5-D
PointMatrix Blobs(uint64_t seed) {
  Rng rng(seed);
  PointMatrix p(120, 5);
  for (int i = 0; i < 120; ++i)
    for (int d = 0; d < 5; ++d) p(i, d) = 10.0 * (i % 3) + 0.1 * rng.Normal();
  return p;
}

TEST(KMeans, RecoversSeparatedBlobs) {
  const PointMatrix p = Blobs(7);
  auto r = KMeans(p, 3);
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  EXPECT_TRUE(r->converged);
  // points of one blob share a cluster, different blobs have different clusters
  std::set<int> labels;
  for (int b = 0; b < 3; ++b) {
    const int label = r->assignment[b];
    labels.insert(label);
    for (int i = b; i < 120; i += 3) EXPECT_EQ(r->assignment[i], label) << "point " << i;
    EXPECT_EQ(r->counts[label], 40);
    EXPECT_NEAR(r->centres(label, 0), 10.0 * b, 0.1);
  }
  EXPECT_EQ(labels.size(), 3u);
  EXPECT_LT(r->inertia, 120 * 5 * 0.02);
}

TEST(KMeans, SameSeedSameBytesOnAnyThreadCount) {
  Rng rng(3);
  PointMatrix p(500, 45);
  for (int i = 0; i < p.rows(); ++i)
    for (int d = 0; d < p.cols(); ++d) p(i, d) = rng.Uniform();
  KMeansOptions o1, o2;
  o1.threads = 1;
  o2.threads = 2;
  auto a = KMeans(p, 25, o1), b = KMeans(p, 25, o2);
  ASSERT_TRUE(a.ok() && b.ok());
  EXPECT_EQ(a->assignment, b->assignment);
  EXPECT_EQ(0,
            std::memcmp(a->centres.data(), b->centres.data(), sizeof(double) * a->centres.size()));
  KMeansOptions o3;
  o3.seed = 99;
  auto c = KMeans(p, 25, o3);
  ASSERT_TRUE(c.ok());
  EXPECT_NE(a->assignment, c->assignment);
}

TEST(KMeans, HandlesDuplicatesAndBadInput) {
  PointMatrix same = PointMatrix::Ones(10, 3);
  auto r = KMeans(same, 4);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r->inertia, 0.0);
  EXPECT_FALSE(KMeans(same, 0).ok());
  EXPECT_FALSE(KMeans(same, 11).ok());
  same(2, 1) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(KMeans(same, 2).ok());
}

}  // namespace
}  // namespace posecast
