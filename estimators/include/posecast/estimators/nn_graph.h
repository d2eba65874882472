// The graph of a feedforward neural network as the dissertation's Sec. 4.2 defines it,
// G^n = (V^n, E^n), with neurons grouped: a group is the neurons of one random variable (one
// per value of a discrete variable, with a softmax; one per dimension of a continuous one) or
// a hidden layer added for a complex factor, and an edge joins every neuron of one group to
// every neuron of another. Structure identification (bayes_to_nn.h) builds a graph from a
// Bayesian network; neural_net.h gives a graph its weights, trains and evaluates it.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "posecast/core/status.h"

namespace posecast {

/// A group's place: input (observed variables), hidden, or output (target variables).
enum class NnRole : uint8_t { kInput = 0, kHidden = 1, kOutput = 2 };
/// A group's activation. Inputs are not activated (kLinear).
enum class NnActivation : uint8_t { kLinear = 0, kSoftmax = 1, kTanh = 2, kRelu = 3, kSigmoid = 4 };

const char* NnRoleName(NnRole role);             ///< "input", "hidden", "output"
const char* NnActivationName(NnActivation act);  ///< "linear", "softmax", ...

struct NnGroup {
  std::string name;  ///< the variable's name ("X", "A", "Y"), unique in a graph
  int size = 0;      ///< neurons
  NnRole role = NnRole::kHidden;
  NnActivation activation = NnActivation::kLinear;
};

/// Every neuron of group `from` feeds every neuron of group `to`.
struct NnEdge {
  int from = 0, to = 0;
};

struct NnGraph {
  std::vector<NnGroup> groups;
  std::vector<NnEdge> edges;

  /// Group index by name, -1 if none.
  int Find(const std::string& name) const;
  /// Checks sizes (>= 1), unique names, edge indices, no edge into an input group, no
  /// duplicate edge, inputs linear, and that the graph is acyclic (feedforward).
  Status Validate() const;
  /// The groups in an order where every edge goes forward; ties by index. Fails on a cycle.
  StatusOr<std::vector<int>> TopologicalOrder() const;
};

}  // namespace posecast
