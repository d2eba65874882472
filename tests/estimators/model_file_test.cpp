#include "posecast/estimators/model_file.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>

#include "posecast/core/rng.h"

namespace posecast {
namespace {

struct Data {
  FeatureMatrix features;
  std::vector<Pose15> poses;
};

Data MakeData(int n, int d, uint64_t seed) {
  Rng rng(seed);
  Data t;
  t.features.resize(n, d);
  for (int i = 0; i < n; ++i) {
    for (int k = 0; k < d; ++k) t.features(i, k) = static_cast<float>(rng.Normal());
    t.features(i, i % d) += 3.0f;
    Pose15 p;
    for (int j = 0; j < kJointCount; ++j)
      p[j] = Eigen::Vector3d((i % d) * 0.3 + 0.01 * rng.Normal(), j * 0.1, rng.Uniform());
    t.poses.push_back(p);
  }
  return t;
}

PoseModel KnnModel() {
  const Data d = MakeData(20, 6, 1);
  PoseModel m;
  m.feature_name = "vish";
  m.feature_params = "levels=2;cuboids=6;w=8";
  m.kind = ModelKind::kKnn;
  m.knn = *KnnPoseEstimator::Train(d.features, d.poses, 3);
  return m;
}

PoseModel SvmModel() {
  const Data d = MakeData(60, 6, 2);
  PoseModel m;
  m.feature_name = "vfh";
  m.feature_params = "bins=308";
  m.kind = ModelKind::kSvm;
  SvmOptions o;
  o.prototypes = 6;
  m.svm = std::move(SvmPoseEstimator::Train(d.features, d.poses, o)).value();
  return m;
}

std::string TempPath(const std::string& name) {
  return (std::filesystem::temp_directory_path() / ("posecast_model_test_" + name)).string();
}

TEST(ModelFile, HeaderLayout) {
  const std::string bytes = *SerializeModel(KnnModel());
  EXPECT_EQ(bytes.substr(0, 12), std::string("POSECASTMDL\0", 12));
  EXPECT_EQ(static_cast<uint8_t>(bytes[12]), 1);  // exact k-NN keeps version 1
  EXPECT_EQ(bytes[13], 0);
  uint64_t payload = 0;
  for (int i = 0; i < 8; ++i) payload |= uint64_t(uint8_t(bytes[16 + i])) << (8 * i);
  EXPECT_EQ(payload, bytes.size() - kModelFileHeaderBytes);
  // feature name length 4, then "vish"
  EXPECT_EQ(static_cast<uint8_t>(bytes[32]), 4);
  EXPECT_EQ(bytes.substr(36, 4), "vish");
  // 20 x 6 floats + 20 x 45 doubles after the strings and the fixed fields
  EXPECT_EQ(payload, 4 + 4 + 4 + 22 + 1 + 4 + 4 + 4 + 8 + 20 * 6 * 4 + 20 * 45 * 8);
}

TEST(ModelFile, KnnRoundTripIsBitIdentical) {
  const PoseModel m = KnnModel();
  const std::string path = TempPath("knn.pcmodel");
  ASSERT_TRUE(SaveModel(path, m).ok());
  auto loaded = LoadModel(path);
  ASSERT_TRUE(loaded.ok()) << loaded.status().ToString();
  EXPECT_EQ(loaded->feature_name, "vish");
  EXPECT_EQ(loaded->feature_params, m.feature_params);
  EXPECT_EQ(loaded->kind, ModelKind::kKnn);
  EXPECT_EQ(loaded->knn.k(), 3);
  EXPECT_EQ(*SerializeModel(*loaded), *SerializeModel(m));
  const Data q = MakeData(10, 6, 9);
  auto a = m.Estimate(q.features), b = loaded->Estimate(q.features);
  ASSERT_TRUE(a.ok() && b.ok());
  for (size_t i = 0; i < a->size(); ++i)
    for (int j = 0; j < kJointCount; ++j) EXPECT_EQ((*a)[i][j], (*b)[i][j]);
  std::remove(path.c_str());
}

TEST(ModelFile, SvmRoundTripIsBitIdentical) {
  const PoseModel m = SvmModel();
  const std::string path = TempPath("svm.pcmodel");
  ASSERT_TRUE(SaveModel(path, m).ok());
  auto loaded = LoadModel(path);
  ASSERT_TRUE(loaded.ok()) << loaded.status().ToString();
  EXPECT_EQ(loaded->kind, ModelKind::kSvm);
  EXPECT_EQ(loaded->svm.prototypes().size(), 6u);
  EXPECT_EQ(*SerializeModel(*loaded), *SerializeModel(m));
  const Data q = MakeData(30, 6, 10);
  EXPECT_EQ(*loaded->svm.Classify(q.features), *m.svm.Classify(q.features));
  std::remove(path.c_str());
}

TEST(ModelFile, EveryFlippedByteIsDetected) {
  for (const PoseModel& m : {KnnModel(), SvmModel()}) {
    const std::string good = *SerializeModel(m);
    for (size_t i = 0; i < good.size(); ++i) {
      std::string bad = good;
      bad[i] ^= 0x10;
      auto r = ParseModel(bad, "m.pcmodel");
      ASSERT_FALSE(r.ok()) << "flipped byte " << i << " of " << good.size();
      EXPECT_EQ(r.status().message().rfind("m.pcmodel: ", 0), 0u) << r.status().message();
    }
    std::string payload_flip = good;
    payload_flip[kModelFileHeaderBytes + 5] ^= 1;
    EXPECT_NE(ParseModel(payload_flip, "m").status().message().find("checksum mismatch"),
              std::string::npos);
  }
}

TEST(ModelFile, EveryTruncationIsDetected) {
  for (const PoseModel& m : {KnnModel(), SvmModel()}) {
    const std::string good = *SerializeModel(m);
    for (size_t len = 0; len < good.size(); ++len) {
      auto r = ParseModel(good.substr(0, len), "m.pcmodel");
      ASSERT_FALSE(r.ok()) << "truncated at " << len;
      EXPECT_NE(r.status().message().find("truncated"), std::string::npos)
          << len << ": " << r.status().message();
    }
    EXPECT_NE(ParseModel(good + "x", "m").status().message().find("unexpected bytes"),
              std::string::npos);
  }
}

TEST(ModelFile, BadMagicAndNewerVersion) {
  std::string bytes = *SerializeModel(KnnModel());
  std::string magic = bytes;
  magic[0] = 'X';
  EXPECT_NE(ParseModel(magic, "a.bin").status().message().find("a.bin: not a posecast model file"),
            std::string::npos);
  std::string newer = bytes;
  newer[12] = static_cast<char>(kModelFileVersion + 1);
  auto r = ParseModel(newer, "b.pcmodel");
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().code(), StatusCode::kUnsupported);
  EXPECT_NE(r.status().message().find("b.pcmodel: format version " +
                                      std::to_string(kModelFileVersion + 1) + " is newer"),
            std::string::npos)
      << r.status().message();
}

TEST(ModelFile, MissingFileAndUntrainedModel) {
  auto r = LoadModel(TempPath("does_not_exist.pcmodel"));
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("does_not_exist.pcmodel"), std::string::npos);
  PoseModel empty;
  EXPECT_FALSE(SerializeModel(empty).ok());
  // a failed save leaves nothing behind
  EXPECT_FALSE(SaveModel(TempPath("no_such_dir/x.pcmodel"), KnnModel()).ok());
}

}  // namespace
}  // namespace posecast
