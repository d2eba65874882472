// The dissertation's mapping from a Bayesian network to a feedforward neural network (Sec. 4.2):
// structure identification (Sec. 4.2.1, Algorithm 1) builds an NnGraph from the network's DAG
// and factors, and the part-based parameter learning (Sec. 4.2.2, Algorithm 2) cuts that graph
// into a sequence of growing parts, each trained from the weights of the one before.
//
// Structure identification, as implemented here:
// - Groups. Every variable becomes one group, in declaration order, named after it: `size`
//   neurons (one per value of a discrete variable, one per dimension of a continuous one).
//   Observed -> input, hidden -> hidden, target -> output. Inputs are never activated (kLinear,
//   a discrete observed value is given one-hot); a discrete hidden or target group is a softmax
//   (it holds a probability mass function); a continuous one takes its activation from its
//   declared range (BnRange: real -> linear, (0,1) -> sigmoid, (-1,1) -> tanh, [0,inf) -> relu).
// - Connections. A factor's module holds the factor's variables and the DAG edges with both
//   ends among them. Each such DAG edge becomes at most one group edge, by the six connection
//   types of Sec. 4.2.1: observed-observed none; observed-hidden and observed-target from the
//   observed one and hidden-target from the hidden one, whatever the DAG edge's direction;
//   hidden-hidden and target-target in the DAG edge's direction.
// - Hidden layers of a complex factor (BnFactor::hidden_layers = {n0, n1, ...}). The module's
//   heads are its groups with an incoming module edge and no outgoing one; its tails are the
//   groups with a module edge into a head. Groups "F.h0", "F.h1", ... (F = the factor's index)
//   of n0, n1, ... neurons with the factor's hidden_activation are appended, and every module
//   edge tail -> head is replaced by tail -> F.h0 -> F.h1 -> ... -> head (one chain shared by
//   all tails and heads); the module's other edges stay. A complex factor whose module has no
//   edge is an error. For p(y|a,x) of NN-AMM with hidden_layers {16}: X -> A stays, X -> 1.h0,
//   A -> 1.h0, 1.h0 -> Y.
// - Merge. The graph is the union of the modules: the groups by variable, the edges without
//   duplicates, sorted by (from, to); the added hidden layers follow the variables, by factor.
// The result is feedforward (the proof of Sec. 4.2.1: nothing enters an input, nothing goes
// from an output to a hidden group, same-role edges follow the DAG). A chain with one head
// keeps every path of the plain module, so it cannot create a cycle; a chain shared by several
// heads joins every tail to every head and can (a head reaching a tail through another
// factor); IdentifyStructure then fails and names the factor.
#pragma once

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "posecast/core/status.h"
#include "posecast/estimators/nn_graph.h"

namespace posecast {

/// A variable's place in the network: observed (the input), hidden, or target (the output).
enum class BnRole : uint8_t { kObserved = 0, kHidden = 1, kTarget = 2 };

/// The range of a continuous variable's values, which picks its group's activation (Sec. 4.2.1).
enum class BnRange : uint8_t {
  kReal = 0,           ///< (-inf, inf): linear
  kUnit = 1,           ///< (0, 1): sigmoid
  kSymmetricUnit = 2,  ///< (-1, 1): tanh
  kNonNegative = 3,    ///< [0, inf): relu
};

struct BnVariable {
  std::string name;  ///< unique, becomes the group's name
  BnRole role = BnRole::kHidden;
  bool discrete = false;
  int size = 0;  ///< values (discrete) or dimensions (continuous), 1 .. 2^24
  /// Continuous variables only (a discrete one must keep kReal); ignored for observed ones.
  BnRange range = BnRange::kReal;
};

/// A factor of the factor graph: the variables it relates (Eq. (4.1)'s p(X_i | Pa_X_i) holds
/// X_i and its parents, but any set is accepted).
struct BnFactor {
  std::vector<int> variables;  ///< indices into BayesNet::variables, no repeats, not empty
  /// A "complex" factor's extra hidden layers, their sizes (each >= 1) from the tails on;
  /// empty = none.
  std::vector<int> hidden_layers;
  NnActivation hidden_activation = NnActivation::kTanh;
};

struct BayesNet {
  std::vector<BnVariable> variables;
  std::vector<std::pair<int, int>> edges;  ///< DAG edges parent -> child, variable indices
  std::vector<BnFactor> factors;

  /// Checks names (non-empty, unique), sizes, roles and ranges, edge indices (no self-loop, no
  /// duplicate), that the DAG is acyclic (naming a cycle's variables), factor indices and
  /// hidden layers, and that every variable is in some factor.
  Status Validate() const;
};

/// Algorithm 1: one module per factor (the factor's subgraph of the DAG), merged on common
/// variables; the rules are in this file's head comment. The result passes NnGraph::Validate.
StatusOr<NnGraph> IdentifyStructure(const BayesNet& net);

/// A part of a part sequence: a subgraph of an NnGraph.
struct NnPart {
  std::vector<int> groups;  ///< indices into graph.groups, sorted
  std::vector<int> edges;   ///< indices into graph.edges, sorted
};

/// Algorithm 2's part sequence. desired[g] says the training data has desired values for group
/// g (inputs are taken as desired whatever it says; Sec. 4.2.2 assumes outputs are, but that is
/// the caller's choice). Part_0 = the input groups, no edges. Part_k = Part_(k-1) plus every
/// path from a group of Part_(k-1) along outgoing edges, each path stopping at (and including)
/// the first group with desired values; its edges are Part_(k-1)'s plus the edges traversed.
/// This follows the text of Sec. 4.2.2 and 4.3.2 rather than Algorithm 2's formula "every edge
/// with both ends in the part's groups": the formula would put A -> Y into NN-AMM's first part,
/// which Sec. 4.3.2 and Fig. 4.10 place only in the second. The sequence ends with the first
/// part that is the whole graph; returns Part_1 .. Part_K. Fails if a part adds nothing while
/// groups or edges remain (no path from the inputs), naming them.
StatusOr<std::vector<NnPart>> PartSequence(const NnGraph& graph, const std::vector<bool>& desired);

}  // namespace posecast
