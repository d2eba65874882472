#include "posecast/estimators/nn_amm.h"

#include <gtest/gtest.h>

#include "posecast/core/rng.h"
#include "posecast/estimators/model_file.h"
#include "posecast/estimators/pose_model.h"

namespace posecast {
namespace {

// frames of three actions: each action's poses move along its own direction from its own base
// pose; the feature is a fixed random linear map of the pose plus noise
TrainingSet Frames(int per_action, uint64_t seed, int dim = 40) {
  Rng map_rng(99);  // the same map for every set
  Eigen::MatrixXd map(dim, 45);
  for (Eigen::Index i = 0; i < map.size(); ++i) map.data()[i] = map_rng.Normal();
  Rng rng(seed);
  TrainingSet s;
  s.features.resize(3 * per_action, dim);
  const char* names[3] = {"jump", "walk", "wave"};
  for (int a = 0; a < 3; ++a)
    for (int i = 0; i < per_action; ++i) {
      const double t = rng.Uniform(-1, 1);
      Pose15 p;
      Eigen::VectorXd flat(45);
      for (int j = 0; j < kJointCount; ++j) {
        p[j] = Eigen::Vector3d(0.1 * j + a, 0.2 * a + t * 0.3 * (j % 3 == a), 3 + 0.1 * t * a);
        flat.segment<3>(3 * j) = p[j];
      }
      const int row = a * per_action + i;
      Eigen::VectorXd f = map * flat;
      for (int d = 0; d < dim; ++d) f[d] += 0.05 * rng.Normal();
      s.features.row(row) = f.cast<float>().transpose();
      s.poses.push_back(p);
      FrameMetadata m;
      m.action = names[a];
      m.sequence = names[a];
      m.frame = i;
      s.meta.push_back(m);
    }
  return s;
}

double MeanError(const std::vector<Pose15>& est, const TrainingSet& truth) {
  double sum = 0;
  for (size_t i = 0; i < est.size(); ++i)
    for (int j = 0; j < kJointCount; ++j) sum += (est[i][j] - truth.poses[i][j]).norm();
  return sum / (est.size() * kJointCount);
}

double MeanPoseError(const TrainingSet& train, const TrainingSet& test) {
  Pose15 mean;
  for (auto& j : mean) j.setZero();
  for (const Pose15& p : train.poses)
    for (int j = 0; j < kJointCount; ++j) mean[j] += p[j] / train.size();
  return MeanError(std::vector<Pose15>(test.size(), mean), test);
}

NnAmmOptions Options(NnAmmKind kind, int components) {
  NnAmmOptions o;
  o.kind = kind;
  o.input_components = components;
  o.train.epochs = 100;
  o.train.learning_rate = 3e-3;
  // the three actions' poses lie on three segments: at depth 2 the root link's coefficient is
  // 1 / sqrt(3) (two children links as long as itself), so the dissertation's 0.6 would keep
  // one prototype; 0 keeps only the clusters of equal links
  o.threshold = 0;
  o.threads = 2;
  return o;
}

class NnAmmKinds : public ::testing::TestWithParam<std::pair<NnAmmKind, int>> {};

TEST_P(NnAmmKinds, LearnsPosesAndActionsFarBetterThanTheMeanPose) {
  const TrainingSet keys = Frames(30, 1), train = Frames(80, 2), val = Frames(20, 3),
                    test = Frames(30, 4);
  NnAmmReport rep;
  auto m = NnAmmModel::Train(keys, train, val, Options(GetParam().first, GetParam().second), &rep);
  ASSERT_TRUE(m.ok()) << m.status().message();
  EXPECT_EQ(rep.key_poses, 90);
  EXPECT_EQ(rep.parts.size(), 2u);  // Fig. 4.10: two parts
  Eigen::MatrixXd votes;
  auto est = m->Estimate(test.features, 1, &votes);
  ASSERT_TRUE(est.ok()) << est.status().message();
  const double err = MeanError(*est, test), baseline = MeanPoseError(train, test);
  EXPECT_LT(err, 0.25 * baseline) << "error " << err << " m, the mean pose's " << baseline;
  ASSERT_EQ(votes.rows(), test.features.rows());
  ASSERT_EQ(votes.cols(), 3);
  int right = 0;
  for (Eigen::Index r = 0; r < votes.rows(); ++r) {
    Eigen::Index a = 0;
    votes.row(r).maxCoeff(&a);
    right += m->actions()[static_cast<size_t>(a)] == test.meta[static_cast<size_t>(r)].action;
    EXPECT_NEAR(votes.row(r).sum(), 1.0, 1e-5);
  }
  EXPECT_GT(right, 85);
}

INSTANTIATE_TEST_SUITE_P(Kinds, NnAmmKinds,
                         ::testing::Values(std::make_pair(NnAmmKind::kNnAmm, 0),
                                           std::make_pair(NnAmmKind::kNnAmm, 16),
                                           std::make_pair(NnAmmKind::kNndAmm, 0),
                                           std::make_pair(NnAmmKind::kNndAmm, 16)));

TEST(NndAmm, PrototypesAreClusterMeansFixedInTheOutputEdgeAndFewerWithALargerThreshold) {
  const TrainingSet keys = Frames(30, 1), train = Frames(40, 2), val = Frames(10, 3);
  NnAmmOptions o = Options(NnAmmKind::kNndAmm, 0);
  o.train.epochs = 5;
  o.threshold = 0;
  auto all = NnAmmModel::Train(keys, train, val, o);
  o.threshold = 1.0;
  auto few = NnAmmModel::Train(keys, train, val, o);
  ASSERT_TRUE(all.ok() && few.ok());
  EXPECT_LT(few->key_poses().size(), all->key_poses().size());
  EXPECT_GE(few->key_poses().size(), 1u);
  // Y' -> J holds the prototypes after training, and J has no bias
  const NnGraph& g = few->net().graph();
  const int y = g.Find("Y"), j = g.Find("J");
  for (size_t e = 0; e < g.edges.size(); ++e)
    if (g.edges[e].from == y && g.edges[e].to == j) {
      EXPECT_TRUE(few->net().edge_frozen(static_cast<int>(e)));
      for (size_t k = 0; k < few->key_poses().size(); ++k)
        for (int q = 0; q < kJointCount; ++q)
          for (int c = 0; c < 3; ++c)
            EXPECT_FLOAT_EQ(
                few->net().weights(static_cast<int>(e))(static_cast<Eigen::Index>(k), 3 * q + c),
                static_cast<float>(few->key_poses()[k][q][c]));
    }
  EXPECT_EQ(few->net().bias(j).norm(), 0.0f);
}

TEST(NnAmmModelFile, TrainsThroughPoseModelSameBytesTwiceAndRoundTrips) {
  TrainingSet set = Frames(60, 5);
  for (int kind = 0; kind < 2; ++kind) {
    auto spec = ModelSpec::Parse(kind == 0 ? "VISH:nn-amm" : "VISH:nnd-amm");
    ASSERT_TRUE(spec.ok()) << spec.status().message();
    EXPECT_STREQ(spec->model_name(), kind == 0 ? "nn-amm" : "nnd-amm");
    spec->nn.input_components = 8;
    spec->nn.train.epochs = 10;
    spec->vish_alpha = 0;  // the test's features are not VISH blocks
    // a feature spec of matching dimension is not needed to train: name VISH, params as given
    auto a = TrainPoseModel(set, *spec, spec->feature);
    auto b = TrainPoseModel(set, *spec, spec->feature);
    ASSERT_TRUE(a.ok()) << a.status().message();
    ASSERT_TRUE(b.ok());
    auto bytes_a = SerializeModel(*a), bytes_b = SerializeModel(*b);
    ASSERT_TRUE(bytes_a.ok()) << bytes_a.status().message();
    EXPECT_EQ(*bytes_a, *bytes_b) << "training is not deterministic";
    auto back = ParseModel(*bytes_a, "m.pcm");
    ASSERT_TRUE(back.ok()) << back.status().message();
    EXPECT_EQ(back->kind, ModelKind::kNeural);
    EXPECT_EQ(back->actions(), a->actions());
    Eigen::MatrixXd va, vb;
    auto ea = a->Estimate(set.features, 1, &va), eb = back->Estimate(set.features, 1, &vb);
    ASSERT_TRUE(ea.ok() && eb.ok());
    for (size_t i = 0; i < ea->size(); ++i)
      for (int j = 0; j < kJointCount; ++j) EXPECT_EQ((*ea)[i][j], (*eb)[i][j]);
    EXPECT_EQ(va, vb);
    // every truncation is an error, never a crash
    for (size_t cut = 40; cut < bytes_a->size(); cut += bytes_a->size() / 23) {
      std::string part = bytes_a->substr(0, cut);
      EXPECT_FALSE(ParseModel(part, "m.pcm").ok()) << cut;
    }
  }
}

TEST(NnAmm, BadInputIsAnError) {
  const TrainingSet keys = Frames(5, 1), train = Frames(5, 2);
  NnAmmOptions o;
  o.input_components = -1;
  EXPECT_FALSE(NnAmmModel::Train(keys, train, {}, o).ok());
  o = NnAmmOptions();
  o.threshold = -1;
  EXPECT_FALSE(NnAmmModel::Train(keys, train, {}, o).ok());
  TrainingSet no_meta = train;
  no_meta.meta.clear();
  EXPECT_FALSE(NnAmmModel::Train(keys, no_meta, {}, NnAmmOptions()).ok());
  TrainingSet wrong = Frames(5, 2, 30);
  EXPECT_FALSE(NnAmmModel::Train(keys, wrong, {}, NnAmmOptions()).ok());
  NnAmmModel untrained;
  EXPECT_FALSE(untrained.Estimate(train.features).ok());
}

}  // namespace
}  // namespace posecast
