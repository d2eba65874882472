#include "posecast/estimators/knn_index.h"

#include <gtest/gtest.h>

#include "posecast/core/rng.h"
#include "posecast/estimators/knn.h"
#include "posecast/estimators/model_file.h"
#include "posecast/estimators/pose_model.h"

namespace posecast {
namespace {

FeatureMatrix RandomFeatures(int n, int d, uint64_t seed) {
  Rng rng(seed);
  FeatureMatrix f(n, d);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < d; ++j) f(i, j) = static_cast<float>(rng.Uniform());
  return f;
}

// n points in `clusters` clusters in d dimensions: a centre in [0, 1)^d, a 4-dimensional spread
// of 0.3 along the cluster's own random axes, and noise of 0.01 (as features of a few poses that
// vary smoothly); the same seed gives the same clusters, `sample_seed` the points
FeatureMatrix Clustered(int n, int d, int clusters, uint64_t seed, uint64_t sample_seed = 0) {
  const FeatureMatrix centres = RandomFeatures(clusters, d, seed);
  const FeatureMatrix axes = RandomFeatures(clusters * 4, d, seed + 1);
  Rng rng(seed + 2 + sample_seed);
  FeatureMatrix f(n, d);
  for (int i = 0; i < n; ++i) {
    const int c = static_cast<int>(rng.UniformInt(clusters));
    f.row(i) = centres.row(c);
    for (int a = 0; a < 4; ++a)
      f.row(i) += static_cast<float>(0.3 * (rng.Uniform() - 0.5)) * axes.row(c * 4 + a);
    for (int j = 0; j < d; ++j) f(i, j) += static_cast<float>(0.01 * rng.Normal());
  }
  return f;
}

std::vector<Pose15> Poses(int n) {
  std::vector<Pose15> p(n);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < kJointCount; ++j) p[i][j] = Eigen::Vector3d(i, j, 0.5 * i);
  return p;
}

// the share of the exact k neighbours that `got` found
double Recall(const std::vector<std::vector<Neighbour>>& exact,
              const std::vector<std::vector<Neighbour>>& got) {
  int found = 0, all = 0;
  for (size_t q = 0; q < exact.size(); ++q)
    for (const Neighbour& e : exact[q]) {
      ++all;
      for (const Neighbour& g : got[q]) found += g.index == e.index;
    }
  return static_cast<double>(found) / all;
}

std::vector<std::vector<Neighbour>> IndexNeighbours(const FeatureMatrix& db, const FeatureMatrix& q,
                                                    const std::string& spec, int k) {
  auto est = KnnPoseEstimator::Train(db, Poses(static_cast<int>(db.rows())), k,
                                     *KnnIndexSpec::Parse(spec));
  EXPECT_TRUE(est.ok()) << spec << ": " << est.status().message();
  if (!est.ok()) return {};
  return *est->Neighbours(q);
}

TEST(KnnIndex, FaissFlatReturnsTheBruteForceNeighbours) {
  const FeatureMatrix db = RandomFeatures(2000, 64, 1), q = RandomFeatures(40, 64, 2);
  const auto ref = NearestNeighboursBruteForce(db, q, 5);
  auto index = KnnIndex::Build(db, *KnnIndexSpec::Parse("index=flat"));
  ASSERT_TRUE(index.ok()) << index.status().message();
  const auto ids = (*index)->Search(q, 5, 1);
  for (size_t r = 0; r < ref.size(); ++r)
    for (int j = 0; j < 5; ++j) EXPECT_EQ(ids[r][j], ref[r][j].index) << r << " " << j;
  // through the estimator the distances are re-scored exactly: equal bit for bit
  const auto got = IndexNeighbours(db, q, "index=flat", 5);
  for (size_t r = 0; r < ref.size(); ++r)
    for (int j = 0; j < 5; ++j) {
      EXPECT_EQ(got[r][j].index, ref[r][j].index);
      EXPECT_EQ(got[r][j].distance_sq, ref[r][j].distance_sq);
    }
}

TEST(KnnIndex, ApproximateIndexesFindMostNeighboursOfClusteredData) {
  const FeatureMatrix db = Clustered(4000, 96, 50, 3), q = Clustered(100, 96, 50, 3, 1);
  const auto ref = NearestNeighboursBruteForce(db, q, 3);
  EXPECT_GE(Recall(ref, IndexNeighbours(db, q, "index=fp16", 3)), 0.99);  // rounding near ties
  EXPECT_GE(Recall(ref, IndexNeighbours(db, q, "index=hnsw;m=16", 3)), 0.95);
  EXPECT_GE(Recall(ref, IndexNeighbours(db, q, "index=ivf;nlist=50;nprobe=5", 3)), 0.9);
  EXPECT_GE(Recall(ref, IndexNeighbours(db, q, "index=ivfpq;nlist=50;nprobe=5;refine=8", 3)), 0.8);
  // a 1-probe IVF over many lists must miss some: the bound above can fail
  EXPECT_LT(Recall(ref, IndexNeighbours(db, q, "index=ivf;nlist=100;nprobe=1", 3)), 1.0);
}

TEST(KnnIndex, PcaKeepsDistancesOfDataInASubspace) {
  // 300 points in a 4-dimensional subspace of R^30, offset from the origin
  const FeatureMatrix coeff = RandomFeatures(300, 4, 5), axes = RandomFeatures(4, 30, 6);
  FeatureMatrix x = coeff * axes;
  x.rowwise() += Eigen::RowVectorXf::Constant(30, 2.0f);
  auto pca = LearnPca(x, 4, 7);
  ASSERT_TRUE(pca.ok());
  const FeatureMatrix z = pca->Project(x);
  for (int i = 0; i < 20; ++i) {
    const double full = (x.row(i) - x.row(i + 1)).norm(), low = (z.row(i) - z.row(i + 1)).norm();
    EXPECT_NEAR(low, full, 1e-3 * full + 1e-4) << i;
  }
  EXPECT_NEAR((pca->basis * pca->basis.transpose() - Eigen::MatrixXf::Identity(4, 4)).norm(), 0,
              1e-4);
  EXPECT_FALSE(LearnPca(x, 31, 7).ok());
}

TEST(KnnIndex, BuildsAreDeterministic) {
  const FeatureMatrix db = Clustered(3000, 64, 40, 8), q = Clustered(50, 64, 40, 8, 1);
  for (const char* spec : {"index=hnsw;m=8;ef_search=16", "index=ivfpq;nlist=40;nprobe=2",
                           "index=ivf;nlist=60;nprobe=3;pca=12"}) {
    auto a = KnnIndex::Build(db, *KnnIndexSpec::Parse(spec));
    auto b = KnnIndex::Build(db, *KnnIndexSpec::Parse(spec));
    ASSERT_TRUE(a.ok() && b.ok()) << spec;
    EXPECT_EQ((*a)->Search(q, 10, 2), (*b)->Search(q, 10, 1)) << spec;
    EXPECT_EQ((*a)->memory_bytes(), (*b)->memory_bytes()) << spec;
  }
}

TEST(KnnIndex, ModelFileRoundTripRebuildsTheIndex) {
  const FeatureMatrix db = Clustered(600, 32, 10, 10), q = Clustered(30, 32, 10, 10, 1);
  PoseModel m;
  m.feature_name = "vish";
  m.kind = ModelKind::kKnn;
  m.knn = *KnnPoseEstimator::Train(db, Poses(600), 3, *KnnIndexSpec::Parse("index=ivf;nprobe=2"));
  EXPECT_EQ(m.knn.index_spec().nlist, 15);  // min(sqrt(600), 600 / 39) resolved at build
  const std::string bytes = *SerializeModel(m);
  EXPECT_EQ(static_cast<uint8_t>(bytes[12]), 2);
  auto back = ParseModel(bytes, "m.pcm");
  ASSERT_TRUE(back.ok()) << back.status().message();
  EXPECT_EQ(back->knn.index_spec().ToString(),
            "index=ivf;nlist=15;nprobe=2;pca=0;refine=1;seed=2016");
  EXPECT_EQ(*SerializeModel(*back), bytes);
  const auto a = *m.knn.Neighbours(q), b = *back->knn.Neighbours(q);
  for (size_t r = 0; r < a.size(); ++r)
    for (size_t j = 0; j < a[r].size(); ++j) EXPECT_EQ(a[r][j].index, b[r][j].index);
  // a damaged index spec is named
  std::string broken = bytes;
  const size_t at = broken.find("index=ivf");
  broken.replace(at, 9, "index=kdt");
  auto bad = ParseModel(broken, "m.pcm");
  EXPECT_FALSE(bad.ok());  // the checksum catches it first
  // the exact default stays a version-1 file
  m.knn = *KnnPoseEstimator::Train(db, Poses(600), 3);
  EXPECT_EQ(static_cast<uint8_t>((*SerializeModel(m))[12]), 1);
}

TEST(KnnIndex, BadSpecsNameTheKeyAndWhatWasExpected) {
  auto msg = [](const std::string& s) { return KnnIndexSpec::Parse(s).status().message(); };
  EXPECT_EQ(msg("index=annoy"),
            "k-NN index key 'index': 'annoy' must be one of exact, flat, fp16, hnsw, ivf, ivfpq");
  EXPECT_EQ(msg("index=hnsw;m=1"), "k-NN index key 'm': '1' must be a whole number in [2, 512]");
  EXPECT_EQ(msg("index=ivf;nprobe=0"), "k-NN index key 'nprobe': '0' must be a whole number >= 1");
  EXPECT_EQ(msg("index=ivf;nprobe=-2"),
            "k-NN index key 'nprobe': '-2' must be a whole number >= 1");
  EXPECT_NE(msg("index=flat;colour=red").find("unknown key 'colour'"), std::string::npos);
  EXPECT_NE(msg("pca=16").find("needs index="), std::string::npos);
  EXPECT_NE(msg("index=exact;pca=16").find("pca and refine need an index"), std::string::npos);
  EXPECT_NE(msg("index=hnsw;ef_search").find("expected key=value"), std::string::npos);
  EXPECT_TRUE(KnnIndexSpec::Parse("").ok());
  EXPECT_TRUE(KnnIndexSpec::Parse("index=exact")->exact());

  auto spec = ModelSpec::Parse("VISH:knn:index=hnsw;ef_search=128;pca=64", 3);
  ASSERT_TRUE(spec.ok()) << spec.status().message();
  EXPECT_EQ(spec->knn_index.kind, KnnIndexKind::kHnsw);
  EXPECT_EQ(spec->knn_index.ef_search, 128);
  EXPECT_EQ(spec->knn_index.pca, 64);
  EXPECT_EQ(spec->knn_index.Label(), "hnsw+pca64");
  EXPECT_TRUE(ModelSpec::Parse("VISH:knn", 3)->knn_index.exact());
  EXPECT_TRUE(ModelSpec::Parse("VISH:splits=3x2:KNN:index=flat", 3).ok());
  auto bad = ModelSpec::Parse("VISH:knn:index=hnsw;ef_search=x", 3);
  EXPECT_EQ(bad.status().message(),
            "--model 'VISH:knn:index=hnsw;ef_search=x': k-NN index key 'ef_search': 'x' must be "
            "a whole number in [1, 65536]");

  // specs that do not fit the data fail at build
  const FeatureMatrix db = RandomFeatures(300, 24, 12);
  auto too_wide = KnnIndex::Build(db, *KnnIndexSpec::Parse("index=flat;pca=25"));
  EXPECT_NE(too_wide.status().message().find("'pca' must be in [1, min(N, D)] = [1, 24]"),
            std::string::npos);
  auto pq = KnnIndex::Build(db, *KnnIndexSpec::Parse("index=ivfpq;pq_m=5"));
  EXPECT_NE(pq.status().message().find("'pq_m' 5 must divide the searched dimension 24"),
            std::string::npos);
  auto lists = KnnIndex::Build(db, *KnnIndexSpec::Parse("index=ivf;nlist=301"));
  EXPECT_NE(lists.status().message().find("'nlist' 301 exceeds the 300 training rows"),
            std::string::npos);
}

}  // namespace
}  // namespace posecast
