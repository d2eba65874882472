#include "posecast/estimators/neural_net.h"

#include <gtest/gtest.h>

#include <cmath>

#include "posecast/core/rng.h"

namespace posecast {
namespace {

// X (5) -> H (4, tanh) -> Y (3, softmax, classes); X -> Y; H -> S (2, sigmoid) -> J (2, linear,
// values); X -> R (3, relu) -> J; X -> Q (3, softmax, no target) -> J: every activation and
// both losses
NnGraph TestGraph() {
  NnGraph g;
  g.groups = {{"X", 5, NnRole::kInput, NnActivation::kLinear},
              {"H", 4, NnRole::kHidden, NnActivation::kTanh},
              {"Y", 3, NnRole::kOutput, NnActivation::kSoftmax},
              {"S", 2, NnRole::kHidden, NnActivation::kSigmoid},
              {"R", 3, NnRole::kHidden, NnActivation::kRelu},
              {"J", 2, NnRole::kOutput, NnActivation::kLinear},
              {"Q", 3, NnRole::kHidden, NnActivation::kSoftmax}};
  g.edges = {{0, 1}, {1, 2}, {0, 2}, {1, 3}, {3, 5}, {0, 4}, {4, 5}, {0, 6}, {6, 5}};
  return g;
}

NnBatchData TestData(size_t rows, uint64_t seed) {
  Rng rng(seed);
  NnBatchData d;
  d.input_groups = {0};
  FeatureMatrix x(static_cast<Eigen::Index>(rows), 5);
  for (Eigen::Index i = 0; i < x.size(); ++i) x.data()[i] = static_cast<float>(rng.Normal());
  NnTarget y;
  y.group = 2;
  y.classes.resize(static_cast<Eigen::Index>(rows));
  NnTarget j;
  j.group = 5;
  j.weight = 2.0;
  j.values.resize(static_cast<Eigen::Index>(rows), 2);
  for (Eigen::Index r = 0; r < x.rows(); ++r) {
    // a learnable rule: the class of the largest of three input sums
    const float s[3] = {x(r, 0) + x(r, 1), x(r, 2) - x(r, 1), x(r, 3) + 0.5f * x(r, 4)};
    y.classes[r] = static_cast<int>(std::max_element(s, s + 3) - s);
    j.values(r, 0) = 0.5f * x(r, 0) - x(r, 3);
    j.values(r, 1) = std::tanh(x(r, 2));
  }
  d.inputs.push_back(std::move(x));
  d.targets = {y, j};
  return d;
}

TEST(NeuralNetTest, GradientsMatchFiniteDifferences) {
  auto net = NeuralNet::Create(TestGraph(), 7);
  ASSERT_TRUE(net.ok()) << net.status().message();
  // biases away from zero so every activation's derivative is exercised
  Rng rng(3);
  std::vector<float> p = net->Parameters();
  for (float& v : p) v += static_cast<float>(rng.Uniform(-0.3, 0.3));
  ASSERT_TRUE(net->SetParameters(p).ok());
  const NnBatchData data = TestData(23, 11);
  std::vector<float> grad;
  ASSERT_TRUE(net->Loss(data, {}, &grad).ok());
  ASSERT_EQ(grad.size(), p.size());
  double worst = 0;
  const float h = 2e-3f;
  for (size_t i = 0; i < p.size(); ++i) {
    std::vector<float> q = p;
    q[i] = p[i] + h;
    ASSERT_TRUE(net->SetParameters(q).ok());
    const double up = *net->Loss(data);
    q[i] = p[i] - h;
    ASSERT_TRUE(net->SetParameters(q).ok());
    const double down = *net->Loss(data);
    const double fd = (up - down) / (2.0 * h);
    const double err = std::abs(fd - grad[i]) / std::max(0.05, std::abs(fd) + std::abs(grad[i]));
    worst = std::max(worst, err);
    EXPECT_LT(err, 0.02) << "parameter " << i << ": backprop " << grad[i] << ", finite " << fd;
  }
  ASSERT_TRUE(net->SetParameters(p).ok());
  // a gradient that is mostly non-zero: the check is not vacuous
  int nonzero = 0;
  for (float g : grad) nonzero += std::abs(g) > 1e-4f;
  EXPECT_GT(nonzero, static_cast<int>(grad.size()) * 3 / 4);
}

TEST(NeuralNetTest, GradientOfASubNetworkMatchesFiniteDifferences) {
  // only X -> H -> Y and X -> Y: J is not reached, its loss not counted
  auto net = NeuralNet::Create(TestGraph(), 8);
  ASSERT_TRUE(net.ok());
  const NnBatchData data = TestData(17, 12);
  const std::vector<int> part = {0, 1, 2};
  std::vector<float> grad;
  const double loss = *net->Loss(data, part, &grad);
  std::vector<float> p = net->Parameters();
  for (size_t i = 0; i < p.size(); i += 3) {
    std::vector<float> q = p;
    q[i] += 2e-3f;
    ASSERT_TRUE(net->SetParameters(q).ok());
    const double up = *net->Loss(data, part);
    const double fd = (up - loss) / 2e-3;
    EXPECT_NEAR(fd, grad[i], 0.02 * std::max(0.05, std::abs(fd))) << i;
  }
}

TEST(NeuralNetTest, TrainingLearnsAndIsDeterministicForAnyThreadCount) {
  const NnBatchData train = TestData(600, 1), val = TestData(200, 2);
  NnTrainOptions o;
  o.epochs = 30;
  o.batch = 32;
  o.learning_rate = 3e-3;
  o.threads = 1;
  auto a = NeuralNet::Create(TestGraph(), 5);
  ASSERT_TRUE(a.ok());
  const double before = *a->Loss(val);
  NnTrainReport rep;
  ASSERT_TRUE(a->Train(train, &val, o, {}, &rep).ok());
  const double after = *a->Loss(val);
  EXPECT_LT(after, 0.3 * before);
  EXPECT_GE(rep.best_epoch, 0);
  // class accuracy on held-out rows
  auto out = a->Forward(val);
  ASSERT_TRUE(out.ok());
  int right = 0;
  for (Eigen::Index r = 0; r < (*out)[2].rows(); ++r) {
    Eigen::Index c = 0;
    (*out)[2].row(r).maxCoeff(&c);
    right += c == val.targets[0].classes[r];
  }
  EXPECT_GT(right, 180);
  // same seed, two threads: the same bytes
  auto b = NeuralNet::Create(TestGraph(), 5);
  o.threads = 2;
  ASSERT_TRUE(b->Train(train, &val, o).ok());
  EXPECT_EQ(a->Parameters(), b->Parameters());
  // another seed: other weights
  auto c = NeuralNet::Create(TestGraph(), 6);
  ASSERT_TRUE(c->Train(train, &val, o).ok());
  EXPECT_NE(a->Parameters(), c->Parameters());
}

TEST(NeuralNetTest, FrozenAndInactiveParametersStay) {
  auto net = NeuralNet::Create(TestGraph(), 9);
  ASSERT_TRUE(net.ok());
  net->set_edge_frozen(4, true);  // S -> J
  net->set_bias_frozen(5, true);  // J's bias
  const Eigen::MatrixXf w4 = net->weights(4), w6 = net->weights(6), w1 = net->weights(1);
  const Eigen::VectorXf b5 = net->bias(5);
  NnTrainOptions o;
  o.epochs = 3;
  // the part without R -> J (edge 6)
  ASSERT_TRUE(net->Train(TestData(100, 3), nullptr, o, {0, 1, 2, 3, 4, 5}).ok());
  EXPECT_EQ(net->weights(4), w4);
  EXPECT_EQ(net->bias(5), b5);
  EXPECT_EQ(net->weights(6), w6);
  EXPECT_NE(net->weights(1), w1);
}

TEST(NeuralNetTest, BytesRoundTripAndDamageIsAnError) {
  auto net = NeuralNet::Create(TestGraph(), 10);
  ASSERT_TRUE(net.ok());
  net->set_edge_frozen(2, true);
  ByteWriter w;
  net->Put(w);
  ByteReader r(w.bytes(), 0, "net");
  auto back = NeuralNet::Get(r, "net");
  ASSERT_TRUE(back.ok()) << back.status().message();
  EXPECT_TRUE(r.at_end());
  EXPECT_EQ(back->Parameters(), net->Parameters());
  EXPECT_TRUE(back->edge_frozen(2));
  EXPECT_FALSE(back->edge_frozen(1));
  for (size_t cut : {size_t{3}, w.bytes().size() / 2, w.bytes().size() - 1}) {
    const std::string part = w.bytes().substr(0, cut);
    ByteReader rr(part, 0, "net");
    EXPECT_FALSE(NeuralNet::Get(rr, "net").ok()) << cut;
  }
  std::string bad = w.bytes();
  bad[4 + 4 + 1 + 4] = 9;  // the first group's role byte
  ByteReader rb(bad, 0, "net");
  EXPECT_FALSE(NeuralNet::Get(rb, "net").ok());
}

TEST(NeuralNetTest, BadInputIsAnError) {
  auto net = NeuralNet::Create(TestGraph(), 1);
  ASSERT_TRUE(net.ok());
  NnBatchData d = TestData(10, 1);
  d.inputs[0](3, 2) = std::nanf("");
  EXPECT_FALSE(net->Loss(d).ok());
  d = TestData(10, 1);
  d.targets[0].classes[0] = 3;
  EXPECT_FALSE(net->Loss(d).ok());
  d = TestData(10, 1);
  d.targets[1].values.conservativeResize(9, 2);
  EXPECT_FALSE(net->Loss(d).ok());
  NnGraph cyclic = TestGraph();
  cyclic.edges.push_back({5, 1});
  EXPECT_FALSE(NeuralNet::Create(cyclic, 1).ok());
  NnTrainOptions o;
  o.learning_rate = 0;
  EXPECT_FALSE(net->Train(TestData(10, 1), nullptr, o).ok());
}

}  // namespace
}  // namespace posecast
