// A feedforward neural network on an NnGraph (nn_graph.h): weights, the forward pass,
// backpropagation, and mini-batch training with Adam, part by part (Sec. 4.2.2's part-based
// parameter learning trains a sequence of sub-networks, each starting from the last one's
// weights). Written on Eigen rather than libtorch, by measurement (README, "Chapter 4").
//
// A group g computes z_g = b_g + sum over its incoming edges e of a_from(e) W_e, then
// a_g = activation(z_g); batches are row-major (one sample per row), W_e is from.size x
// to.size. Losses, averaged over a batch and summed over the groups that have targets:
//   softmax group: cross-entropy against a class per sample, or a distribution per sample;
//   any other group: 0.5 * weight * |a - t|^2 (the squared loss, summed over the group's
//   neurons).
// A group may have a target and feed other groups too (the NN-AMM's action layer does).
//
// Determinism: initial weights and the batch order come from the seed alone; a batch is split
// into a fixed number of row chunks whose gradients are summed in chunk order, so the trained
// weights are the same bytes for any thread count.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "posecast/core/byte_io.h"
#include "posecast/core/status.h"
#include "posecast/estimators/nn_graph.h"
#include "posecast/estimators/pose.h"  // FeatureMatrix

namespace posecast {

/// Desired values for one group: `classes` (one class per row, for a softmax group), or
/// `values` (rows x group size: a distribution per row for a softmax group, the values for any
/// other). `weight` scales the group's loss.
struct NnTarget {
  int group = -1;
  Eigen::VectorXi classes;
  FeatureMatrix values;
  double weight = 1.0;
};

/// Samples: one matrix per input group (rows x group size), in the order of `input_groups`,
/// and the targets.
struct NnBatchData {
  std::vector<int> input_groups;
  std::vector<FeatureMatrix> inputs;
  std::vector<NnTarget> targets;
  /// The rows, checked to agree across inputs and targets.
  StatusOr<size_t> Rows() const;
};

struct NnTrainOptions {
  int epochs = 40;
  int batch = 64;
  double learning_rate = 1e-3;  ///< Adam's step
  double beta1 = 0.9, beta2 = 0.999, epsilon = 1e-8;
  double weight_decay = 0;  ///< L2 on the edge weights (not the biases), added to the gradient
  /// With validation data: stop after this many epochs without a lower validation loss and keep
  /// the best epoch's weights; 0 = run every epoch and keep the last.
  int patience = 6;
  uint64_t seed = 2016;  ///< the batch order
  int threads = 0;       ///< 0 = DefaultThreadCount()
};

struct NnTrainReport {
  std::vector<double> train_loss;       ///< per epoch, mean over its batches
  std::vector<double> validation_loss;  ///< per epoch, with validation data
  /// The epoch whose weights were kept (0-based); -1 = the weights training started from
  /// validated best, and were kept.
  int best_epoch = -1;
};

class NeuralNet {
 public:
  /// A network on `graph` (validated) with Glorot-uniform weights and zero biases from `seed`.
  static StatusOr<NeuralNet> Create(NnGraph graph, uint64_t seed);

  const NnGraph& graph() const { return graph_; }
  /// Edge e's weights, graph().edges[e].from's size x .to's size.
  const Eigen::MatrixXf& weights(int edge) const { return weights_[static_cast<size_t>(edge)]; }
  Eigen::MatrixXf& weights(int edge) { return weights_[static_cast<size_t>(edge)]; }
  const Eigen::VectorXf& bias(int group) const { return biases_[static_cast<size_t>(group)]; }
  Eigen::VectorXf& bias(int group) { return biases_[static_cast<size_t>(group)]; }
  /// A frozen edge or bias keeps its value through training (NND-AMM's prototype layer).
  void set_edge_frozen(int edge, bool frozen) { edge_frozen_[static_cast<size_t>(edge)] = frozen; }
  void set_bias_frozen(int group, bool frozen) {
    bias_frozen_[static_cast<size_t>(group)] = frozen;
  }
  bool edge_frozen(int edge) const { return edge_frozen_[static_cast<size_t>(edge)]; }
  bool bias_frozen(int group) const { return bias_frozen_[static_cast<size_t>(group)]; }
  /// Weights and biases, every value.
  size_t parameter_count() const;

  /// The activations of every group (empty for groups the pass does not reach) for the rows of
  /// `data`'s inputs, using only `edges` (all edges when empty) and the groups they connect.
  StatusOr<std::vector<FeatureMatrix>> Forward(const NnBatchData& data,
                                               const std::vector<int>& edges = {},
                                               int threads = 1) const;
  /// The mean loss over `data` and, with `gradient`, d loss / d parameters in the layout of
  /// Parameters(): what Train descends and the finite-difference tests check.
  StatusOr<double> Loss(const NnBatchData& data, const std::vector<int>& edges = {},
                        std::vector<float>* gradient = nullptr, int threads = 1) const;
  /// Every parameter in one vector: each edge's weights (column-major), then each group's bias.
  std::vector<float> Parameters() const;
  Status SetParameters(const std::vector<float>& values);

  /// Mini-batch Adam on the sub-network `edges` (all when empty; Sec. 4.2.2's part), its loss
  /// over the targets of groups that sub-network reaches; frozen parameters stay.
  Status Train(const NnBatchData& train, const NnBatchData* validation,
               const NnTrainOptions& options, const std::vector<int>& edges = {},
               NnTrainReport* report = nullptr);

  /// The network in posecast's byte layout (model_file.h): groups (name, size, role,
  /// activation), edges (from, to, frozen), each edge's weights and each non-input group's
  /// bias (f32) with its frozen flag.
  void Put(ByteWriter& w) const;
  /// Reads what Put wrote; every count and index is checked against the bytes there are.
  static StatusOr<NeuralNet> Get(ByteReader& r, const std::string& name);

 private:
  NnGraph graph_;
  std::vector<int> order_;  // topological
  std::vector<Eigen::MatrixXf> weights_;
  std::vector<Eigen::VectorXf> biases_;
  std::vector<bool> edge_frozen_, bias_frozen_;
};

}  // namespace posecast
