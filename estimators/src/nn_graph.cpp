#include "posecast/estimators/nn_graph.h"

#include <set>
#include <utility>

namespace posecast {

const char* NnRoleName(NnRole role) {
  switch (role) {
    case NnRole::kInput: return "input";
    case NnRole::kHidden: return "hidden";
    case NnRole::kOutput: return "output";
  }
  return "?";
}

const char* NnActivationName(NnActivation act) {
  switch (act) {
    case NnActivation::kLinear: return "linear";
    case NnActivation::kSoftmax: return "softmax";
    case NnActivation::kTanh: return "tanh";
    case NnActivation::kRelu: return "relu";
    case NnActivation::kSigmoid: return "sigmoid";
  }
  return "?";
}

int NnGraph::Find(const std::string& name) const {
  for (size_t g = 0; g < groups.size(); ++g)
    if (groups[g].name == name) return static_cast<int>(g);
  return -1;
}

Status NnGraph::Validate() const {
  if (groups.empty()) return InvalidArgumentError("neural network: no groups");
  std::set<std::string> names;
  for (const NnGroup& g : groups) {
    if (g.name.empty()) return InvalidArgumentError("neural network: a group has no name");
    if (!names.insert(g.name).second)
      return InvalidArgumentError("neural network: two groups are named '" + g.name + "'");
    if (g.size < 1 || g.size > (1 << 24))
      return InvalidArgumentError("neural network: group '" + g.name + "' has " +
                                  std::to_string(g.size) + " neurons, expected 1 .. 2^24");
    if (static_cast<uint8_t>(g.role) > 2 || static_cast<uint8_t>(g.activation) > 4)
      return InvalidArgumentError("neural network: group '" + g.name +
                                  "' has an unknown role or activation");
    if (g.role == NnRole::kInput && g.activation != NnActivation::kLinear)
      return InvalidArgumentError("neural network: input group '" + g.name +
                                  "' must be linear (inputs are not activated)");
  }
  std::set<std::pair<int, int>> seen;
  const int n = static_cast<int>(groups.size());
  for (const NnEdge& e : edges) {
    if (e.from < 0 || e.from >= n || e.to < 0 || e.to >= n)
      return InvalidArgumentError("neural network: an edge names group " +
                                  std::to_string(e.from < 0 || e.from >= n ? e.from : e.to) +
                                  " of " + std::to_string(n));
    if (groups[e.to].role == NnRole::kInput)
      return InvalidArgumentError("neural network: edge " + groups[e.from].name + " -> " +
                                  groups[e.to].name + " enters an input group");
    if (!seen.insert({e.from, e.to}).second)
      return InvalidArgumentError("neural network: edge " + groups[e.from].name + " -> " +
                                  groups[e.to].name + " appears twice");
  }
  return TopologicalOrder().status();
}

StatusOr<std::vector<int>> NnGraph::TopologicalOrder() const {
  const size_t n = groups.size();
  std::vector<int> indegree(n, 0);
  for (const NnEdge& e : edges) {
    if (e.from < 0 || e.to < 0 || static_cast<size_t>(e.from) >= n ||
        static_cast<size_t>(e.to) >= n)
      return InvalidArgumentError("neural network: an edge names a group out of range");
    ++indegree[static_cast<size_t>(e.to)];
  }
  // Kahn's algorithm, always taking the smallest ready index
  std::set<int> ready;
  for (size_t g = 0; g < n; ++g)
    if (indegree[g] == 0) ready.insert(static_cast<int>(g));
  std::vector<int> order;
  while (!ready.empty()) {
    const int g = *ready.begin();
    ready.erase(ready.begin());
    order.push_back(g);
    for (const NnEdge& e : edges)
      if (e.from == g && --indegree[static_cast<size_t>(e.to)] == 0) ready.insert(e.to);
  }
  if (order.size() != n)
    return InvalidArgumentError("neural network: the edges form a cycle (not feedforward)");
  return order;
}

}  // namespace posecast
