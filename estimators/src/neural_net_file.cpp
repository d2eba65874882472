// NeuralNet's bytes in a model file (neural_net.h, Put and Get).
#include <algorithm>

#include "posecast/estimators/neural_net.h"

namespace posecast {

void NeuralNet::Put(ByteWriter& w) const {
  w.U32(static_cast<uint32_t>(graph_.groups.size()));
  for (const NnGroup& g : graph_.groups) {
    w.Str(g.name);
    w.U32(static_cast<uint32_t>(g.size));
    w.U8(static_cast<uint8_t>(g.role));
    w.U8(static_cast<uint8_t>(g.activation));
  }
  w.U32(static_cast<uint32_t>(graph_.edges.size()));
  for (size_t e = 0; e < graph_.edges.size(); ++e) {
    w.U32(static_cast<uint32_t>(graph_.edges[e].from));
    w.U32(static_cast<uint32_t>(graph_.edges[e].to));
    w.U8(edge_frozen_[e] ? 1 : 0);
    w.F32Array(weights_[e].data(), static_cast<size_t>(weights_[e].size()));
  }
  for (size_t g = 0; g < graph_.groups.size(); ++g) {
    if (graph_.groups[g].role == NnRole::kInput) continue;
    w.U8(bias_frozen_[g] ? 1 : 0);
    w.F32Array(biases_[g].data(), static_cast<size_t>(biases_[g].size()));
  }
}

StatusOr<NeuralNet> NeuralNet::Get(ByteReader& r, const std::string& name) {
  auto bad = [&](const std::string& what) {
    return InvalidArgumentError(name + ": the neural network: " + what);
  };
  NnGraph graph;
  const uint64_t groups = r.U32("the network's group count");
  if (!r.ok()) return InvalidArgumentError(r.error());
  if (groups == 0 || groups > 4096) return bad(std::to_string(groups) + " groups");
  for (uint64_t i = 0; i < groups; ++i) {
    NnGroup g;
    g.name = r.Str("a group name");
    const uint64_t size = r.U32("a group size");
    const uint64_t role = r.U8("a group role");
    const uint64_t act = r.U8("a group activation");
    if (!r.ok()) return InvalidArgumentError(r.error());
    if (size == 0 || size > (1u << 24))
      return bad("group " + std::to_string(i) + " has " + std::to_string(size) +
                 " neurons, expected 1 .. 2^24");
    if (role > 2 || act > 4)
      return bad("group " + std::to_string(i) + " has role " + std::to_string(role) +
                 " (expected 0 .. 2) and activation " + std::to_string(act) + " (expected 0 .. 4)");
    g.size = static_cast<int>(size);
    g.role = static_cast<NnRole>(role);
    g.activation = static_cast<NnActivation>(act);
    graph.groups.push_back(std::move(g));
  }
  const uint64_t edges = r.U32("the network's edge count");
  if (!r.ok()) return InvalidArgumentError(r.error());
  if (edges > groups * groups) return bad(std::to_string(edges) + " edges");
  std::vector<std::vector<float>> weights;
  std::vector<bool> frozen;
  for (uint64_t e = 0; e < edges; ++e) {
    NnEdge edge;
    const uint64_t from = r.U32("an edge"), to = r.U32("an edge");
    const uint64_t fz = r.U8("an edge's frozen flag");
    if (!r.ok()) return InvalidArgumentError(r.error());
    if (from >= groups || to >= groups)
      return bad("edge " + std::to_string(e) + " names group " + std::to_string(from) + " -> " +
                 std::to_string(to) + " of " + std::to_string(groups));
    if (fz > 1)
      return bad("edge " + std::to_string(e) + "'s frozen flag is " + std::to_string(fz) +
                 ", expected 0 or 1");
    edge.from = static_cast<int>(from);
    edge.to = static_cast<int>(to);
    const uint64_t count = static_cast<uint64_t>(graph.groups[from].size) *
                           static_cast<uint64_t>(graph.groups[to].size);
    if (!r.Need(count * 4, "an edge's weights")) return InvalidArgumentError(r.error());
    std::vector<float> w(count);
    r.F32Array(w.data(), count, "an edge's weights");
    weights.push_back(std::move(w));
    frozen.push_back(fz == 1);
    graph.edges.push_back(edge);
  }
  // the biases follow: their bytes must be there before anything is allocated for them
  uint64_t bias_bytes = 0;
  for (const NnGroup& g : graph.groups)
    if (g.role != NnRole::kInput) bias_bytes += 1 + 4 * static_cast<uint64_t>(g.size);
  if (!r.Need(bias_bytes, "the groups' biases")) return InvalidArgumentError(r.error());
  StatusOr<NeuralNet> made = Create(graph, 0);
  if (!made.ok()) return bad(made.status().message());
  NeuralNet net = std::move(made).value();
  for (size_t e = 0; e < weights.size(); ++e) {
    std::copy(weights[e].begin(), weights[e].end(), net.weights_[e].data());
    net.edge_frozen_[e] = frozen[e];
    if (!net.weights_[e].allFinite())
      return bad("edge " + std::to_string(e) + "'s weights are not finite");
  }
  for (size_t g = 0; g < net.graph_.groups.size(); ++g) {
    if (net.graph_.groups[g].role == NnRole::kInput) continue;
    const uint64_t fz = r.U8("a bias's frozen flag");
    if (!r.ok()) return InvalidArgumentError(r.error());
    if (fz > 1) return bad("a bias's frozen flag is " + std::to_string(fz));
    if (!r.Need(static_cast<uint64_t>(net.biases_[g].size()) * 4, "a group's biases"))
      return InvalidArgumentError(r.error());
    r.F32Array(net.biases_[g].data(), static_cast<uint64_t>(net.biases_[g].size()),
               "a group's biases");
    net.bias_frozen_[g] = fz == 1;
    if (!net.biases_[g].allFinite())
      return bad("group " + std::to_string(g) + "'s biases are not finite");
  }
  return net;
}

}  // namespace posecast
