#include "posecast/estimators/bayes_to_nn.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <string>
#include <vector>

#include "posecast/core/rng.h"

namespace posecast {
namespace {

constexpr BnRole kObs = BnRole::kObserved;
constexpr BnRole kHid = BnRole::kHidden;
constexpr BnRole kTgt = BnRole::kTarget;

std::vector<std::string> EdgeNames(const NnGraph& g) {
  std::vector<std::string> out;
  for (const NnEdge& e : g.edges) out.push_back(g.groups[e.from].name + "->" + g.groups[e.to].name);
  return out;
}

std::vector<std::string> PartEdgeNames(const NnGraph& g, const NnPart& p) {
  std::vector<std::string> out;
  for (const int e : p.edges)
    out.push_back(g.groups[g.edges[e].from].name + "->" + g.groups[g.edges[e].to].name);
  return out;
}

std::vector<std::string> PartGroupNames(const NnGraph& g, const NnPart& p) {
  std::vector<std::string> out;
  for (const int i : p.groups) out.push_back(g.groups[i].name);
  return out;
}

void ExpectGroup(const NnGroup& g, const std::string& name, int size, NnRole role,
                 NnActivation act) {
  EXPECT_EQ(g.name, name);
  EXPECT_EQ(g.size, size) << name;
  EXPECT_EQ(g.role, role) << name;
  EXPECT_EQ(g.activation, act) << name << ": " << NnActivationName(g.activation);
}

// factors without hidden layers, one per list of variable indices
std::vector<BnFactor> Factors(const std::vector<std::vector<int>>& variables) {
  std::vector<BnFactor> out(variables.size());
  for (size_t f = 0; f < variables.size(); ++f) out[f].variables = variables[f];
  return out;
}

void ExpectError(const Status& s, const std::string& part) {
  ASSERT_FALSE(s.ok()) << "expected an error mentioning: " << part;
  EXPECT_NE(s.message().find(part), std::string::npos) << s.message();
}

// Fig. 4.4 is not in the text we have; this is its reconstruction from Sec. 4.2.3. The text
// says: O1, O2 observed, H1, H2 hidden, T1, T2 target, all binary; six factors (six modules)
// that contain every connection type of Sec. 4.2.1; one factor is between O1 and O2 ("when we
// scan the factor between observed variables O1 and O2, we do not create any synaptic
// connections"); with desired values at inputs and outputs there are exactly two parts (Figs.
// 4.7, 4.8). p(O1), p(O2|O1), p(H1|O1), p(H2|H1), p(T1|O2,H2), p(T2|T1) fit all of it: types 1
// (O1-O2), 2 (O1-H1), 4 (H1-H2), 3 and 5 (O2-T1, H2-T1), 6 (T1-T2), each once; the first part
// reaches T1 from both inputs and stops there, the second adds T1 -> T2.
BayesNet Fig44() {
  BayesNet net;
  net.variables = {{"O1", kObs, true, 2}, {"O2", kObs, true, 2}, {"H1", kHid, true, 2},
                   {"H2", kHid, true, 2}, {"T1", kTgt, true, 2}, {"T2", kTgt, true, 2}};
  net.edges = {{0, 1}, {0, 2}, {2, 3}, {1, 4}, {3, 4}, {4, 5}};
  net.factors = Factors({{0}, {1, 0}, {2, 0}, {3, 2}, {4, 1, 3}, {5, 4}});
  return net;
}

// NN-AMM (Sec. 4.3.2, Fig. 4.9): X the VISH feature (D dimensions), A the action (N), Y the key
// pose (M); factors p(a|x) and p(y|a,x)
constexpr int kD = 7, kN = 3, kM = 5, kH = 4;
BayesNet NnAmm() {
  BayesNet net;
  net.variables = {{"X", kObs, false, kD}, {"A", kHid, true, kN}, {"Y", kTgt, true, kM}};
  net.edges = {{0, 1}, {0, 2}, {1, 2}};
  net.factors = Factors({{1, 0}, {2, 1, 0}});
  return net;
}

// NND-AMM (Fig. 4.11): the key-pose layer Y' (H prototypes, hidden) feeds the 15 joints J
// (45 coordinates, linear)
BayesNet NndAmm() {
  BayesNet net;
  net.variables = {{"X", kObs, false, kD},
                   {"A", kHid, true, kN},
                   {"Y'", kHid, true, kH},
                   {"J", kTgt, false, 45}};
  net.edges = {{0, 1}, {0, 2}, {1, 2}, {2, 3}};
  net.factors = Factors({{1, 0}, {2, 1, 0}, {3, 2}});
  return net;
}

TEST(BayesToNn, Fig44Structure) {
  const auto g = IdentifyStructure(Fig44());
  ASSERT_TRUE(g.ok()) << g.status().ToString();
  ASSERT_EQ(g->groups.size(), 6u);
  // inputs are given one-hot and never activated; the hidden and output groups are softmaxes
  ExpectGroup(g->groups[0], "O1", 2, NnRole::kInput, NnActivation::kLinear);
  ExpectGroup(g->groups[1], "O2", 2, NnRole::kInput, NnActivation::kLinear);
  ExpectGroup(g->groups[2], "H1", 2, NnRole::kHidden, NnActivation::kSoftmax);
  ExpectGroup(g->groups[3], "H2", 2, NnRole::kHidden, NnActivation::kSoftmax);
  ExpectGroup(g->groups[4], "T1", 2, NnRole::kOutput, NnActivation::kSoftmax);
  ExpectGroup(g->groups[5], "T2", 2, NnRole::kOutput, NnActivation::kSoftmax);
  // Fig. 4.6: no O1 -> O2; edges sorted by (from, to)
  EXPECT_EQ(EdgeNames(*g),
            (std::vector<std::string>{"O1->H1", "O2->T1", "H1->H2", "H2->T1", "T1->T2"}));
  EXPECT_TRUE(g->Validate().ok());
}

TEST(BayesToNn, Fig44Parts) {
  const auto g = IdentifyStructure(Fig44());
  ASSERT_TRUE(g.ok()) << g.status().ToString();
  const std::vector<bool> desired = {true, true, false, false, true, true};
  const auto parts = PartSequence(*g, desired);
  ASSERT_TRUE(parts.ok()) << parts.status().ToString();
  ASSERT_EQ(parts->size(), 2u);
  // Fig. 4.7: everything but T2 (both inputs reach T1, where the paths stop)
  EXPECT_EQ(PartGroupNames(*g, (*parts)[0]),
            (std::vector<std::string>{"O1", "O2", "H1", "H2", "T1"}));
  EXPECT_EQ(PartEdgeNames(*g, (*parts)[0]),
            (std::vector<std::string>{"O1->H1", "O2->T1", "H1->H2", "H2->T1"}));
  // Fig. 4.8: the whole network
  EXPECT_EQ((*parts)[1].groups, (std::vector<int>{0, 1, 2, 3, 4, 5}));
  EXPECT_EQ((*parts)[1].edges, (std::vector<int>{0, 1, 2, 3, 4}));
}

TEST(BayesToNn, NnAmmStructureAndParts) {
  const auto g = IdentifyStructure(NnAmm());
  ASSERT_TRUE(g.ok()) << g.status().ToString();
  ASSERT_EQ(g->groups.size(), 3u);
  ExpectGroup(g->groups[0], "X", kD, NnRole::kInput, NnActivation::kLinear);
  ExpectGroup(g->groups[1], "A", kN, NnRole::kHidden, NnActivation::kSoftmax);
  ExpectGroup(g->groups[2], "Y", kM, NnRole::kOutput, NnActivation::kSoftmax);
  // Fig. 4.9(b): both factors give X -> A, merged into one edge
  EXPECT_EQ(EdgeNames(*g), (std::vector<std::string>{"X->A", "X->Y", "A->Y"}));
  // A is hidden but the training data has desired actions (Sec. 4.3.2)
  const auto parts = PartSequence(*g, {true, true, true});
  ASSERT_TRUE(parts.ok()) << parts.status().ToString();
  ASSERT_EQ(parts->size(), 2u);
  // Fig. 4.10(a): action recognition and pose estimation without the action
  EXPECT_EQ(PartGroupNames(*g, (*parts)[0]), (std::vector<std::string>{"X", "A", "Y"}));
  EXPECT_EQ(PartEdgeNames(*g, (*parts)[0]), (std::vector<std::string>{"X->A", "X->Y"}));
  // Fig. 4.10(b): adds A -> Y
  EXPECT_EQ(PartEdgeNames(*g, (*parts)[1]), (std::vector<std::string>{"X->A", "X->Y", "A->Y"}));
}

TEST(BayesToNn, NnAmmWithoutDesiredActionsIsOnePart) {
  const auto g = IdentifyStructure(NnAmm());
  ASSERT_TRUE(g.ok()) << g.status().ToString();
  // without desired actions the path X -> A goes on to Y: the first part is the whole net
  const auto parts = PartSequence(*g, {false, false, true});
  ASSERT_TRUE(parts.ok()) << parts.status().ToString();
  ASSERT_EQ(parts->size(), 1u);
  EXPECT_EQ((*parts)[0].edges, (std::vector<int>{0, 1, 2}));
}

TEST(BayesToNn, NndAmmStructureAndParts) {
  const auto g = IdentifyStructure(NndAmm());
  ASSERT_TRUE(g.ok()) << g.status().ToString();
  ASSERT_EQ(g->groups.size(), 4u);
  ExpectGroup(g->groups[2], "Y'", kH, NnRole::kHidden, NnActivation::kSoftmax);
  ExpectGroup(g->groups[3], "J", 45, NnRole::kOutput, NnActivation::kLinear);
  EXPECT_EQ(EdgeNames(*g), (std::vector<std::string>{"X->A", "X->Y'", "A->Y'", "Y'->J"}));
  // desired X, A, J; the key-pose layer has none, so paths go through it to the joints
  const auto parts = PartSequence(*g, {true, true, false, true});
  ASSERT_TRUE(parts.ok()) << parts.status().ToString();
  ASSERT_EQ(parts->size(), 2u);
  EXPECT_EQ(PartGroupNames(*g, (*parts)[0]), (std::vector<std::string>{"X", "A", "Y'", "J"}));
  EXPECT_EQ(PartEdgeNames(*g, (*parts)[0]), (std::vector<std::string>{"X->A", "X->Y'", "Y'->J"}));
  EXPECT_EQ(PartEdgeNames(*g, (*parts)[1]),
            (std::vector<std::string>{"X->A", "X->Y'", "A->Y'", "Y'->J"}));
}

TEST(BayesToNn, ConnectionTypesIgnoreTheDagDirectionAcrossRoles) {
  BayesNet net;
  net.variables = {{"O", kObs, true, 2},
                   {"H", kHid, true, 2},
                   {"T1", kTgt, true, 2},
                   {"T2", kTgt, true, 2},
                   {"H2", kHid, true, 3}};
  // evidential edges H -> O, T1 -> H, T1 -> O; same-role edges T2 -> T1 and H2 -> H
  net.edges = {{1, 0}, {2, 1}, {2, 0}, {3, 2}, {4, 1}};
  net.factors = Factors({{0, 1}, {1, 2}, {0, 2}, {2, 3}, {1, 4}});
  const auto g = IdentifyStructure(net);
  ASSERT_TRUE(g.ok()) << g.status().ToString();
  EXPECT_EQ(EdgeNames(*g), (std::vector<std::string>{"O->H", "O->T1", "H->T1", "T2->T1", "H2->H"}));
  EXPECT_TRUE(g->Validate().ok());
}

TEST(BayesToNn, ConnectionsOnlyWithinAFactor) {
  BayesNet net;
  net.variables = {{"O", kObs, true, 2}, {"H", kHid, true, 2}, {"T", kTgt, true, 2}};
  net.edges = {{0, 1}, {1, 2}, {0, 2}};
  net.factors = Factors({{0}, {1}, {2, 0}});  // O -> H and H -> T are in no factor's subgraph
  const auto g = IdentifyStructure(net);
  ASSERT_TRUE(g.ok()) << g.status().ToString();
  EXPECT_EQ(EdgeNames(*g), (std::vector<std::string>{"O->T"}));
  // H has no path from the input: the part sequence cannot reach it
  ExpectError(PartSequence(*g, {true, false, true}).status(),
              "part 2 adds nothing, and no path from the inputs reaches 'H'");
}

TEST(BayesToNn, ContinuousRangesPickTheActivation) {
  BayesNet net;
  net.variables = {{"X", kObs, false, 2, BnRange::kUnit},  // inputs stay linear
                   {"P", kHid, false, 3, BnRange::kUnit},
                   {"S", kHid, false, 3, BnRange::kSymmetricUnit},
                   {"R", kTgt, false, 2, BnRange::kNonNegative},
                   {"L", kTgt, false, 2}};
  net.edges = {{0, 1}, {1, 2}, {2, 3}, {2, 4}};
  net.factors = Factors({{0, 1}, {1, 2}, {2, 3}, {2, 4}});
  const auto g = IdentifyStructure(net);
  ASSERT_TRUE(g.ok()) << g.status().ToString();
  EXPECT_EQ(g->groups[0].activation, NnActivation::kLinear);
  EXPECT_EQ(g->groups[1].activation, NnActivation::kSigmoid);
  EXPECT_EQ(g->groups[2].activation, NnActivation::kTanh);
  EXPECT_EQ(g->groups[3].activation, NnActivation::kRelu);
  EXPECT_EQ(g->groups[4].activation, NnActivation::kLinear);
  net.variables[4] = {"L", kTgt, true, 2, BnRange::kUnit};
  ExpectError(net.Validate(), "variable 'L' is discrete: a range applies to continuous ones");
}

TEST(BayesToNn, HiddenLayersOfAComplexFactor) {
  BayesNet net = NnAmm();
  net.factors[1].hidden_layers = {16, 8};
  net.factors[1].hidden_activation = NnActivation::kRelu;
  const auto g = IdentifyStructure(net);
  ASSERT_TRUE(g.ok()) << g.status().ToString();
  ASSERT_EQ(g->groups.size(), 5u);
  ExpectGroup(g->groups[3], "1.h0", 16, NnRole::kHidden, NnActivation::kRelu);
  ExpectGroup(g->groups[4], "1.h1", 8, NnRole::kHidden, NnActivation::kRelu);
  // p(y|a,x)'s head is Y, its tails X and A; p(a|x)'s X -> A stays, and X -> A of p(y|a,x)
  // (whose A is not a head) too
  EXPECT_EQ(EdgeNames(*g),
            (std::vector<std::string>{"X->A", "X->1.h0", "A->1.h0", "1.h0->1.h1", "1.h1->Y"}));
  EXPECT_TRUE(g->Validate().ok());
  // the added layers have no desired values: the first part goes through them to Y
  const auto parts = PartSequence(*g, {true, true, true, false, false});
  ASSERT_TRUE(parts.ok()) << parts.status().ToString();
  ASSERT_EQ(parts->size(), 2u);
  EXPECT_EQ(PartEdgeNames(*g, (*parts)[0]),
            (std::vector<std::string>{"X->A", "X->1.h0", "1.h0->1.h1", "1.h1->Y"}));
  EXPECT_EQ((*parts)[1].edges.size(), 5u);

  // a layer on p(a|x) too: X -> 0.h0 -> A, and the groups of factor 0 come first
  net.factors[0].hidden_layers = {4};
  const auto g2 = IdentifyStructure(net);
  ASSERT_TRUE(g2.ok()) << g2.status().ToString();
  ASSERT_EQ(g2->groups.size(), 6u);
  ExpectGroup(g2->groups[3], "0.h0", 4, NnRole::kHidden, NnActivation::kTanh);
  // X -> A survives: p(y|a,x)'s module keeps it (A is not that module's head)
  EXPECT_EQ(EdgeNames(*g2), (std::vector<std::string>{"X->A", "X->0.h0", "X->1.h0", "A->1.h0",
                                                      "0.h0->A", "1.h0->1.h1", "1.h1->Y"}));
}

TEST(BayesToNn, HiddenLayersNeedAConnection) {
  BayesNet net = Fig44();
  net.factors[1].hidden_layers = {3};  // p(O2|O1): observed-observed, no connection
  ExpectError(IdentifyStructure(net).status(),
              "factor 1 {O2, O1} has hidden layers but no connection");
}

TEST(BayesToNn, SharedChainIntoSeveralHeadsCanCycle) {
  BayesNet net;
  net.variables = {{"u", kHid, true, 2},
                   {"s", kHid, true, 2},
                   {"w", kHid, true, 2},
                   {"s2", kHid, true, 2},
                   {"m", kHid, true, 2}};
  net.edges = {{0, 1}, {2, 3}, {3, 4}, {4, 0}};
  net.factors = Factors({{0, 1, 2, 3}, {3, 4, 0}});
  ASSERT_TRUE(IdentifyStructure(net).ok());
  // heads s, s2 share the chain: u -> 0.h0 -> s2 -> m -> u
  net.factors[0].hidden_layers = {3};
  ExpectError(IdentifyStructure(net).status(),
              "the hidden layers of factor 0 {u, s, w, s2} are one chain into several heads");
}

TEST(BayesToNn, Errors) {
  {
    BayesNet net = Fig44();
    net.edges.push_back({5, 2});  // T2 -> H1 closes H1 -> H2 -> T1 -> T2 -> H1
    ExpectError(net.Validate(), "the DAG has a cycle T1 -> T2 -> H1 -> H2 -> T1");
    ExpectError(IdentifyStructure(net).status(), "the DAG has a cycle");
  }
  {
    BayesNet net = Fig44();
    net.factors[3].variables = {3, 9};
    ExpectError(IdentifyStructure(net).status(),
                "factor 3 names variable 9, an unknown variable (expected 0 .. 5)");
  }
  {
    BayesNet net = Fig44();
    net.variables.push_back({"T3", kTgt, true, 2});
    ExpectError(IdentifyStructure(net).status(), "variable 'T3' is in no factor");
  }
  {
    BayesNet net = Fig44();
    net.variables[3].name = "H1";
    ExpectError(IdentifyStructure(net).status(),
                "two variables are named 'H1' (the second is variable 3)");
  }
  {
    BayesNet net = Fig44();
    net.variables[2].size = 0;
    ExpectError(IdentifyStructure(net).status(),
                "variable 'H1' has size 0, expected 1 .. 2^24 (values)");
  }
  {
    BayesNet net = Fig44();
    net.edges.push_back({2, 2});
    ExpectError(net.Validate(), "DAG edge 6 joins 'H1' to itself");
    net.edges.back() = {0, 2};
    ExpectError(net.Validate(), "DAG edge 6 (O1 -> H1) appears twice");
    net.edges.back() = {0, 6};
    ExpectError(net.Validate(), "DAG edge 6 names variable 6, expected 0 .. 5");
  }
  {
    BayesNet net = Fig44();
    net.factors[4].variables = {4, 1, 4};
    ExpectError(net.Validate(), "factor 4 names 'T1' twice");
    net.factors[4].variables = {};
    ExpectError(net.Validate(), "factor 4 has no variables");
    net.factors[4].variables = {4, 1, 3};
    net.factors[4].hidden_layers = {5, 0};
    ExpectError(net.Validate(), "factor 4's hidden layer 1 has 0 neurons");
  }
  {
    BayesNet net = Fig44();
    net.variables.push_back({"0.h0", kHid, true, 2});
    net.factors.push_back(Factors({{6}})[0]);
    net.factors[0].variables = {0, 2};
    net.factors[0].hidden_layers = {2};
    ExpectError(IdentifyStructure(net).status(),
                "hidden layer '0.h0' of factor 0 {O1, H1} has the name of a variable");
  }
  {
    const auto g = IdentifyStructure(Fig44());
    ASSERT_TRUE(g.ok());
    ExpectError(PartSequence(*g, {true, true}).status(), "2 desired-value flags for 6 groups");
  }
}

// Sec. 4.2.1's claim, tested: the mapped network of any DAG is feedforward, and every edge is one
// of the allowed connection types of a DAG edge inside a factor
TEST(BayesToNn, RandomNetworksAreFeedforward) {
  Rng rng(20160501);
  int complex_factors = 0, whole_sequences = 0, unreachable = 0;
  for (int trial = 0; trial < 300; ++trial) {
    const int n = 2 + static_cast<int>(rng.UniformInt(8));
    BayesNet net;
    std::vector<int> order(n);
    for (int i = 0; i < n; ++i) order[i] = i;
    for (int i = n - 1; i > 0; --i) std::swap(order[i], order[rng.UniformInt(i + 1)]);
    for (int i = 0; i < n; ++i)
      net.variables.push_back({"V" + std::to_string(i), static_cast<BnRole>(rng.UniformInt(3)),
                               rng.Uniform() < 0.5, 1 + static_cast<int>(rng.UniformInt(4))});
    // parents come earlier in a random order; edges are declared in a shuffled order
    std::vector<std::vector<int>> parents(n);
    for (int a = 0; a < n; ++a)
      for (int b = a + 1; b < n; ++b)
        if (rng.Uniform() < 0.35) {
          net.edges.push_back({order[a], order[b]});
          parents[order[b]].push_back(order[a]);
        }
    for (size_t i = net.edges.size(); i > 1; --i)
      std::swap(net.edges[i - 1], net.edges[rng.UniformInt(i)]);
    // Eq. (4.1)'s factor graph: p(v | parents of v); hidden layers where v is the only head
    for (int v = 0; v < n; ++v) {
      BnFactor f;
      f.variables = {v};
      f.variables.insert(f.variables.end(), parents[v].begin(), parents[v].end());
      bool one_head = net.variables[v].role != kObs && !parents[v].empty();
      for (const int p : parents[v])
        one_head = one_head && net.variables[p].role <= net.variables[v].role;
      if (one_head && rng.Uniform() < 0.5) {
        f.hidden_layers.assign(1 + rng.UniformInt(2), 3);
        ++complex_factors;
      }
      net.factors.push_back(f);
    }
    const auto g = IdentifyStructure(net);
    ASSERT_TRUE(g.ok()) << "trial " << trial << ": " << g.status().ToString();
    ASSERT_TRUE(g->Validate().ok()) << "trial " << trial;
    for (const NnEdge& e : g->edges) {
      if (e.from >= n || e.to >= n) continue;  // through an added hidden layer
      const BnRole rf = net.variables[e.from].role, rt = net.variables[e.to].role;
      EXPECT_NE(rt, kObs);
      EXPECT_LE(rf, rt);
      const bool forward =
          std::count(net.edges.begin(), net.edges.end(), std::make_pair(e.from, e.to)) == 1;
      const bool backward =
          std::count(net.edges.begin(), net.edges.end(), std::make_pair(e.to, e.from)) == 1;
      EXPECT_TRUE(rf == rt ? forward : forward || backward) << "trial " << trial;
    }
    // the part sequence ends at the whole graph exactly when the inputs reach every group
    std::vector<char> reached(g->groups.size(), 0);
    for (size_t i = 0; i < g->groups.size(); ++i) reached[i] = g->groups[i].role == NnRole::kInput;
    const auto order_of_groups = g->TopologicalOrder();
    ASSERT_TRUE(order_of_groups.ok());
    for (const int i : *order_of_groups)
      for (const NnEdge& e : g->edges)
        if (e.from == i && reached[i]) reached[e.to] = 1;
    const bool all =
        std::count(reached.begin(), reached.end(), 1) == static_cast<long>(reached.size());
    std::vector<bool> desired(g->groups.size(), false);
    for (size_t i = 0; i < g->groups.size(); ++i) desired[i] = g->groups[i].role != NnRole::kHidden;
    const auto parts = PartSequence(*g, desired);
    ASSERT_EQ(parts.ok(), all) << "trial " << trial << ": " << parts.status().ToString();
    if (!parts.ok()) {
      ++unreachable;
      continue;
    }
    ++whole_sequences;
    EXPECT_EQ(parts->back().groups.size(), g->groups.size());
    EXPECT_EQ(parts->back().edges.size(), g->edges.size());
    for (size_t k = 1; k < parts->size(); ++k) {
      const NnPart &a = (*parts)[k - 1], &b = (*parts)[k];
      EXPECT_TRUE(std::includes(b.edges.begin(), b.edges.end(), a.edges.begin(), a.edges.end()));
      EXPECT_TRUE(a.groups != b.groups || a.edges != b.edges) << "part " << k << " repeats";
    }
  }
  // the trials cover complex factors and both outcomes of the part sequence
  EXPECT_GT(complex_factors, 100);
  EXPECT_GT(whole_sequences, 50);
  EXPECT_GT(unreachable, 50);
}

}  // namespace
}  // namespace posecast
