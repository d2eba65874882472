#include "posecast/estimators/bayes_to_nn.h"

#include <algorithm>
#include <optional>
#include <set>

namespace posecast {
namespace {

constexpr int kMaxSize = 1 << 24;

std::string Quoted(const std::string& s) { return "'" + s + "'"; }

std::string FactorName(const BayesNet& net, size_t f) {
  std::string s = "factor " + std::to_string(f) + " {";
  const std::vector<int>& vars = net.factors[f].variables;
  for (size_t i = 0; i < vars.size(); ++i)
    s += (i ? ", " : "") + net.variables[static_cast<size_t>(vars[i])].name;
  return s + "}";
}

// the variables of a cycle of the DAG in order (the first repeated at the end), or empty
std::vector<int> FindCycle(size_t n, const std::vector<std::pair<int, int>>& edges) {
  std::vector<std::vector<int>> out(n);
  for (const auto& [p, c] : edges) out[static_cast<size_t>(p)].push_back(c);
  // iterative depth-first search: 1 = on the stack, 2 = done
  std::vector<int> color(n, 0);
  for (size_t root = 0; root < n; ++root) {
    if (color[root]) continue;
    std::vector<std::pair<int, size_t>> stack{{static_cast<int>(root), 0}};
    color[root] = 1;
    while (!stack.empty()) {
      const int v = stack.back().first;
      const std::vector<int>& next = out[static_cast<size_t>(v)];
      if (stack.back().second == next.size()) {
        color[static_cast<size_t>(v)] = 2;
        stack.pop_back();
        continue;
      }
      const int w = next[stack.back().second++];
      if (color[static_cast<size_t>(w)] == 1) {
        std::vector<int> cycle;
        bool on = false;
        for (const auto& entry : stack) {
          on = on || entry.first == w;
          if (on) cycle.push_back(entry.first);
        }
        cycle.push_back(w);
        return cycle;
      }
      if (color[static_cast<size_t>(w)] == 0) {
        color[static_cast<size_t>(w)] = 1;
        stack.push_back({w, 0});
      }
    }
  }
  return {};
}

Status ValidateVariables(const BayesNet& net) {
  if (net.variables.empty()) return InvalidArgumentError("Bayesian network: no variables");
  std::set<std::string> names;
  for (size_t i = 0; i < net.variables.size(); ++i) {
    const BnVariable& v = net.variables[i];
    if (v.name.empty())
      return InvalidArgumentError("Bayesian network: variable " + std::to_string(i) +
                                  " has no name");
    const std::string what = "Bayesian network: variable " + Quoted(v.name);
    if (!names.insert(v.name).second)
      return InvalidArgumentError("Bayesian network: two variables are named " + Quoted(v.name) +
                                  " (the second is variable " + std::to_string(i) + ")");
    if (v.size < 1 || v.size > kMaxSize)
      return InvalidArgumentError(what + " has size " + std::to_string(v.size) +
                                  ", expected 1 .. 2^24 (" +
                                  (v.discrete ? "values" : "dimensions") + ")");
    if (static_cast<uint8_t>(v.role) > 2)
      return InvalidArgumentError(what + " has an unknown role");
    if (static_cast<uint8_t>(v.range) > 3)
      return InvalidArgumentError(what + " has an unknown range");
    if (v.discrete && v.range != BnRange::kReal)
      return InvalidArgumentError(what + " is discrete: a range applies to continuous ones");
  }
  return Status::Ok();
}

Status ValidateEdges(const BayesNet& net) {
  const size_t n = net.variables.size();
  std::set<std::pair<int, int>> seen;
  for (size_t k = 0; k < net.edges.size(); ++k) {
    const auto [p, c] = net.edges[k];
    const std::string what = "Bayesian network: DAG edge " + std::to_string(k);
    for (const int v : {p, c})
      if (v < 0 || static_cast<size_t>(v) >= n)
        return InvalidArgumentError(what + " names variable " + std::to_string(v) +
                                    ", expected 0 .. " + std::to_string(n - 1));
    const std::string& pn = net.variables[static_cast<size_t>(p)].name;
    const std::string& cn = net.variables[static_cast<size_t>(c)].name;
    if (p == c) return InvalidArgumentError(what + " joins " + Quoted(pn) + " to itself");
    if (!seen.insert({p, c}).second)
      return InvalidArgumentError(what + " (" + pn + " -> " + cn + ") appears twice");
  }
  const std::vector<int> cycle = FindCycle(n, net.edges);
  if (!cycle.empty()) {
    std::string s;
    for (size_t i = 0; i < cycle.size(); ++i)
      s += (i ? " -> " : "") + net.variables[static_cast<size_t>(cycle[i])].name;
    return InvalidArgumentError("Bayesian network: the DAG has a cycle " + s);
  }
  return Status::Ok();
}

Status ValidateFactors(const BayesNet& net) {
  const size_t n = net.variables.size();
  std::vector<char> covered(n, 0);
  for (size_t f = 0; f < net.factors.size(); ++f) {
    const BnFactor& factor = net.factors[f];
    const std::string what = "Bayesian network: factor " + std::to_string(f);
    if (factor.variables.empty()) return InvalidArgumentError(what + " has no variables");
    std::vector<char> in(n, 0);
    for (const int v : factor.variables) {
      if (v < 0 || static_cast<size_t>(v) >= n)
        return InvalidArgumentError(what + " names variable " + std::to_string(v) +
                                    ", an unknown variable (expected 0 .. " +
                                    std::to_string(n - 1) + ")");
      if (in[static_cast<size_t>(v)])
        return InvalidArgumentError(what + " names " +
                                    Quoted(net.variables[static_cast<size_t>(v)].name) + " twice");
      in[static_cast<size_t>(v)] = covered[static_cast<size_t>(v)] = 1;
    }
    for (size_t l = 0; l < factor.hidden_layers.size(); ++l)
      if (factor.hidden_layers[l] < 1 || factor.hidden_layers[l] > kMaxSize)
        return InvalidArgumentError(what + "'s hidden layer " + std::to_string(l) + " has " +
                                    std::to_string(factor.hidden_layers[l]) +
                                    " neurons, expected 1 .. 2^24");
    if (static_cast<uint8_t>(factor.hidden_activation) > 4)
      return InvalidArgumentError(what + " has an unknown hidden activation");
  }
  for (size_t v = 0; v < n; ++v)
    if (!covered[v])
      return InvalidArgumentError("Bayesian network: variable " + Quoted(net.variables[v].name) +
                                  " is in no factor (every variable needs a module)");
  return Status::Ok();
}

NnGroup GroupOf(const BnVariable& v) {
  NnGroup g;
  g.name = v.name;
  g.size = v.size;
  g.role = v.role == BnRole::kObserved ? NnRole::kInput
           : v.role == BnRole::kHidden ? NnRole::kHidden
                                       : NnRole::kOutput;
  if (v.role == BnRole::kObserved)
    g.activation = NnActivation::kLinear;  // inputs are not activated
  else if (v.discrete)
    g.activation = NnActivation::kSoftmax;  // a probability mass function over the values
  else
    switch (v.range) {
      case BnRange::kReal: g.activation = NnActivation::kLinear; break;
      case BnRange::kUnit: g.activation = NnActivation::kSigmoid; break;
      case BnRange::kSymmetricUnit: g.activation = NnActivation::kTanh; break;
      case BnRange::kNonNegative: g.activation = NnActivation::kRelu; break;
    }
  return g;
}

// the group edge of DAG edge parent -> child by the six connection types of Sec. 4.2.1
std::optional<std::pair<int, int>> Connection(const BayesNet& net, int parent, int child) {
  const BnRole rp = net.variables[static_cast<size_t>(parent)].role;
  const BnRole rc = net.variables[static_cast<size_t>(child)].role;
  if (rp == BnRole::kObserved && rc == BnRole::kObserved) return std::nullopt;
  // observed before hidden before target; equal roles follow the DAG
  if (static_cast<uint8_t>(rc) < static_cast<uint8_t>(rp)) return std::make_pair(child, parent);
  return std::make_pair(parent, child);
}

}  // namespace

Status BayesNet::Validate() const {
  POSECAST_RETURN_IF_ERROR(ValidateVariables(*this));
  POSECAST_RETURN_IF_ERROR(ValidateEdges(*this));
  return ValidateFactors(*this);
}

StatusOr<NnGraph> IdentifyStructure(const BayesNet& net) {
  POSECAST_RETURN_IF_ERROR(net.Validate());
  NnGraph graph;
  for (const BnVariable& v : net.variables) graph.groups.push_back(GroupOf(v));
  const size_t n = net.variables.size();
  std::set<std::pair<int, int>> edges;
  std::vector<size_t> shared_chains;  // complex factors whose chain feeds several heads
  for (size_t f = 0; f < net.factors.size(); ++f) {
    const BnFactor& factor = net.factors[f];
    // the module: the factor's subgraph of the DAG, mapped edge by edge
    std::vector<char> in(n, 0);
    for (const int v : factor.variables) in[static_cast<size_t>(v)] = 1;
    std::vector<std::pair<int, int>> module;
    for (const auto& [p, c] : net.edges)
      if (in[static_cast<size_t>(p)] && in[static_cast<size_t>(c)])
        if (auto e = Connection(net, p, c)) module.push_back(*e);
    if (factor.hidden_layers.empty()) {
      edges.insert(module.begin(), module.end());
      continue;
    }
    if (module.empty())
      return InvalidArgumentError("Bayesian network: " + FactorName(net, f) +
                                  " has hidden layers but no connection among its variables "
                                  "to insert them into");
    // heads: entered and not left by a module edge; tails: the groups feeding a head
    std::vector<char> enters(n, 0), leaves(n, 0), tail(n, 0);
    for (const auto& [a, b] : module)
      leaves[static_cast<size_t>(a)] = enters[static_cast<size_t>(b)] = 1;
    std::vector<char> head(n, 0);
    for (size_t v = 0; v < n; ++v) head[v] = enters[v] && !leaves[v];
    for (const auto& [a, b] : module) {
      if (head[static_cast<size_t>(b)])
        tail[static_cast<size_t>(a)] = 1;  // a -> b goes through the chain instead
      else
        edges.insert({a, b});
    }
    const int first = static_cast<int>(graph.groups.size());
    for (size_t l = 0; l < factor.hidden_layers.size(); ++l) {
      NnGroup g;
      g.name = std::to_string(f) + ".h" + std::to_string(l);
      if (graph.Find(g.name) >= 0)
        return InvalidArgumentError("Bayesian network: hidden layer " + Quoted(g.name) + " of " +
                                    FactorName(net, f) + " has the name of a variable");
      g.size = factor.hidden_layers[l];
      g.role = NnRole::kHidden;
      g.activation = factor.hidden_activation;
      graph.groups.push_back(g);
      if (l > 0) edges.insert({first + static_cast<int>(l) - 1, first + static_cast<int>(l)});
    }
    const int last = static_cast<int>(graph.groups.size()) - 1;
    int heads = 0;
    for (size_t v = 0; v < n; ++v) {
      if (tail[v]) edges.insert({static_cast<int>(v), first});
      if (head[v]) edges.insert({last, static_cast<int>(v)}), ++heads;
    }
    if (heads > 1) shared_chains.push_back(f);
  }
  graph.edges.reserve(edges.size());
  for (const auto& [a, b] : edges) graph.edges.push_back({a, b});
  const Status valid = graph.Validate();
  if (valid.ok()) return graph;
  if (shared_chains.empty())  // the proof of Sec. 4.2.1 says this cannot happen
    return InternalError("Bayesian network: the mapped network is invalid: " + valid.message());
  std::string names;
  for (const size_t f : shared_chains) names += (names.empty() ? "" : ", ") + FactorName(net, f);
  return InvalidArgumentError(
      "Bayesian network: the mapped network is not feedforward (" + valid.message() +
      "): the hidden layers of " + names +
      " are one chain into several heads, which joins every tail to every head; split the "
      "factor or drop its hidden layers");
}

StatusOr<std::vector<NnPart>> PartSequence(const NnGraph& graph, const std::vector<bool>& desired) {
  POSECAST_RETURN_IF_ERROR(graph.Validate());
  const size_t n = graph.groups.size();
  if (desired.size() != n)
    return InvalidArgumentError("part sequence: " + std::to_string(desired.size()) +
                                " desired-value flags for " + std::to_string(n) + " groups");
  std::vector<char> stop(n, 0), group_in(n, 0), edge_in(graph.edges.size(), 0);
  std::vector<std::vector<size_t>> out(n);
  for (size_t e = 0; e < graph.edges.size(); ++e)
    out[static_cast<size_t>(graph.edges[e].from)].push_back(e);
  for (size_t g = 0; g < n; ++g) {
    group_in[g] = graph.groups[g].role == NnRole::kInput;  // Part_0
    stop[g] = group_in[g] || desired[g];
  }
  if (std::find(group_in.begin(), group_in.end(), 1) == group_in.end())
    return InvalidArgumentError("part sequence: the network has no input group");
  std::vector<NnPart> parts;
  for (;;) {
    // traverse from every group of the previous part; a path stops at desired values
    std::vector<int> stack;
    std::vector<char> expanded = group_in;
    for (size_t g = 0; g < n; ++g)
      if (group_in[g]) stack.push_back(static_cast<int>(g));
    std::vector<char> next_groups = group_in, next_edges = edge_in;
    while (!stack.empty()) {
      const size_t g = static_cast<size_t>(stack.back());
      stack.pop_back();
      for (const size_t e : out[g]) {
        next_edges[e] = 1;
        const size_t t = static_cast<size_t>(graph.edges[e].to);
        next_groups[t] = 1;
        if (!stop[t] && !expanded[t]) expanded[t] = 1, stack.push_back(static_cast<int>(t));
      }
    }
    const bool grew = next_groups != group_in || next_edges != edge_in;
    group_in.swap(next_groups);
    edge_in.swap(next_edges);
    const bool whole =
        std::count(group_in.begin(), group_in.end(), 1) == static_cast<long>(n) &&
        std::count(edge_in.begin(), edge_in.end(), 1) == static_cast<long>(graph.edges.size());
    if (!grew && !whole) {
      std::string missing;
      for (size_t g = 0; g < n; ++g)
        if (!group_in[g]) missing += (missing.empty() ? "" : ", ") + Quoted(graph.groups[g].name);
      for (size_t e = 0; e < graph.edges.size(); ++e)
        if (!edge_in[e])
          missing += (missing.empty() ? "" : ", ") +
                     Quoted(graph.groups[graph.edges[e].from].name) + " -> " +
                     Quoted(graph.groups[graph.edges[e].to].name);
      return InvalidArgumentError("part sequence: part " + std::to_string(parts.size() + 1) +
                                  " adds nothing, and no path from the inputs reaches " + missing);
    }
    NnPart part;
    for (size_t g = 0; g < n; ++g)
      if (group_in[g]) part.groups.push_back(static_cast<int>(g));
    for (size_t e = 0; e < graph.edges.size(); ++e)
      if (edge_in[e]) part.edges.push_back(static_cast<int>(e));
    parts.push_back(std::move(part));
    if (whole) return parts;
  }
}

}  // namespace posecast
