#include "posecast/estimators/feature_blocks.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

#include "posecast/core/rng.h"
#include "posecast/estimators/model_file.h"
#include "posecast/estimators/pose_model.h"

namespace posecast {
namespace {

TEST(FeatureBlocks, VishLayoutIsVfhThenShapePerNode) {
  auto b = VishBlocks(7 * 597);
  ASSERT_TRUE(b.ok());
  ASSERT_EQ(b->size(), 14u);
  EXPECT_EQ((*b)[0].name, "node 0 vfh");
  EXPECT_EQ((*b)[0].offset, 0);
  EXPECT_EQ((*b)[0].length, 308);
  EXPECT_EQ((*b)[1].offset, 308);
  EXPECT_EQ((*b)[1].length, 289);
  EXPECT_EQ((*b)[1].group, 1);
  EXPECT_EQ((*b)[13].offset, 6 * 597 + 308);
  auto small = VishBlocks(3 * (308 + 9), 1);
  ASSERT_TRUE(small.ok());
  EXPECT_EQ(small->size(), 6u);
  auto bad = VishBlocks(1000);
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.status().message().find("597"), std::string::npos);
}

TEST(FeatureBlocks, ScalesEqualiseTheBlocksMeanPairDistance) {
  // two blocks of 2 columns: block 0 spread 10x block 1's
  const std::vector<FeatureBlock> blocks = {{"a", 0, 2, 0}, {"b", 2, 2, 1}};
  Rng rng(7);
  FeatureMatrix f(400, 4);
  for (Eigen::Index r = 0; r < f.rows(); ++r)
    for (int c = 0; c < 4; ++c) f(r, c) = static_cast<float>(rng.Uniform() * (c < 2 ? 10 : 1));
  auto m = MeanPairDistancesSq(f, blocks, 20000, 3);
  ASSERT_TRUE(m.ok());
  // E|x - y|^2 of U[0, s) per column is s^2 / 6; two columns
  EXPECT_NEAR((*m)(0), 2 * 100 / 6.0, 2.0);
  EXPECT_NEAR((*m)(1), 2 * 1 / 6.0, 0.02);
  const Eigen::VectorXf s = EqualisingScales(*m, blocks, {0.5, 1.0});
  const Eigen::VectorXf columns = BlockColumnScales(blocks, s, 4);
  EXPECT_EQ(columns(0), s(0));
  EXPECT_EQ(columns(3), s(1));
  const FeatureMatrix g = f * columns.asDiagonal();
  auto after = MeanPairDistancesSq(g, blocks, 20000, 3);
  ASSERT_TRUE(after.ok());
  EXPECT_NEAR((*after)(0), 0.5, 1e-4);  // the same pairs: exactly the target
  EXPECT_NEAR((*after)(1), 1.0, 1e-4);
  // a constant block gets scale 0 and no share: the other block of its group takes it all
  const std::vector<FeatureBlock> three = {{"a", 0, 2, 0}, {"b", 2, 2, 1}, {"c", 4, 2, 0}};
  const Eigen::VectorXf k = EqualisingScales(Eigen::Vector3d(0, 1, 4), three, {0.5, 1.0});
  EXPECT_EQ(k(0), 0.f);
  EXPECT_FLOAT_EQ(k(1), 1.f);
  EXPECT_FLOAT_EQ(k(2), std::sqrt(0.5f / 4));
  EXPECT_FALSE(MeanPairDistancesSq(f.topRows(1), blocks).ok());
}

// a VISH-shaped training set: 60 frames, one node of 308 + 9 values (shape_w = 1)
TrainingSet VishLike() {
  TrainingSet set;
  Rng rng(11);
  set.features.resize(60, 317);
  for (int r = 0; r < 60; ++r) {
    Pose15 p;
    for (int j = 0; j < kJointCount; ++j) p[j] = Eigen::Vector3d(r, j, 0.1 * r);
    set.poses.push_back(p);
    for (int c = 0; c < 317; ++c)
      set.features(r, c) = static_cast<float>(c < 308 ? 50 * rng.Uniform() : 3 + rng.Uniform());
  }
  return set;
}

TEST(FeatureBlocks, WeightedKnnModelScalesItsQueriesAndKeepsItsScalesOnDisk) {
  const TrainingSet set = VishLike();
  auto spec = ModelSpec::Parse("VISH:shape_w=1:knn", 1);
  ASSERT_TRUE(spec.ok()) << spec.status().ToString();
  auto model = TrainPoseModel(set, *spec, spec->feature);
  ASSERT_TRUE(model.ok()) << model.status().ToString();
  ASSERT_EQ(model->column_scales.size(), 317);
  // the shape block now weighs twice the VFH block: its scale is far above the VFH's
  EXPECT_GT(model->column_scales(308), 10 * model->column_scales(0));
  // a query equal to a training row finds it
  auto est = model->Estimate(set.features.row(17), 1);
  ASSERT_TRUE(est.ok());
  EXPECT_NEAR((*est)[0][0].x(), 17, 1e-9);
  // a new query is scaled before the search: row 10's shape with row 50's VFH is row 10 to the
  // weighted distance (the shape block weighs twice the VFH's) and row 50 to the plain one
  FeatureMatrix q = set.features.row(50);
  q.rightCols(9) = set.features.row(10).rightCols(9);
  for (int c = 0; c < 308; ++c) q(0, c) += 0.5f;
  auto weighted = model->Estimate(q, 1);
  ASSERT_TRUE(weighted.ok());
  auto by_hand = model->knn.Estimate(q * model->column_scales.asDiagonal());
  ASSERT_TRUE(by_hand.ok());
  EXPECT_EQ((*weighted)[0][0].x(), (*by_hand)[0][0].x());
  EXPECT_NEAR((*weighted)[0][0].x(), 10, 1e-9);
  // the file round trip keeps the scales and the estimates; version 4
  auto bytes = SerializeModel(*model);
  ASSERT_TRUE(bytes.ok());
  uint32_t version = 0;
  std::memcpy(&version, bytes->data() + 12, 4);
  EXPECT_EQ(version, 4u);
  auto loaded = ParseModel(*bytes, "w.model");
  ASSERT_TRUE(loaded.ok()) << loaded.status().ToString();
  EXPECT_EQ(loaded->column_scales, model->column_scales);
  EXPECT_EQ(*SerializeModel(*loaded), *bytes);
  // plain concatenation: no scales, version 1 bytes as before
  spec->vish_alpha = 0;
  auto plain = TrainPoseModel(set, *spec, spec->feature);
  ASSERT_TRUE(plain.ok());
  EXPECT_EQ(plain->column_scales.size(), 0);
  auto plain_est = plain->Estimate(q, 1);
  ASSERT_TRUE(plain_est.ok());
  EXPECT_NEAR((*plain_est)[0][0].x(), 50, 1e-9);
  auto plain_bytes = SerializeModel(*plain);
  std::memcpy(&version, plain_bytes->data() + 12, 4);
  EXPECT_EQ(version, 1u);
  // a query of the wrong width is refused, naming both widths
  auto wrong = model->Estimate(FeatureMatrix::Zero(1, 5), 1);
  ASSERT_FALSE(wrong.ok());
  EXPECT_NE(wrong.status().message().find("317"), std::string::npos);
}

TEST(FeatureBlocks, DamagedScalesAreRejected) {
  const TrainingSet set = VishLike();
  auto spec = ModelSpec::Parse("VISH:shape_w=1:knn", 1);
  auto model = TrainPoseModel(set, *spec, spec->feature);
  ASSERT_TRUE(model.ok());
  // a file whose scale 3 reads -1 under a valid checksum: the scales end the payload
  auto good = SerializeModel(*model);
  ASSERT_TRUE(good.ok());
  // the writer refuses a negative scale
  model->column_scales(3) = -1;
  auto refused = SerializeModel(*model);
  ASSERT_FALSE(refused.ok());
  EXPECT_NE(refused.status().message().find("column scale 3"), std::string::npos);
  std::string bytes = *good;
  const float minus_one = -1.f;
  std::memcpy(&bytes[bytes.size() - 317 * 4 + 3 * 4], &minus_one, 4);
  const uint32_t crc =
      Crc32(bytes.data() + kModelFileHeaderBytes, bytes.size() - kModelFileHeaderBytes);
  std::memcpy(&bytes[24], &crc, 4);
  auto loaded = ParseModel(bytes, "neg.model");
  ASSERT_FALSE(loaded.ok());
  EXPECT_NE(loaded.status().message().find("neg.model: column scale 3"), std::string::npos)
      << loaded.status().message();
  // the same with a NaN, and with the count of scales wrong
  const float nan = std::nanf("");
  std::memcpy(&bytes[bytes.size() - 317 * 4 + 3 * 4], &nan, 4);
  uint32_t crc2 = Crc32(bytes.data() + kModelFileHeaderBytes, bytes.size() - kModelFileHeaderBytes);
  std::memcpy(&bytes[24], &crc2, 4);
  EXPECT_FALSE(ParseModel(bytes, "nan.model").ok());
  bytes = *good;
  const uint32_t count = 316;
  std::memcpy(&bytes[bytes.size() - 317 * 4 - 4], &count, 4);
  crc2 = Crc32(bytes.data() + kModelFileHeaderBytes, bytes.size() - kModelFileHeaderBytes);
  std::memcpy(&bytes[24], &crc2, 4);
  auto miscounted = ParseModel(bytes, "count.model");
  ASSERT_FALSE(miscounted.ok());
  EXPECT_NE(miscounted.status().message().find("316 column scales"), std::string::npos)
      << miscounted.status().message();
}

}  // namespace
}  // namespace posecast
