#include "posecast/estimators/amm.h"

#include <cstring>

#include <gtest/gtest.h>

#include "posecast/core/rng.h"
#include "posecast/estimators/model_file.h"
#include "posecast/estimators/pose_model.h"

namespace posecast {
namespace {

Pose15 PoseAt(double x) {
  Pose15 p;
  for (int j = 0; j < kJointCount; ++j) p[j] = Eigen::Vector3d(x, j, 0);
  return p;
}

// a classifier of one tree that always votes `label`
BaggedTrees Constant(int label, int classes) {
  CartTree t;
  t.classes = classes;
  t.nodes.resize(1);
  t.nodes[0].label = label;
  BaggedTrees bag;
  bag.classes = classes;
  bag.trees = {t};
  return bag;
}

TEST(ActionMixtureModel, OneActionIsTheInverseDistanceWeightedNearestNeighbour) {
  Rng rng(2);
  AmmDatabase db;
  db.features.resize(20, 4);
  for (int k = 0; k < 20; ++k) {
    for (int d = 0; d < 4; ++d) db.features(k, d) = static_cast<float>(rng.Normal());
    db.poses.push_back(PoseAt(k));
    db.actions.push_back(0);
  }
  AmmOptions o;
  auto amm = ActionMixtureModel::FromParts(
      {"walk"}, db, Constant(0, 1), ActionChain::FromGenerator(Eigen::MatrixXd::Zero(1, 1)), o);
  ASSERT_TRUE(amm.ok()) << amm.status().ToString();
  for (int q = 0; q < 10; ++q) {
    Eigen::VectorXf x(4);
    for (int d = 0; d < 4; ++d) x(d) = static_cast<float>(rng.Normal());
    auto e = amm->Estimate(x);
    ASSERT_TRUE(e.ok());
    Eigen::VectorXd w(20);
    int nearest = 0;
    for (int k = 0; k < 20; ++k) {
      const double d = (db.features.row(k).transpose() - x).cast<double>().norm();
      w(k) = 1.0 / (d + o.z);
      if (w(k) > w(nearest)) nearest = k;
    }
    EXPECT_EQ(e->key_pose, nearest);
    EXPECT_EQ(e->pose[0].x(), nearest);
    for (int k = 0; k < 20; ++k) EXPECT_NEAR(e->posterior(k), w(k) / w.sum(), 1e-5);
  }
}

TEST(ActionMixtureModel, BaseDistributionsOfAHandWorkedExample) {
  // key poses 0, 1 of action 0 and 2 of action 1 at distances 0.9, 1.9, 0.4 (z = 0.1):
  // w = (1, 0.5, 2), T = 3.5; S_0 = 1.5 + 2 / 2 = 2.5, S_1 = 2 + 1.5 / 2 = 2.75
  // p^f_0 = (0.4, 0.2, 0.4), p^f_1 = (0.5, 0.25, 2) / 2.75
  // one closed class with rates 0 -> 1 at 1, 1 -> 0 at 3: pi = (3/4, 1/4)
  // base_0 = (p^f_0 + 0.75 (p^f_0 + p^f_1)) / (its sum over poses 0 and 1), base_1 likewise
  AmmDatabase db;
  db.features = FeatureMatrix::Zero(3, 1);
  db.poses = {PoseAt(0), PoseAt(1), PoseAt(2)};
  db.actions = {0, 0, 1};
  Eigen::MatrixXd rates(2, 2);
  rates << 0, 1, 3, 0;
  auto amm = ActionMixtureModel::FromParts({"a", "b"}, db, Constant(0, 2),
                                           ActionChain::FromGenerator(ChainGenerator(rates)), {});
  ASSERT_TRUE(amm.ok()) << amm.status().ToString();
  Eigen::VectorXd d(3);
  d << 0.9, 1.9, 0.4;
  const Eigen::MatrixXd base = amm->BaseDistributions(d);
  EXPECT_NEAR(base(0, 0), 0.836364 / 1.254545, 1e-5);
  EXPECT_NEAR(base(1, 0), 0.418182 / 1.254545, 1e-5);
  EXPECT_NEAR(base(2, 0), 1.245455 / 1.254545, 1e-5);
  EXPECT_NEAR(base(0, 1), 0.327273 / 1.009091, 1e-5);
  EXPECT_NEAR(base(1, 1), 0.163636 / 1.009091, 1e-5);
  EXPECT_NEAR(base(2, 1), 1.0, 1e-12);
  // Eq. (3.19): each column sums to 1 over its own action's key poses
  EXPECT_NEAR(base(0, 0) + base(1, 0), 1.0, 1e-12);
}

TEST(ActionMixtureModel, RejectsInconsistentParts) {
  AmmDatabase db;
  db.features = FeatureMatrix::Zero(2, 1);
  db.poses = {PoseAt(0), PoseAt(1)};
  db.actions = {0, 2};
  const ActionChain chain = ActionChain::FromGenerator(Eigen::MatrixXd::Zero(2, 2));
  EXPECT_FALSE(ActionMixtureModel::FromParts({"a", "b"}, db, Constant(0, 2), chain, {}).ok());
  db.actions = {0, 1};
  EXPECT_FALSE(ActionMixtureModel::FromParts({"a", "b"}, db, Constant(0, 3), chain, {}).ok());
  AmmOptions bad;
  bad.z = 0;
  EXPECT_FALSE(ActionMixtureModel::FromParts({"a", "b"}, db, Constant(0, 2), chain, bad).ok());
  auto ok = ActionMixtureModel::FromParts({"a", "b"}, db, Constant(0, 2), chain, {});
  ASSERT_TRUE(ok.ok());
  EXPECT_FALSE(ok->Estimate(Eigen::VectorXf::Zero(3)).ok());
}

// three actions, each two sequences of 30 frames: a feature that drifts along its own axis
TrainingSet Actions(uint64_t seed, int sequences_per_action) {
  Rng rng(seed);
  TrainingSet set;
  const char* names[] = {"jump", "run", "walk"};
  std::vector<std::vector<float>> rows;
  for (int a = 0; a < 3; ++a)
    for (int s = 0; s < sequences_per_action; ++s)
      for (int f = 0; f < 30; ++f) {
        std::vector<float> v(6);
        for (int d = 0; d < 6; ++d) v[d] = static_cast<float>(0.2 * rng.Normal());
        v[a] += 3.f + 0.05f * f;
        v[3 + a] += 0.1f * f;
        rows.push_back(v);
        set.poses.push_back(PoseAt(100 * a + f));
        set.meta.push_back(
            {std::string(names[a]) + "_" + std::to_string(s) + "_" + std::to_string(seed), f,
             names[a], "body", "clip"});
      }
  set.features.resize(rows.size(), 6);
  for (size_t r = 0; r < rows.size(); ++r)
    for (int d = 0; d < 6; ++d) set.features(r, d) = rows[r][d];
  return set;
}

TEST(ActionMixtureModel, TrainsAndEstimatesPosesOfTheRightAction) {
  const TrainingSet poses = Actions(1, 1), actions = Actions(2, 2), test = Actions(3, 1);
  AmmOptions o;
  o.bagging.trees = 9;
  auto amm = ActionMixtureModel::Train(poses, actions, o);
  ASSERT_TRUE(amm.ok()) << amm.status().ToString();
  EXPECT_EQ(amm->actions(), (std::vector<std::string>{"jump", "run", "walk"}));
  // the actions lie far apart: none is within tau of another, so each is its own class
  EXPECT_EQ(amm->chain().classes.size(), 3u);
  int right_action = 0;
  for (size_t r = 0; r < test.size(); ++r) {
    auto e = amm->Estimate(test.features.row(r).transpose());
    ASSERT_TRUE(e.ok());
    const int expected = static_cast<int>(r / 30);
    right_action += amm->database().actions[e->key_pose] == expected;
    EXPECT_NEAR(e->posterior.sum(), 1.0, 1e-9);
  }
  EXPECT_GE(right_action, 0.95 * test.size());
  // deterministic for the options' seeds
  auto again = ActionMixtureModel::Train(poses, actions, o);
  ASSERT_TRUE(again.ok());
  EXPECT_EQ(again->chain().q, amm->chain().q);
}

TEST(ActionDtwMatrix, SymmetricAndSmallerForSimilarActions) {
  const TrainingSet set = Actions(4, 2);
  std::vector<int> actions, order;
  std::vector<std::string> seqs;
  for (const FrameMetadata& m : set.meta) {
    actions.push_back(m.action == "jump" ? 0 : m.action == "run" ? 1 : 2);
    seqs.push_back(m.sequence);
    order.push_back(m.frame);
  }
  // make "run" a copy of "walk" shifted by a little: DTW(run, walk) is the smallest
  FeatureMatrix f = set.features;
  for (Eigen::Index r = 0; r < f.rows(); ++r)
    if (actions[r] == 1) f.row(r) = set.features.row(r + 60) + FeatureMatrix::Constant(1, 6, 0.01f);
  auto dtw = ActionDtwMatrix(f, actions, seqs, order, 3);
  ASSERT_TRUE(dtw.ok()) << dtw.status().ToString();
  EXPECT_TRUE(dtw->isApprox(dtw->transpose()));
  EXPECT_LT((*dtw)(1, 2), (*dtw)(0, 1));
  EXPECT_LT((*dtw)(1, 2), (*dtw)(0, 2));
  // DTW(run, walk): the mean over the 2 x 2 sequence pairs (rows 60-89, 90-119 and 120-149,
  // 150-179, each in frame order)
  double mean = 0;
  for (int s : {60, 90})
    for (int t : {120, 150})
      mean += *NormalisedDtw(f.block(s, 0, 30, 6).transpose(), f.block(t, 0, 30, 6).transpose());
  EXPECT_NEAR((*dtw)(1, 2), mean / 4, 1e-5);
  // a sequence against its own copy shifted by 0.01 in each of 6 dimensions
  EXPECT_NEAR(*NormalisedDtw(f.block(60, 0, 30, 6).transpose(), f.block(120, 0, 30, 6).transpose()),
              0.01 * std::sqrt(6.0), 1e-4);
}

// a pose model trained through the model choice, as `posecast train --model VISH:amm` does
PoseModel TrainedAmmModel(bool kinematic) {
  TrainingSet set = Actions(7, 3);
  PoseModel m;
  ModelSpec spec;
  spec.kind = ModelKind::kAmm;
  spec.kinematic = kinematic;
  spec.amm.bagging.trees = 5;
  const TrainingSet poses = Actions(8, 1), actions = Actions(9, 2);
  auto amm = ActionMixtureModel::Train(poses, actions, spec.amm);
  EXPECT_TRUE(amm.ok()) << amm.status().ToString();
  m.feature_name = "vish";
  m.feature_params = "test";
  m.kind = ModelKind::kAmm;
  m.amm = std::make_shared<ActionMixtureModel>(std::move(amm).value());
  if (kinematic) {
    auto km = KinematicModel::Fit(set.poses);
    EXPECT_TRUE(km.ok()) << km.status().ToString();
    m.kinematic = std::make_shared<KinematicModel>(std::move(km).value());
  }
  return m;
}

TEST(AmmModelFile, RoundTripGivesTheSameEstimates) {
  for (bool kinematic : {false, true}) {
    const PoseModel m = TrainedAmmModel(kinematic);
    auto bytes = SerializeModel(m);
    ASSERT_TRUE(bytes.ok()) << bytes.status().ToString();
    auto loaded = ParseModel(*bytes, "amm.model");
    ASSERT_TRUE(loaded.ok()) << loaded.status().ToString();
    EXPECT_EQ(loaded->kind, ModelKind::kAmm);
    EXPECT_EQ(loaded->kinematic != nullptr, kinematic);
    // the same bytes again, and the same poses for every query
    EXPECT_EQ(*SerializeModel(*loaded), *bytes);
    const TrainingSet test = Actions(10, 1);
    auto a = m.Estimate(test.features, 2);
    auto b = loaded->Estimate(test.features, 1);
    ASSERT_TRUE(a.ok() && b.ok());
    for (size_t q = 0; q < a->size(); ++q)
      for (int j = 0; j < kJointCount; ++j) EXPECT_EQ((*a)[q][j], (*b)[q][j]);
  }
}

TEST(AmmModelFile, DamagedTreesAreRejectedWithAClearError) {
  PoseModel m = TrainedAmmModel(false);
  // a split whose child points back at the root: a valid CRC over an invalid tree
  auto amm = std::make_shared<ActionMixtureModel>(*m.amm);
  BaggedTrees bag = amm->classifier();
  ASSERT_FALSE(bag.trees[0].nodes[0].leaf());
  bag.trees[0].nodes[0].left = 0;
  auto broken = ActionMixtureModel::FromParts(amm->actions(), amm->database(), bag, amm->chain(),
                                              amm->options());
  ASSERT_TRUE(broken.ok());
  m.amm = std::make_shared<ActionMixtureModel>(std::move(broken).value());
  auto bytes = SerializeModel(m);
  ASSERT_TRUE(bytes.ok());
  auto loaded = ParseModel(*bytes, "broken.model");
  ASSERT_FALSE(loaded.ok());
  EXPECT_NE(loaded.status().message().find("broken.model: tree 0 node 0"), std::string::npos)
      << loaded.status().message();
}

// found by the model fuzzer (tests/fuzz/corpus/model/regression-amm-tree-without-nodes.pcm): a
// tree of zero nodes was an error without a message
TEST(AmmModelFile, ATreeWithoutNodesIsNamed) {
  PoseModel m = TrainedAmmModel(false);
  auto bytes = SerializeModel(m);
  ASSERT_TRUE(bytes.ok());
  // the first tree's node count follows the tree count; find it as the count of the trained tree
  const BaggedTrees& bag = m.amm->classifier();
  const uint32_t trees = static_cast<uint32_t>(bag.trees.size());
  const uint32_t nodes = static_cast<uint32_t>(bag.trees[0].nodes.size());
  std::string counts(8, '\0');
  std::memcpy(&counts[0], &trees, 4);
  std::memcpy(&counts[4], &nodes, 4);
  const size_t at = bytes->find(counts, kModelFileHeaderBytes);
  ASSERT_NE(at, std::string::npos);
  std::string damaged = *bytes;
  std::memset(&damaged[at + 4], 0, 4);
  // a valid header for the damaged payload
  const uint32_t crc =
      Crc32(damaged.data() + kModelFileHeaderBytes, damaged.size() - kModelFileHeaderBytes);
  std::memcpy(&damaged[24], &crc, 4);
  auto loaded = ParseModel(damaged, "treeless.model");
  ASSERT_FALSE(loaded.ok());
  EXPECT_EQ(loaded.status().message(), "treeless.model: tree 0 has no nodes");
}

TEST(AmmModelFile, TrainPoseModelSplitsTheDatabasesAndParsesTheModelName) {
  auto spec = ModelSpec::Parse("VISH:amm+kinematic");
  ASSERT_TRUE(spec.ok()) << spec.status().ToString();
  EXPECT_EQ(spec->kind, ModelKind::kAmm);
  EXPECT_TRUE(spec->kinematic);
  EXPECT_STREQ(spec->model_name(), "amm+kinematic");
  EXPECT_STREQ(ModelSpec::Parse("vish:AMM")->model_name(), "amm");
  EXPECT_FALSE(ModelSpec::Parse("VISH:amm+kin").ok());
  spec->amm.bagging.trees = 5;
  spec->vish_alpha = 0;  // the made-up 6-value features are not VISH's blocks
  const TrainingSet set = Actions(11, 4);
  auto model = TrainPoseModel(set, *spec, spec->feature);
  ASSERT_TRUE(model.ok()) << model.status().ToString();
  ASSERT_TRUE(model->amm && model->kinematic);
  // 2/9 of the 360 frames are key poses
  EXPECT_EQ(model->amm->database().features.rows(), 80);
  // estimates land on the query's action
  const TrainingSet test = Actions(12, 1);
  auto est = model->Estimate(test.features, 0);
  ASSERT_TRUE(est.ok());
  int right = 0;
  for (size_t q = 0; q < est->size(); ++q)
    right += std::abs((*est)[q][0].x() - test.poses[q][0].x()) < 50;
  EXPECT_GE(right, 0.9 * est->size());
  // without metadata there are no actions to learn
  TrainingSet bare = set;
  bare.meta.clear();
  EXPECT_FALSE(TrainPoseModel(bare, *spec, spec->feature).ok());
}

}  // namespace
}  // namespace posecast
