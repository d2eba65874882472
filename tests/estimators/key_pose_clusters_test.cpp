#include "posecast/estimators/key_pose_clusters.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <vector>

#include "posecast/core/rng.h"

namespace posecast {
namespace {

using Clusters = std::vector<std::vector<int>>;

Eigen::MatrixXd Rows(const std::vector<std::vector<double>>& rows) {
  Eigen::MatrixXd m(rows.size(), rows[0].size());
  for (size_t i = 0; i < rows.size(); ++i)
    for (size_t j = 0; j < rows[i].size(); ++j) m(i, j) = rows[i][j];
  return m;
}

Eigen::MatrixXd RandomPoints(uint64_t seed, int n, int dims) {
  Rng rng(seed);
  Eigen::MatrixXd m(n, dims);
  for (int i = 0; i < n; ++i)
    for (int d = 0; d < dims; ++d) m(i, d) = rng.Normal();
  return m;
}

// Reference values below were produced once with scipy 1.10.1 (Debian python3-scipy):
//   Z = scipy.cluster.hierarchy.linkage(points, method="single", metric="euclidean")
//   scipy.cluster.hierarchy.inconsistent(Z, d)[:, 3]   for d = 2 and d = 3
// printed with "%.17g".

// two triangles with tied distances 1 and 2, a far pair of duplicate points
const std::vector<std::vector<double>> kSetA = {{0, 0}, {1, 0}, {0, 2},  {5, 5},
                                                {5, 6}, {7, 5}, {20, 0}, {20, 0}};

// twelve points in 3-D: three groups of four, three and four points and an outlier
const std::vector<std::vector<double>> kSetC = {
    {0.3, 1.2, -0.5},  {0.9, 1.0, -0.2}, {2.5, -1.1, 0.4}, {2.2, -0.7, 0.9},
    {0.1, 1.9, -0.8},  {-3.0, 0.2, 1.1}, {-2.6, 0.5, 1.6}, {2.9, -1.4, 0.1},
    {-2.8, -0.1, 1.3}, {0.6, 1.5, -0.4}, {5.0, 5.0, 5.0},  {1.4, 0.3, 0.0}};

void ExpectMerges(const Linkage& l, const std::vector<Linkage::Merge>& want) {
  ASSERT_EQ(l.merges.size(), want.size());
  for (size_t i = 0; i < want.size(); ++i) {
    EXPECT_EQ(l.merges[i].a, want[i].a) << "merge " << i;
    EXPECT_EQ(l.merges[i].b, want[i].b) << "merge " << i;
    EXPECT_NEAR(l.merges[i].distance, want[i].distance, 1e-12) << "merge " << i;
    EXPECT_EQ(l.merges[i].size, want[i].size) << "merge " << i;
  }
}

void ExpectNear(const std::vector<double>& got, const std::vector<double>& want) {
  ASSERT_EQ(got.size(), want.size());
  for (size_t i = 0; i < want.size(); ++i) EXPECT_NEAR(got[i], want[i], 1e-12) << "merge " << i;
}

TEST(SingleLinkage, SetAMatchesScipyTiesIncluded) {
  auto l = SingleLinkage(Rows(kSetA));
  ASSERT_TRUE(l.ok()) << l.status().ToString();
  EXPECT_EQ(l->points, 8);
  // by hand: the duplicates at 0, the two unit edges in Prim order, then the edges of length 2,
  // the gap between the triangles (|(0,2)-(5,5)| = sqrt(34)), the far pair (|(7,5)-(20,0)|)
  ExpectMerges(*l, {{6, 7, 0, 2},
                    {0, 1, 1, 2},
                    {3, 4, 1, 2},
                    {2, 9, 2, 3},
                    {5, 10, 2, 3},
                    {11, 12, 5.8309518948453007, 6},
                    {8, 13, 13.928388277184119, 8}});
  EXPECT_DOUBLE_EQ(l->merges[5].distance, std::sqrt(34.0));
  EXPECT_DOUBLE_EQ(l->merges[6].distance, std::sqrt(194.0));
}

TEST(SingleLinkage, UnitGridIsScipysChain) {
  std::vector<std::vector<double>> grid;
  for (int y = 0; y < 3; ++y)
    for (int x = 0; x < 3; ++x) grid.push_back({double(x), double(y)});
  auto l = SingleLinkage(Rows(grid));
  ASSERT_TRUE(l.ok());
  ExpectMerges(*l, {{0, 1, 1, 2},
                    {2, 9, 1, 3},
                    {3, 10, 1, 4},
                    {4, 11, 1, 5},
                    {5, 12, 1, 6},
                    {6, 13, 1, 7},
                    {7, 14, 1, 8},
                    {8, 15, 1, 9}});
  const std::vector<double> c = InconsistencyCoefficients(*l);
  EXPECT_EQ(c, std::vector<double>(8, 0.0));  // equal distances: sigma 0, coefficient 0
}

TEST(SingleLinkage, SetCMatchesScipy) {
  auto l = SingleLinkage(Rows(kSetC));
  ASSERT_TRUE(l.ok());
  ExpectMerges(*l, {{5, 8, 0.41231056256176613, 2},
                    {0, 9, 0.43588989435406733, 2},
                    {2, 7, 0.58309518948452987, 2},
                    {1, 13, 0.61644140029689765, 3},
                    {6, 12, 0.69999999999999996, 3},
                    {3, 14, 0.70710678118654757, 3},
                    {4, 15, 0.75498344352707492, 4},
                    {11, 18, 0.88317608663278457, 5},
                    {17, 19, 1.565247584249853, 8},
                    {16, 20, 3.6482872693909401, 11},
                    {10, 21, 7.5591004755857032, 12}});
}

TEST(SingleLinkage, OnePointHasNoMerges) {
  auto l = SingleLinkage(Rows({{1, 2, 3}}));
  ASSERT_TRUE(l.ok());
  EXPECT_EQ(l->points, 1);
  EXPECT_TRUE(l->merges.empty());
  EXPECT_TRUE(InconsistencyCoefficients(*l).empty());
  auto c = SelectClusters(*l, {}, 0.5);
  ASSERT_TRUE(c.ok()) << c.status().ToString();
  EXPECT_EQ(*c, Clusters({{0}}));
}

TEST(SingleLinkage, RejectsBadInput) {
  auto empty = SingleLinkage(Eigen::MatrixXd(0, 45));
  ASSERT_FALSE(empty.ok());
  EXPECT_NE(empty.status().message().find("no points"), std::string::npos);

  Eigen::MatrixXd p = RandomPoints(1, 6, 3);
  p(3, 1) = std::numeric_limits<double>::quiet_NaN();
  auto nan = SingleLinkage(p);
  ASSERT_FALSE(nan.ok());
  EXPECT_EQ(nan.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(nan.status().message().find("point 3 has a non-finite value"), std::string::npos)
      << nan.status().message();

  p(3, 1) = 0;
  p(5, 2) = -std::numeric_limits<double>::infinity();
  auto inf = SingleLinkage(p);
  ASSERT_FALSE(inf.ok());
  EXPECT_NE(inf.status().message().find("point 5"), std::string::npos);

  p(5, 2) = 0;
  p(0, 0) = 1e300;  // finite, but its distances overflow
  EXPECT_FALSE(SingleLinkage(p).ok());
}

// the textbook O(n^3) agglomeration: merge the closest pair of clusters, the lowest pair on ties
struct BruteMerge {
  std::vector<int> a, b;  // sorted members
  double distance;
};

std::vector<BruteMerge> BruteForceSingleLinkage(const Eigen::MatrixXd& p) {
  const int n = static_cast<int>(p.rows());
  std::vector<std::vector<double>> d(n, std::vector<double>(n, 0));
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      double s = 0;
      for (int k = 0; k < p.cols(); ++k) s += (p(i, k) - p(j, k)) * (p(i, k) - p(j, k));
      d[i][j] = std::sqrt(s);
    }
  std::vector<std::vector<int>> members(n);
  for (int i = 0; i < n; ++i) members[i] = {i};
  std::vector<bool> alive(n, true);
  std::vector<BruteMerge> out;
  for (int step = 0; step + 1 < n; ++step) {
    int bi = -1, bj = -1;
    for (int i = 0; i < n; ++i)
      for (int j = i + 1; j < n; ++j)
        if (alive[i] && alive[j] && (bi < 0 || d[i][j] < d[bi][bj])) bi = i, bj = j;
    out.push_back({members[bi], members[bj], d[bi][bj]});
    for (int k = 0; k < n; ++k) d[bi][k] = d[k][bi] = std::min(d[bi][k], d[bj][k]);
    members[bi].insert(members[bi].end(), members[bj].begin(), members[bj].end());
    std::sort(members[bi].begin(), members[bi].end());
    alive[bj] = false;
  }
  return out;
}

std::vector<int> Members(const Linkage& l, int id) {
  if (id < l.points) return {id};
  std::vector<int> a = Members(l, l.merges[id - l.points].a);
  const std::vector<int> b = Members(l, l.merges[id - l.points].b);
  a.insert(a.end(), b.begin(), b.end());
  std::sort(a.begin(), a.end());
  return a;
}

TEST(SingleLinkage, AgreesWithBruteForceOnRandomSets) {
  for (int dims : {2, 5, 45}) {
    const Eigen::MatrixXd p = RandomPoints(100 + dims, 200, dims);
    auto l = SingleLinkage(p);
    ASSERT_TRUE(l.ok());
    const std::vector<BruteMerge> want = BruteForceSingleLinkage(p);
    ASSERT_EQ(l->merges.size(), want.size());
    for (size_t i = 0; i < want.size(); ++i) {
      const Linkage::Merge& m = l->merges[i];
      EXPECT_NEAR(m.distance, want[i].distance, 1e-12) << dims << "-D merge " << i;
      // random points have no ties: the same two clusters merge at every step
      std::vector<int> a = Members(*l, m.a), b = Members(*l, m.b);
      if (a.front() > b.front()) std::swap(a, b);
      std::vector<int> wa = want[i].a, wb = want[i].b;
      if (wa.front() > wb.front()) std::swap(wa, wb);
      EXPECT_EQ(a, wa) << dims << "-D merge " << i;
      EXPECT_EQ(b, wb) << dims << "-D merge " << i;
      EXPECT_EQ(m.size, static_cast<int>(a.size() + b.size()));
      EXPECT_LT(m.a, m.b);
    }
  }
}

TEST(SingleLinkage, SameBytesOnAnyThreadCount) {
  // 45-D points on a coarse grid with duplicates: many tied distances, several chunks per step
  Rng rng(5);
  Eigen::MatrixXd p(2500, 45);
  for (int i = 0; i < p.rows(); ++i)
    for (int d = 0; d < p.cols(); ++d) p(i, d) = static_cast<double>(rng.UniformInt(3));
  for (int i = 0; i < 100; ++i) p.row(2400 + i) = p.row(7 * i);
  auto one = SingleLinkage(p, 1);
  ASSERT_TRUE(one.ok());
  for (int threads : {2, 3, 0}) {
    auto other = SingleLinkage(p, threads);
    ASSERT_TRUE(other.ok());
    ASSERT_EQ(other->merges.size(), one->merges.size());
    for (size_t i = 0; i < one->merges.size(); ++i) {
      const Linkage::Merge &x = one->merges[i], &y = other->merges[i];
      ASSERT_TRUE(x.a == y.a && x.b == y.b && x.size == y.size &&
                  std::memcmp(&x.distance, &y.distance, sizeof(double)) == 0)
          << threads << " threads, merge " << i;
    }
  }
  // the 100 duplicate pairs merge first, at distance 0
  for (int i = 0; i < 100; ++i) EXPECT_EQ(one->merges[i].distance, 0.0) << i;
  EXPECT_GT(one->merges[100].distance, 0.0);
}

TEST(InconsistencyCoefficients, MatchScipy) {
  auto a = SingleLinkage(Rows(kSetA));
  ASSERT_TRUE(a.ok());
  // by hand at depth 2: two points give 0; one non-singleton child 1/sqrt(2); {2, 2, sqrt(34)}
  // gives 2/sqrt(3)
  ExpectNear(InconsistencyCoefficients(*a), {0, 0, 0, 0.70710678118654746, 0.70710678118654746,
                                             1.1547005383792517, 1.0496193754712573});
  EXPECT_NEAR(InconsistencyCoefficients(*a)[5], 2 / std::sqrt(3.0), 1e-15);
  ExpectNear(InconsistencyCoefficients(*a, 3), {0, 0, 0, 0.70710678118654746, 0.70710678118654746,
                                                1.7320714239439243, 1.6541740349046146});

  auto c = SingleLinkage(Rows(kSetC));
  ASSERT_TRUE(c.ok());
  ExpectNear(
      InconsistencyCoefficients(*c),
      {0, 0, 0, 0.7071067811865499, 0.70710678118654613, 0.70710678118655013, 0.70710678118655268,
       0.70710678118654757, 1.1327107442790272, 1.1066508934730084, 0.70710678118654702});
  ExpectNear(
      InconsistencyCoefficients(*c, 3),
      {0, 0, 0, 0.7071067811865499, 0.70710678118654613, 0.70710678118655013, 0.95336578413210227,
       0.98681897591222345, 1.7188214141475859, 1.9332975418193599, 1.3715132055073407});
  // depth 1: the link alone, sigma 0 everywhere
  EXPECT_EQ(InconsistencyCoefficients(*c, 1), std::vector<double>(11, 0.0));
}

TEST(InconsistencyCoefficients, DepthTwoBoundedByTwoOverRootThree) {
  const Eigen::MatrixXd p = RandomPoints(9, 300, 45);
  auto l = SingleLinkage(p);
  ASSERT_TRUE(l.ok());
  double hi = 0;
  for (double c : InconsistencyCoefficients(*l)) {
    EXPECT_GE(c, 0.0);
    EXPECT_LE(c, 2 / std::sqrt(3.0) + 1e-12);
    hi = std::max(hi, c);
  }
  EXPECT_GT(hi, 1.0);
}

TEST(SelectClusters, SetAAtSeveralThresholds) {
  const Eigen::MatrixXd p = Rows(kSetA);
  auto l = SingleLinkage(p);
  ASSERT_TRUE(l.ok());
  const std::vector<double> c = InconsistencyCoefficients(*l);
  auto at = [&](double threshold) {
    auto r = SelectClusters(*l, c, threshold);
    EXPECT_TRUE(r.ok()) << r.status().ToString();
    return r.ok() ? *r : Clusters();
  };
  // the root (1.0496) is selected from its own coefficient up
  EXPECT_EQ(at(1e9), Clusters({{0, 1, 2, 3, 4, 5, 6, 7}}));
  EXPECT_EQ(at(1.05), Clusters({{0, 1, 2, 3, 4, 5, 6, 7}}));
  // below it: the duplicates (0), the triangles' link (2/sqrt(3)) is split into the triangles
  EXPECT_EQ(at(1.0), Clusters({{0, 1, 2}, {3, 4, 5}, {6, 7}}));
  EXPECT_EQ(at(0.71), Clusters({{0, 1, 2}, {3, 4, 5}, {6, 7}}));
  // below 1/sqrt(2) the triangles split; their unit pairs and the duplicates have coefficient 0
  EXPECT_EQ(at(0.7), Clusters({{0, 1}, {2}, {3, 4}, {5}, {6, 7}}));
  EXPECT_EQ(at(0.0), Clusters({{0, 1}, {2}, {3, 4}, {5}, {6, 7}}));

  auto protos = ClusterPrototypes(p, at(1.0));
  ASSERT_TRUE(protos.ok());
  ASSERT_EQ(protos->rows(), 3);
  EXPECT_NEAR((*protos)(0, 0), 1.0 / 3, 1e-15);
  EXPECT_NEAR((*protos)(0, 1), 2.0 / 3, 1e-15);
  EXPECT_NEAR((*protos)(1, 0), 17.0 / 3, 1e-15);
  EXPECT_NEAR((*protos)(1, 1), 16.0 / 3, 1e-15);
  EXPECT_EQ((*protos)(2, 0), 20.0);
  EXPECT_EQ((*protos)(2, 1), 0.0);
}

TEST(SelectClusters, ThresholdZeroStillMergesEqualDistances) {
  std::vector<std::vector<double>> grid;
  for (int y = 0; y < 3; ++y)
    for (int x = 0; x < 3; ++x) grid.push_back({double(x), double(y)});
  auto l = SingleLinkage(Rows(grid));
  ASSERT_TRUE(l.ok());
  auto r = SelectClusters(*l, InconsistencyCoefficients(*l), 0.0);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(*r, Clusters({{0, 1, 2, 3, 4, 5, 6, 7, 8}}));
}

bool IsUnionOf(const std::vector<int>& coarse, const Clusters& fine) {
  std::vector<int> covered;
  for (const std::vector<int>& f : fine) {
    const bool inside = std::includes(coarse.begin(), coarse.end(), f.begin(), f.end());
    const bool apart = std::none_of(f.begin(), f.end(), [&](int i) {
      return std::binary_search(coarse.begin(), coarse.end(), i);
    });
    if (!inside && !apart) return false;
    if (inside) covered.insert(covered.end(), f.begin(), f.end());
  }
  std::sort(covered.begin(), covered.end());
  return covered == coarse;
}

TEST(SelectClusters, RandomPosesPartitionCoarseningWithThreshold) {
  const int n = 400;
  const Eigen::MatrixXd p = RandomPoints(11, n, 45);
  auto l = SingleLinkage(p);
  ASSERT_TRUE(l.ok());
  const std::vector<double> c = InconsistencyCoefficients(*l);
  Clusters previous;
  size_t previous_count = n + 1;
  for (double threshold : {0.0, 0.3, 0.6, 0.8, 1.0, 1.1, 1.2}) {
    auto r = SelectClusters(*l, c, threshold);
    ASSERT_TRUE(r.ok());
    // a partition of 0..n-1, clusters sorted and ordered by their first point
    std::vector<int> all;
    for (size_t h = 0; h < r->size(); ++h) {
      ASSERT_TRUE(std::is_sorted((*r)[h].begin(), (*r)[h].end()));
      if (h > 0) {
        EXPECT_LT((*r)[h - 1][0], (*r)[h][0]);
      }
      all.insert(all.end(), (*r)[h].begin(), (*r)[h].end());
    }
    std::sort(all.begin(), all.end());
    ASSERT_EQ(all.size(), static_cast<size_t>(n));
    for (int i = 0; i < n; ++i) ASSERT_EQ(all[i], i);
    // a larger threshold only joins the clusters of a smaller one
    EXPECT_LE(r->size(), previous_count) << threshold;
    for (const std::vector<int>& coarse : *r) {
      if (!previous.empty()) {
        EXPECT_TRUE(IsUnionOf(coarse, previous));
      }
    }
    previous = *r;
    previous_count = r->size();

    auto protos = ClusterPrototypes(p, *r);
    ASSERT_TRUE(protos.ok());
    ASSERT_EQ(protos->rows(), static_cast<Eigen::Index>(r->size()));
    const std::vector<int>& big = *std::max_element(
        r->begin(), r->end(), [](const auto& u, const auto& v) { return u.size() < v.size(); });
    const size_t h = std::find(r->begin(), r->end(), big) - r->begin();
    Eigen::VectorXd mean = Eigen::VectorXd::Zero(45);
    for (int i : big) mean += p.row(i).transpose();
    mean /= static_cast<double>(big.size());
    EXPECT_LT((protos->row(h).transpose() - mean).norm(), 1e-12);
  }
  // 2/sqrt(3) bounds every depth-2 coefficient: one cluster, its prototype the mean of all
  EXPECT_EQ(previous.size(), 1u);
  auto protos = ClusterPrototypes(p, previous);
  ASSERT_TRUE(protos.ok());
  EXPECT_LT((protos->row(0) - p.colwise().mean()).norm(), 1e-12);
}

TEST(SelectClusters, RejectsBadInput) {
  auto l = SingleLinkage(Rows(kSetA));
  ASSERT_TRUE(l.ok());
  const std::vector<double> c = InconsistencyCoefficients(*l);
  auto negative = SelectClusters(*l, c, -0.1);
  ASSERT_FALSE(negative.ok());
  EXPECT_NE(negative.status().message().find("'threshold' must be >= 0"), std::string::npos);
  EXPECT_FALSE(SelectClusters(*l, c, std::numeric_limits<double>::quiet_NaN()).ok());
  auto short_c = SelectClusters(*l, {0, 0}, 0.5);
  ASSERT_FALSE(short_c.ok());
  EXPECT_NE(short_c.status().message().find("expected 7 coefficients, got 2"), std::string::npos);

  Linkage twice = *l;
  twice.merges[4].a = 6;  // point 6 is already in cluster 8
  auto bad = SelectClusters(twice, c, 0.5);
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.status().message().find("merge 4"), std::string::npos) << bad.status().message();

  const Eigen::MatrixXd p = Rows(kSetA);
  EXPECT_FALSE(ClusterPrototypes(p, {{0, 8}}).ok());
  EXPECT_FALSE(ClusterPrototypes(p, {{}}).ok());
}

}  // namespace
}  // namespace posecast
