#include "posecast/estimators/cart.h"

#include <gtest/gtest.h>

#include <set>

#include "posecast/core/rng.h"

namespace posecast {
namespace {

TEST(Twoing, HandWorkedSplit) {
  // left {A, A}, right {A, B}: 2 * 2 / (4 * 4^2) * (|1 - 1/2| + |0 - 1/2|)^2 = 1/16
  EXPECT_DOUBLE_EQ(Twoing({2, 0}, {1, 1}), 1.0 / 16);
  // a perfect split of two equal classes: 1/4 * (1 + 1)^2 / 4 = 1/4
  EXPECT_DOUBLE_EQ(Twoing({3, 0}, {0, 3}), 0.25);
  // the same mix on both sides separates nothing
  EXPECT_DOUBLE_EQ(Twoing({1, 2, 3}, {2, 4, 6}), 0.0);
  EXPECT_DOUBLE_EQ(Twoing({0, 0}, {1, 1}), 0.0);
}

// the best split by evaluating Eq. (3.8) from scratch at every threshold between distinct values
CartSplit BruteForceSplit(const FeatureMatrix& x, const std::vector<int>& labels,
                          const std::vector<double>& w, int classes) {
  CartSplit best;
  for (int d = 0; d < x.cols(); ++d) {
    std::set<float> values;
    for (int r = 0; r < x.rows(); ++r)
      if (w[r] > 0) values.insert(x(r, d));
    for (auto it = values.begin(); std::next(it) != values.end(); ++it) {
      const float a = *it, b = *std::next(it);
      float t = a + (b - a) * 0.5f;
      if (!(t < b)) t = a;
      std::vector<double> left(classes, 0.0), right(classes, 0.0);
      for (int r = 0; r < x.rows(); ++r) (x(r, d) <= t ? left : right)[labels[r]] += w[r];
      const double v = Twoing(left, right);
      if (v > best.twoing) best = {d, t, v};
    }
  }
  return best;
}

TEST(BestTwoingSplit, MatchesBruteForceOnRandomData) {
  Rng rng(3);
  for (int trial = 0; trial < 40; ++trial) {
    const int n = 5 + static_cast<int>(rng.UniformInt(40)),
              dims = 1 + static_cast<int>(rng.UniformInt(6));
    const int classes = 2 + static_cast<int>(rng.UniformInt(4));
    FeatureMatrix x(n, dims);
    std::vector<int> labels(n), rows;
    std::vector<double> w(n, 0.0);
    for (int r = 0; r < n; ++r) {
      labels[r] = static_cast<int>(rng.UniformInt(classes));
      // coarse values so that ties occur
      for (int d = 0; d < dims; ++d) x(r, d) = static_cast<float>(rng.UniformInt(7)) * 0.5f;
      w[r] = static_cast<double>(rng.UniformInt(3));  // bootstrap-like multiplicities, some 0
      rows.push_back(r);
    }
    const CartSplit fast = BestTwoingSplit(x, labels, rows, w, classes);
    const CartSplit brute = BruteForceSplit(x, labels, w, classes);
    EXPECT_EQ(fast.dim, brute.dim) << "trial " << trial;
    EXPECT_EQ(fast.threshold, brute.threshold) << "trial " << trial;
    EXPECT_NEAR(fast.twoing, brute.twoing, 1e-12) << "trial " << trial;
  }
}

// three classes along dimension 1 of 3, the other dimensions noise
void Blobs(int n, uint64_t seed, double noise, FeatureMatrix* x, std::vector<int>* labels) {
  Rng rng(seed);
  x->resize(n, 3);
  labels->resize(n);
  for (int r = 0; r < n; ++r) {
    const int c = r % 3;
    (*labels)[r] = c;
    (*x)(r, 0) = static_cast<float>(rng.Normal());
    (*x)(r, 1) = static_cast<float>(2.0 * c + noise * rng.Normal());
    (*x)(r, 2) = static_cast<float>(rng.Normal());
  }
}

TEST(GrowCartTree, SeparatesSeparableClassesExactly) {
  FeatureMatrix x;
  std::vector<int> labels;
  Blobs(90, 1, 0.2, &x, &labels);
  auto tree = GrowCartTree(x, labels, std::vector<double>(90, 1.0), 3);
  ASSERT_TRUE(tree.ok()) << tree.status().ToString();
  EXPECT_EQ(tree->TrainingErrors(), 0.0);
  // two splits of dimension 1 suffice
  EXPECT_EQ(tree->LeafCount(), 3);
  EXPECT_EQ(tree->nodes[0].dim, 1);
  const float probe[3] = {5.f, 4.1f, -5.f};
  EXPECT_EQ(tree->Predict(probe), 2);
}

TEST(GrowCartTree, RespectsTheDepthLimitAndRejectsBadInput) {
  FeatureMatrix x;
  std::vector<int> labels;
  Blobs(90, 2, 1.5, &x, &labels);
  CartOptions o;
  o.max_depth = 1;
  auto tree = GrowCartTree(x, labels, std::vector<double>(90, 1.0), 3, o);
  ASSERT_TRUE(tree.ok());
  EXPECT_LE(tree->LeafCount(), 2);
  labels[4] = 3;
  EXPECT_FALSE(GrowCartTree(x, labels, std::vector<double>(90, 1.0), 3).ok());
  labels[4] = 1;
  EXPECT_FALSE(GrowCartTree(x, labels, std::vector<double>(89, 1.0), 3).ok());
  EXPECT_FALSE(GrowCartTree(x, labels, std::vector<double>(90, 0.0), 3).ok());
}

TEST(CostComplexitySequence, ShrinksToTheRootWithNonDecreasingAlpha) {
  FeatureMatrix x;
  std::vector<int> labels;
  Blobs(150, 4, 1.2, &x, &labels);  // overlapping classes: a deep, overfitted tree
  auto tree = GrowCartTree(x, labels, std::vector<double>(150, 1.0), 3);
  ASSERT_TRUE(tree.ok());
  ASSERT_GT(tree->LeafCount(), 10);
  std::vector<double> alphas;
  const auto seq = CostComplexitySequence(*tree, 10000, &alphas);
  ASSERT_GE(seq.size(), 3u);
  EXPECT_EQ(seq.back().LeafCount(), 1);
  for (size_t i = 1; i < seq.size(); ++i) {
    EXPECT_LT(seq[i].LeafCount(), seq[i - 1].LeafCount());
    EXPECT_GE(seq[i].TrainingErrors(), seq[i - 1].TrainingErrors());
    // Eq. (3.9) for the step: extra errors per leaf removed (several cuts of one alpha at once)
    const double alpha = (seq[i].TrainingErrors() - seq[i - 1].TrainingErrors()) /
                         (seq[i - 1].LeafCount() - seq[i].LeafCount());
    EXPECT_NEAR(alpha, alphas[i], 1e-9);
    if (i > 1) EXPECT_GE(alphas[i], alphas[i - 1] - 1e-12);
  }
  // the root-only tree votes the majority class
  EXPECT_EQ(seq.back().nodes[0].label, seq.back().Predict(&x(0, 0)));
}

TEST(BaggedTrees, ClassifiesHeldOutPointsAndIsDeterministic) {
  FeatureMatrix x, test;
  std::vector<int> labels, test_labels;
  Blobs(300, 5, 0.6, &x, &labels);
  Blobs(300, 6, 0.6, &test, &test_labels);
  BaggingOptions o;
  o.trees = 15;
  o.threads = 2;
  auto bag = TrainBaggedTrees(x, labels, 3, o);
  ASSERT_TRUE(bag.ok()) << bag.status().ToString();
  int right = 0;
  for (int r = 0; r < test.rows(); ++r) {
    const Eigen::VectorXd g = bag->Votes(&test(r, 0));
    EXPECT_NEAR(g.sum(), 1.0, 1e-12);
    right += bag->Predict(&test(r, 0)) == test_labels[r];
  }
  // the classes overlap a little (2 apart, sigma 0.6): the Bayes accuracy is about 90 %
  EXPECT_GT(right, 0.8 * test.rows());
  // one thread gives the same trees
  o.threads = 1;
  auto again = TrainBaggedTrees(x, labels, 3, o);
  ASSERT_TRUE(again.ok());
  for (int r = 0; r < test.rows(); ++r)
    EXPECT_EQ(bag->Votes(&test(r, 0)), again->Votes(&test(r, 0)));
  // pruning on the out-of-bag rows keeps trees smaller than fully grown ones
  auto full = GrowCartTree(x, labels, std::vector<double>(300, 1.0), 3);
  ASSERT_TRUE(full.ok());
  int pruned_leaves = 0;
  for (const CartTree& t : bag->trees) pruned_leaves += t.LeafCount();
  EXPECT_LT(pruned_leaves, o.trees * full->LeafCount());
}

TEST(BaggedTrees, RandomSubspaceSearchesOnlyItsDrawAndIsDeterministic) {
  // 3 informative columns among 40 noise columns: a split searching every column uses column
  // 1 (the only informative one); with one random column per node the trees must also use
  // noise columns, and all of them, the same on any thread count
  FeatureMatrix x3, test3;
  std::vector<int> labels, test_labels;
  Blobs(300, 5, 0.6, &x3, &labels);
  Blobs(300, 6, 0.6, &test3, &test_labels);
  Rng rng(3);
  FeatureMatrix x(300, 40), test(300, 40);
  for (int r = 0; r < 300; ++r)
    for (int c = 0; c < 40; ++c) {
      x(r, c) = c < 3 ? x3(r, c) : static_cast<float>(rng.Normal());
      test(r, c) = c < 3 ? test3(r, c) : static_cast<float>(rng.Normal());
    }
  BaggingOptions o;
  o.trees = 9;
  o.threads = 2;
  auto all = TrainBaggedTrees(x, labels, 3, o);
  o.cart.features_per_split = 40;  // every column: the same trees as 0
  auto every = TrainBaggedTrees(x, labels, 3, o);
  ASSERT_TRUE(all.ok() && every.ok());
  for (int r = 0; r < test.rows(); ++r)
    EXPECT_EQ(all->Votes(&test(r, 0)), every->Votes(&test(r, 0)));
  o.cart.features_per_split = 1;
  auto one = TrainBaggedTrees(x, labels, 3, o);
  o.threads = 1;
  auto one_again = TrainBaggedTrees(x, labels, 3, o);
  ASSERT_TRUE(one.ok() && one_again.ok());
  std::set<int> used;
  for (const CartTree& t : one->trees)
    for (const CartTree::Node& n : t.nodes)
      if (!n.leaf()) used.insert(n.dim);
  EXPECT_GT(used.size(), 5u);  // noise columns too
  for (int r = 0; r < test.rows(); ++r)
    EXPECT_EQ(one->Votes(&test(r, 0)), one_again->Votes(&test(r, 0)));
  // sqrt(40) ~ 6 columns per node still finds the informative one most of the time
  o.cart.features_per_split = -1;
  auto sqrt_d = TrainBaggedTrees(x, labels, 3, o);
  ASSERT_TRUE(sqrt_d.ok());
  int right = 0;
  for (int r = 0; r < test.rows(); ++r) right += sqrt_d->Predict(&test(r, 0)) == test_labels[r];
  EXPECT_GT(right, 0.75 * test.rows());
}

}  // namespace
}  // namespace posecast
