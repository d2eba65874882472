// Action classification of the action-mixture model (dissertation Sec. 3.2.1, Eq. 3.6-3.9):
// bagging of CART classification trees that split one feature dimension at a time by the
// twoing criterion, grown until pure or a depth limit, pruned by cost complexity (weakest link)
// and the pruned tree chosen on a validation set. g_a(x) is the fraction of trees voting a.
//
// Written by hand: no Debian library offers CART with the twoing criterion. The split search
// scans each dimension in an order sorted once per tree and partitioned stably at every split,
// so a node costs O(rows x dimensions x classes) with no sorting below the root.
//
// Eq. (3.8) is a separation measure: the best split is the one of largest twoing value (as in
// Breiman et al.'s CART), although Sec. 3.2.1 says "minimizing"; the smallest value would pick
// the split that separates the actions least.
#pragma once

#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "posecast/core/status.h"
#include "posecast/estimators/pose.h"

namespace posecast {

/// Eq. (3.8) from class counts: |S<=| |S>| / (4 |S|^2) * (sum_i |L_i / |S<=| - R_i / |S>||)^2,
/// with L_i and R_i the (bootstrap-weighted) counts of class i on each side. 0 when a side is
/// empty.
double Twoing(const std::vector<double>& left_counts, const std::vector<double>& right_counts);

/// A split of one dimension: x[dim] <= threshold goes left.
struct CartSplit {
  int dim = -1;  ///< -1: no split separates the rows (every dimension constant)
  float threshold = 0;
  double twoing = 0;
};

struct CartTree {
  struct Node {
    int dim = -1;  ///< -1 for a leaf
    float threshold = 0;
    int left = -1, right = -1;
    int label = 0;        ///< majority class of the node's training rows
    double weight = 0;    ///< training rows (bootstrap-weighted)
    double errors = 0;    ///< weight - weight of the majority class
    bool pruned = false;  ///< cut to a leaf by pruning
    bool leaf() const { return dim < 0 || pruned; }
  };
  std::vector<Node> nodes;  ///< nodes[0] is the root
  int classes = 0;

  int Predict(const float* x) const;
  int LeafCount() const;
  /// Training errors of the (pruned) tree: the sum of its leaves' errors.
  double TrainingErrors() const;
};

struct CartOptions {
  int max_depth = 24;   ///< the root is depth 0
  double min_leaf = 1;  ///< each side of a split holds at least this much weight
  /// Dimensions a node's split search sees: 0 = every one (CART, the dissertation's bagging);
  /// m > 0 = m drawn at random per node without replacement (a random forest's subspace,
  /// posecast's variant), from `seed`; m < 0 = round(sqrt(D)).
  int features_per_split = 0;
  uint64_t seed = 0;
};

/// The best twoing split of `rows` (with multiplicities `weights`, one per row of x) of x
/// (N x D), labels in [0, classes). Ties go to the lower dimension, then the lower threshold.
CartSplit BestTwoingSplit(const Eigen::Ref<const FeatureMatrix>& x, const std::vector<int>& labels,
                          const std::vector<int>& rows, const std::vector<double>& weights,
                          int classes);

/// A tree grown on the rows with positive weight. Fails on mismatched sizes or labels.
StatusOr<CartTree> GrowCartTree(const Eigen::Ref<const FeatureMatrix>& x,
                                const std::vector<int>& labels, const std::vector<double>& weights,
                                int classes, const CartOptions& options = {});

/// Cost-complexity pruning (Eq. 3.9): starting from `tree`, repeatedly cuts the internal nodes of
/// smallest alpha = (errors as a leaf - errors of its subtree) / (its leaves - 1) to leaves, for
/// at most `max_steps` steps or until the root is a leaf. Returns every tree of the sequence,
/// the unpruned one first, and their alphas (0 for the first).
std::vector<CartTree> CostComplexitySequence(const CartTree& tree, int max_steps,
                                             std::vector<double>* alphas = nullptr);

struct BaggingOptions {
  int trees = 25;
  uint64_t seed = 2016;
  CartOptions cart;
  int max_prune_steps = 1000;
  int threads = 0;  ///< trees in parallel; 0 = DefaultThreadCount()
};

/// Bagged trees: tree b grows on bootstrap sample b (N rows drawn with replacement from its own
/// random stream), is pruned, and keeps the tree of its pruning sequence with the fewest errors
/// on its out-of-bag rows (the validation set of Sec. 3.2.1; ties go to the smaller tree).
/// The same seed gives the same trees on any thread count.
struct BaggedTrees {
  std::vector<CartTree> trees;
  int classes = 0;

  /// Eq. (3.6): g_a(x), the fraction of trees voting each class.
  Eigen::VectorXd Votes(const float* x) const;
  /// The class with most votes (ties go to the lower class).
  int Predict(const float* x) const;
};

StatusOr<BaggedTrees> TrainBaggedTrees(const Eigen::Ref<const FeatureMatrix>& x,
                                       const std::vector<int>& labels, int classes,
                                       const BaggingOptions& options = {});

}  // namespace posecast
