#include "posecast/estimators/cart.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <string>

#include "posecast/core/parallel.h"
#include "posecast/core/rng.h"

namespace posecast {
namespace {

// every dimension's row order by value (ties by row), over all rows of x: D x N
std::vector<int> PresortAll(const Eigen::Ref<const FeatureMatrix>& x, int threads) {
  const int n = static_cast<int>(x.rows()), d = static_cast<int>(x.cols());
  std::vector<int> order(static_cast<size_t>(n) * d);
  ParallelFor(
      static_cast<size_t>(d),
      [&](size_t d0, size_t d1) {
        for (size_t j = d0; j < d1; ++j) {
          int* o = order.data() + j * n;
          std::iota(o, o + n, 0);
          std::stable_sort(o, o + n, [&](int a, int b) { return x(a, j) < x(b, j); });
        }
      },
      threads, 16);
  return order;
}

// grows one tree on the rows of positive weight: for each dimension the rows sorted by value,
// with the values beside them; a node owns the segment [begin, end) of every dimension
class Grower {
 public:
  Grower(const Eigen::Ref<const FeatureMatrix>& x, const std::vector<int>& labels,
         const std::vector<double>& weights, int classes, const CartOptions& options,
         const std::vector<int>& presorted)
      : x_(x),
        labels_(labels),
        weights_(weights),
        classes_(classes),
        options_(options),
        rng_(options.seed) {
    const int n_all = static_cast<int>(x.rows());
    dims_ = static_cast<int>(x.cols());
    candidates_.resize(static_cast<size_t>(dims_));
    for (int d = 0; d < dims_; ++d) candidates_[d] = d;
    for (int r = 0; r < n_all; ++r) n_ += weights[r] > 0;
    order_.resize(static_cast<size_t>(n_) * dims_);
    values_.resize(order_.size());
    for (int d = 0; d < dims_; ++d) {
      const int* src = presorted.data() + static_cast<size_t>(d) * n_all;
      size_t k = static_cast<size_t>(d) * n_;
      for (int q = 0; q < n_all; ++q) {
        const int r = src[q];
        if (!(weights[r] > 0)) continue;
        order_[k] = r;
        values_[k++] = x(r, d);
      }
    }
    go_left_.assign(static_cast<size_t>(n_all), 0);
    scratch_order_.resize(static_cast<size_t>(n_));
    scratch_values_.resize(static_cast<size_t>(n_));
  }

  int rows() const { return n_; }

  // the number of dimensions a node's split search draws (all when m <= 0 or m >= D)
  int SubspaceSize() const {
    const int m = options_.features_per_split < 0
                      ? static_cast<int>(std::lround(std::sqrt(static_cast<double>(dims_))))
                      : options_.features_per_split;
    return m <= 0 || m >= dims_ ? dims_ : m;
  }

  // candidates_[i] becomes a dimension drawn at random from candidates_[i, D) (a partial
  // Fisher-Yates shuffle: candidates_ stays a permutation of every dimension)
  void Draw(int i) {
    const int j = i + static_cast<int>(rng_.UniformInt(static_cast<uint64_t>(dims_ - i)));
    std::swap(candidates_[i], candidates_[j]);
  }

  CartSplit FindSplit(int begin, int end) {
    std::vector<double> total(classes_, 0.0), left(classes_), right(classes_);
    double n = 0;
    for (int k = begin; k < end; ++k) {
      const int r = order_[k];
      total[labels_[r]] += weights_[r];
      n += weights_[r];
    }
    CartSplit best;
    const auto search = [&](int d) {
      const size_t base = static_cast<size_t>(d) * n_;
      std::fill(left.begin(), left.end(), 0.0);
      double n_left = 0;
      for (int k = begin; k + 1 < end; ++k) {
        const int r = order_[base + k];
        left[labels_[r]] += weights_[r];
        n_left += weights_[r];
        const float a = values_[base + k], b = values_[base + k + 1];
        if (!(a < b)) continue;
        if (n_left < options_.min_leaf || n - n_left < options_.min_leaf) continue;
        for (int c = 0; c < classes_; ++c) right[c] = total[c] - left[c];
        const double t = Twoing(left, right);
        if (t > best.twoing) {
          float mid = a + (b - a) * 0.5f;
          if (!(mid < b)) mid = a;
          best = {d, mid, t};
        }
      }
    };
    const int m = SubspaceSize();
    if (m == dims_) {
      for (int d = 0; d < dims_; ++d) search(d);
      return best;
    }
    // m dimensions at random, searched in ascending order (ties go to the lower dimension);
    // when none of them splits the node, further random dimensions one at a time until one
    // does, so that a node stops only when no dimension can split it
    for (int i = 0; i < m; ++i) Draw(i);
    std::sort(candidates_.begin(), candidates_.begin() + m);
    for (int i = 0; i < m; ++i) search(candidates_[i]);
    for (int i = m; best.dim < 0 && i < dims_; ++i) {
      Draw(i);
      search(candidates_[i]);
    }
    return best;
  }

  // stable partition of every dimension's segment by the split; returns the first right index
  int Partition(int begin, int end, const CartSplit& split) {
    const size_t base = static_cast<size_t>(split.dim) * n_;
    int mid = begin;
    for (int k = begin; k < end; ++k) {
      const bool left = values_[base + k] <= split.threshold;
      go_left_[order_[base + k]] = left;
      mid += left;
    }
    for (int d = 0; d < dims_; ++d) {
      int* o = order_.data() + static_cast<size_t>(d) * n_;
      float* v = values_.data() + static_cast<size_t>(d) * n_;
      int l = begin, r = 0;
      for (int k = begin; k < end; ++k) {
        if (go_left_[o[k]]) {
          o[l] = o[k], v[l] = v[k], ++l;
        } else {
          scratch_order_[r] = o[k], scratch_values_[r] = v[k], ++r;
        }
      }
      std::copy(scratch_order_.begin(), scratch_order_.begin() + r, o + l);
      std::copy(scratch_values_.begin(), scratch_values_.begin() + r, v + l);
    }
    return mid;
  }

  int Grow(int begin, int end, int depth, CartTree* tree) {
    const int id = static_cast<int>(tree->nodes.size());
    tree->nodes.emplace_back();
    std::vector<double> counts(classes_, 0.0);
    double weight = 0;
    for (int k = begin; k < end; ++k) {
      counts[labels_[order_[k]]] += weights_[order_[k]];
      weight += weights_[order_[k]];
    }
    const int label = static_cast<int>(std::max_element(counts.begin(), counts.end()) -
                                       counts.begin());  // first maximum: the lower class
    CartTree::Node node;
    node.label = label;
    node.weight = weight;
    node.errors = weight - counts[label];
    tree->nodes[id] = node;
    if (node.errors <= 0 || depth >= options_.max_depth || end - begin < 2) return id;
    const CartSplit split = FindSplit(begin, end);
    if (split.dim < 0 || !(split.twoing > 0)) return id;
    const int mid = Partition(begin, end, split);
    const int left = Grow(begin, mid, depth + 1, tree);
    const int right = Grow(mid, end, depth + 1, tree);
    CartTree::Node& n = tree->nodes[id];
    n.dim = split.dim;
    n.threshold = split.threshold;
    n.left = left;
    n.right = right;
    return id;
  }

 private:
  const Eigen::Ref<const FeatureMatrix>& x_;
  const std::vector<int>& labels_;
  const std::vector<double>& weights_;
  const int classes_;
  const CartOptions options_;
  int dims_ = 0, n_ = 0;
  Rng rng_;
  std::vector<int> candidates_;
  std::vector<int> order_;
  std::vector<float> values_;
  std::vector<char> go_left_;
  std::vector<int> scratch_order_;
  std::vector<float> scratch_values_;
};

Status CheckInput(const Eigen::Ref<const FeatureMatrix>& x, const std::vector<int>& labels,
                  int classes) {
  if (x.rows() == 0) return InvalidArgumentError("CART: no training rows");
  if (labels.size() != static_cast<size_t>(x.rows()))
    return InvalidArgumentError("CART: " + std::to_string(labels.size()) + " labels for " +
                                std::to_string(x.rows()) + " rows");
  if (classes < 1) return InvalidArgumentError("CART: 'classes' must be at least 1");
  for (size_t i = 0; i < labels.size(); ++i)
    if (labels[i] < 0 || labels[i] >= classes)
      return InvalidArgumentError("CART: label " + std::to_string(labels[i]) + " of row " +
                                  std::to_string(i) + " is not in [0, " + std::to_string(classes) +
                                  ")");
  if (!x.allFinite()) return InvalidArgumentError("CART: a feature value is not finite");
  return Status::Ok();
}

StatusOr<CartTree> GrowWith(const Eigen::Ref<const FeatureMatrix>& x,
                            const std::vector<int>& labels, const std::vector<double>& weights,
                            int classes, const CartOptions& options,
                            const std::vector<int>& presorted) {
  Grower grower(x, labels, weights, classes, options, presorted);
  if (grower.rows() == 0) return InvalidArgumentError("CART: no row has a positive weight");
  CartTree tree;
  tree.classes = classes;
  grower.Grow(0, grower.rows(), 0, &tree);
  return tree;
}

// post-order over the unpruned part below `id`: its leaves and their errors
void SubtreeStats(const CartTree& t, int id, std::vector<int>* leaves, std::vector<double>* errs) {
  const CartTree::Node& n = t.nodes[id];
  if (n.leaf()) {
    (*leaves)[id] = 1;
    (*errs)[id] = n.errors;
    return;
  }
  SubtreeStats(t, n.left, leaves, errs);
  SubtreeStats(t, n.right, leaves, errs);
  (*leaves)[id] = (*leaves)[n.left] + (*leaves)[n.right];
  (*errs)[id] = (*errs)[n.left] + (*errs)[n.right];
}

}  // namespace

double Twoing(const std::vector<double>& left, const std::vector<double>& right) {
  double nl = 0, nr = 0;
  for (double v : left) nl += v;
  for (double v : right) nr += v;
  if (!(nl > 0) || !(nr > 0)) return 0.0;
  double s = 0;
  for (size_t i = 0; i < left.size(); ++i) s += std::abs(left[i] / nl - right[i] / nr);
  const double n = nl + nr;
  return nl * nr / (4 * n * n) * s * s;
}

int CartTree::Predict(const float* x) const {
  int id = 0;
  while (!nodes[id].leaf())
    id = x[nodes[id].dim] <= nodes[id].threshold ? nodes[id].left : nodes[id].right;
  return nodes[id].label;
}

int CartTree::LeafCount() const {
  std::vector<int> leaves(nodes.size());
  std::vector<double> errs(nodes.size());
  SubtreeStats(*this, 0, &leaves, &errs);
  return leaves[0];
}

double CartTree::TrainingErrors() const {
  std::vector<int> leaves(nodes.size());
  std::vector<double> errs(nodes.size());
  SubtreeStats(*this, 0, &leaves, &errs);
  return errs[0];
}

CartSplit BestTwoingSplit(const Eigen::Ref<const FeatureMatrix>& x, const std::vector<int>& labels,
                          const std::vector<int>& rows, const std::vector<double>& weights,
                          int classes) {
  std::vector<double> w(static_cast<size_t>(x.rows()), 0.0);
  for (int r : rows) w[r] = weights[r];
  Grower grower(x, labels, w, classes, CartOptions{}, PresortAll(x, 1));
  return grower.FindSplit(0, grower.rows());
}

StatusOr<CartTree> GrowCartTree(const Eigen::Ref<const FeatureMatrix>& x,
                                const std::vector<int>& labels, const std::vector<double>& weights,
                                int classes, const CartOptions& options) {
  POSECAST_RETURN_IF_ERROR(CheckInput(x, labels, classes));
  if (weights.size() != labels.size())
    return InvalidArgumentError("CART: " + std::to_string(weights.size()) + " weights for " +
                                std::to_string(labels.size()) + " rows");
  return GrowWith(x, labels, weights, classes, options, PresortAll(x, 0));
}

std::vector<CartTree> CostComplexitySequence(const CartTree& tree, int max_steps,
                                             std::vector<double>* alphas) {
  std::vector<CartTree> sequence = {tree};
  if (alphas) alphas->assign(1, 0.0);
  CartTree t = tree;
  std::vector<int> leaves(t.nodes.size());
  std::vector<double> errs(t.nodes.size());
  for (int step = 0; step < max_steps && !t.nodes[0].leaf(); ++step) {
    SubtreeStats(t, 0, &leaves, &errs);
    // alpha of every internal node of the current tree (pruned subtrees are skipped: a pruned
    // node is a leaf, and nodes below it are never reached from the root)
    std::vector<std::pair<int, double>> internal;
    std::vector<int> stack = {0};
    double best = std::numeric_limits<double>::infinity();
    while (!stack.empty()) {
      const int id = stack.back();
      stack.pop_back();
      const CartTree::Node& n = t.nodes[id];
      if (n.leaf()) continue;
      const double alpha = (n.errors - errs[id]) / (leaves[id] - 1);
      internal.push_back({id, alpha});
      best = std::min(best, alpha);
      stack.push_back(n.left);
      stack.push_back(n.right);
    }
    // every node of the smallest alpha becomes a leaf (Breiman's weakest-link cutting)
    const double tol = 1e-12 * std::max(1.0, std::abs(best));
    for (const auto& [id, alpha] : internal)
      if (alpha <= best + tol) t.nodes[id].pruned = true;
    sequence.push_back(t);
    if (alphas) alphas->push_back(best);
  }
  return sequence;
}

Eigen::VectorXd BaggedTrees::Votes(const float* x) const {
  Eigen::VectorXd g = Eigen::VectorXd::Zero(classes);
  if (trees.empty()) return g;
  for (const CartTree& t : trees) g(t.Predict(x)) += 1.0;
  return g / static_cast<double>(trees.size());
}

int BaggedTrees::Predict(const float* x) const {
  const Eigen::VectorXd g = Votes(x);
  Eigen::Index best = 0;
  for (Eigen::Index c = 1; c < g.size(); ++c)
    if (g(c) > g(best)) best = c;
  return static_cast<int>(best);
}

StatusOr<BaggedTrees> TrainBaggedTrees(const Eigen::Ref<const FeatureMatrix>& x,
                                       const std::vector<int>& labels, int classes,
                                       const BaggingOptions& options) {
  POSECAST_RETURN_IF_ERROR(CheckInput(x, labels, classes));
  if (options.trees < 1) return InvalidArgumentError("bagging: 'trees' must be at least 1");
  const std::vector<int> presorted = PresortAll(x, options.threads);
  const int n = static_cast<int>(x.rows());
  BaggedTrees bag;
  bag.classes = classes;
  bag.trees.resize(options.trees);
  std::vector<Status> status(options.trees);
  ParallelFor(
      static_cast<size_t>(options.trees),
      [&](size_t b0, size_t b1) {
        for (size_t b = b0; b < b1; ++b) {
          // bootstrap sample b from its own stream: the trees do not depend on the schedule
          Rng rng = Rng::Stream(options.seed, b);
          std::vector<double> w(static_cast<size_t>(n), 0.0);
          for (int i = 0; i < n; ++i) w[rng.UniformInt(n)] += 1.0;
          CartOptions co = options.cart;
          co.seed = rng.NextU64();  // the subspace draws, when features_per_split is set
          StatusOr<CartTree> grown = GrowWith(x, labels, w, classes, co, presorted);
          if (!grown.ok()) {
            status[b] = grown.status();
            continue;
          }
          const std::vector<CartTree> sequence =
              CostComplexitySequence(*grown, options.max_prune_steps);
          // the out-of-bag rows choose the pruned tree (ties go to the smaller tree); without
          // any, the unpruned tree is kept
          const bool has_oob = std::find(w.begin(), w.end(), 0.0) != w.end();
          size_t chosen = 0;
          int chosen_errors = std::numeric_limits<int>::max();
          for (size_t s = 0; has_oob && s < sequence.size(); ++s) {
            int errors = 0;
            for (int i = 0; i < n; ++i)
              if (w[i] == 0 && sequence[s].Predict(x.data() + static_cast<size_t>(i) *
                                                                  x.outerStride()) != labels[i])
                ++errors;
            if (errors <= chosen_errors) chosen = s, chosen_errors = errors;
          }
          bag.trees[b] = sequence[chosen];
        }
      },
      options.threads, 1);
  for (const Status& s : status) POSECAST_RETURN_IF_ERROR(s);
  return bag;
}

}  // namespace posecast
