// The organised-image paths (NeighbourSearch::kImageWindow, EstimateNormalsImageWindow, VISH
// with frame_normals) against the k-d tree paths they stand in for, on synthetic SR4000 frames
// of a person with ToF-like depth noise and scattered flying pixels.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <set>

#include "posecast/core/rng.h"
#include "posecast/estimators/feature.h"
#include "posecast/estimators/model_file.h"
#include "posecast/estimators/pose_model.h"
#include "posecast/estimators/preprocessing.h"
#include "posecast/estimators/vfh.h"
#include "posecast/testing/synthetic_depth.h"

namespace posecast {
namespace {

// a person 2.5 m away with 4 mm depth noise, and 1 % of its pixels pushed 5-40 cm off the
// surface (mixed pixels between body and background)
DepthImage NoisyPerson(testing::StickPose pose, uint64_t seed) {
  DepthImage in =
      testing::RenderSynthetic(testing::StickFigure(pose), testing::Sr4000Camera(), 0.004, seed);
  Rng rng(seed + 100);
  for (float& d : in.depth_m)
    if (d > 0 && rng.Uniform(0, 1) < 0.01) d += static_cast<float>(rng.Uniform(0.05, 0.4));
  return in;
}

PointCloud PersonCloud(testing::StickPose pose, uint64_t seed) {
  PointCloud raw = *DepthToPointCloud(NoisyPerson(pose, seed));
  return CropToRegion(
      raw, WorldBox{Eigen::Vector3f(-1.5f, -1.f, 0.01f), Eigen::Vector3f(1.5f, 1.2f, 2.5f)});
}

std::set<int> Pixels(const PointCloud& c) { return {c.pixel_index.begin(), c.pixel_index.end()}; }

TEST(OrganisedOutliers, KeepAtLeast99PercentOfWhatPclKeeps) {
  for (auto pose : {testing::StickPose::kArmsDown, testing::StickPose::kBothArmsUp,
                    testing::StickPose::kLeftArmForward}) {
    const PointCloud cloud = PersonCloud(pose, 5);
    OutlierRemovalParams tree;
    OutlierRemovalParams window = tree;
    window.search = NeighbourSearch::kImageWindow;
    const std::set<int> a = Pixels(*RemoveOutliers(cloud, tree));
    const std::set<int> b = Pixels(*RemoveOutliers(cloud, window));
    std::vector<int> both;
    std::set_intersection(a.begin(), a.end(), b.begin(), b.end(), std::back_inserter(both));
    // the same decision for >= 99 % of the points, and most flying pixels removed by both
    const double agree = 1.0 - static_cast<double>(a.size() + b.size() - 2 * both.size()) /
                                   static_cast<double>(cloud.size());
    EXPECT_GE(agree, 0.99) << "pose " << static_cast<int>(pose) << ": kd-tree keeps " << a.size()
                           << ", window " << b.size() << ", both " << both.size() << " of "
                           << cloud.size();
    EXPECT_LT(b.size(), static_cast<size_t>(cloud.size()));
  }
}

TEST(OrganisedOutliers, WindowDistancesEqualTheExactOnesWhereTheWindowHoldsTheNeighbours) {
  const PointCloud cloud = PersonCloud(testing::StickPose::kArmsDown, 7);
  const std::vector<double> exact = MeanNeighbourDistancesBruteForce(cloud, 50);
  const std::vector<double> window = *MeanNeighbourDistancesImageWindow(cloud, 50, 5);
  int equal = 0;
  for (int i = 0; i < cloud.size(); ++i) {
    EXPECT_GE(window[i], exact[i] - 1e-6) << i;  // a subset can only give longer distances
    equal += std::abs(window[i] - exact[i]) < 1e-6;
  }
  // on the torso the 50 nearest lie within 5 pixels; along the 9 cm limbs some reach further,
  // which lengthens D a little without changing the keep/drop decision (test above)
  EXPECT_GE(equal, 0.8 * cloud.size()) << equal << " of " << cloud.size();
}

TEST(OrganisedOutliers, NeedPixelIndicesAndAValidWindow) {
  PointCloud loose = PersonCloud(testing::StickPose::kArmsDown, 1);
  loose.pixel_index.clear();
  OutlierRemovalParams p;
  p.search = NeighbourSearch::kImageWindow;
  auto r = RemoveOutliers(loose, p);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("pixel indices"), std::string::npos) << r.status().message();
  p.window_px = 0;
  EXPECT_FALSE(p.Validate().ok());
}

double AngleDeg(const Eigen::Vector3f& a, const Eigen::Vector3f& b) {
  return std::acos(std::clamp(a.normalized().dot(b.normalized()), -1.f, 1.f)) * 180.0 / M_PI;
}

TEST(OrganisedNormals, AgreeWithPclsKNearestNormals) {
  const PointCloud cloud = *RemoveOutliers(PersonCloud(testing::StickPose::kBothArmsUp, 3), {});
  const Eigen::Vector3f vp = testing::Sr4000Camera().pose.centre.cast<float>();
  NormalParams k16;
  const Eigen::Matrix3Xf pcl = *EstimateNormals(cloud.points, vp, k16);
  const Eigen::Matrix3Xf window = *EstimateNormalsImageWindow(cloud, vp, k16, 3);
  std::vector<double> angles;
  for (int i = 0; i < cloud.size(); ++i) {
    if (!pcl.col(i).allFinite()) continue;
    ASSERT_TRUE(window.col(i).allFinite()) << i;
    EXPECT_NEAR(window.col(i).norm(), 1.0, 1e-4);
    EXPECT_GT(window.col(i).dot(vp - cloud.points.col(i)), 0) << "faces the sensor, " << i;
    angles.push_back(AngleDeg(pcl.col(i), window.col(i)));
  }
  std::sort(angles.begin(), angles.end());
  EXPECT_LT(angles[angles.size() / 2], 1.0);        // median
  EXPECT_LT(angles[angles.size() * 9 / 10], 10.0);  // 90th percentile
}

TEST(OrganisedNormals, APlaneHasItsOwnNormal) {
  testing::SyntheticScene wall;
  wall.wall_y = 1.0;  // the plane y = 1 facing the camera at y = -2.5
  const Camera cam = testing::Sr4000Camera();
  const PointCloud cloud = *DepthToPointCloud(testing::RenderSynthetic(wall, cam));
  const Eigen::Matrix3Xf n =
      *EstimateNormalsImageWindow(cloud, cam.pose.centre.cast<float>(), NormalParams{}, 3);
  for (int i = 0; i < cloud.size(); i += 97)
    EXPECT_LT(AngleDeg(n.col(i), Eigen::Vector3f(0, -1, 0)), 0.5) << i;
}

TEST(OrganisedVish, IsTheDefaultAndSpecKeysRoundTrip) {
  auto fast = MakeFeatureExtractor("VISH");
  ASSERT_TRUE(fast.ok()) << fast.status().ToString();
  EXPECT_NE((*fast)->spec().find(";outlier_search=window;outlier_window=5"), std::string::npos);
  EXPECT_NE((*fast)->spec().find(";frame_normals=1;normals_window=3"), std::string::npos);
  EXPECT_EQ((*MakeFeatureExtractor("VISH:frame_normals=1;outlier_search=window"))->spec(),
            (*fast)->spec());
  auto again = MakeFeatureExtractor((*fast)->spec());
  ASSERT_TRUE(again.ok());
  EXPECT_EQ((*again)->spec(), (*fast)->spec());
  auto slow = MakeFeatureExtractor("VISH:outlier_search=kdtree;frame_normals=0");
  ASSERT_TRUE(slow.ok());
  EXPECT_NE((*slow)->spec().find(";outlier_search=kdtree;"), std::string::npos);
  EXPECT_NE((*slow)->spec().find(";frame_normals=0"), std::string::npos);
  EXPECT_EQ((*MakeFeatureExtractor((*slow)->spec()))->spec(), (*slow)->spec());
  EXPECT_NE((*MakeFeatureExtractor("VFH"))->spec().find(";outlier_search=window;"),
            std::string::npos);
  EXPECT_NE((*MakeFeatureExtractor("AGEX"))->spec().find(";outlier_search=window;"),
            std::string::npos);
  EXPECT_FALSE(MakeFeatureExtractor("VISH:outlier_search=octree").ok());
  // the fast VISH is close to the reference VISH of the same frame, and far from another pose's
  const DepthImage a = NoisyPerson(testing::StickPose::kLeftArmUp, 11);
  const DepthImage b = NoisyPerson(testing::StickPose::kRightArmUp, 11);
  const Eigen::VectorXf fa = *(*fast)->Extract(a), sa = *(*slow)->Extract(a);
  const Eigen::VectorXf sb = *(*slow)->Extract(b);
  EXPECT_EQ(fa.size(), sa.size());
  EXPECT_LT((fa - sa).norm(), 0.5 * (sb - sa).norm());
}

TEST(OrganisedVish, ASpecWrittenBeforeTheDefaultChangedMeansTheKdTreePath) {
  // the canonical VISH spec as builds before the organised-image default wrote it
  const std::string old_params =
      "region=none;outlier_k=50;outlier_sigma=1;outlier_rule=upper;splits=3x2;normals=k16;"
      "vfh_f4=1;shape_w=8";
  EXPECT_EQ(LegacyFeatureParams(FeatureKind::kVish, old_params),
            old_params + ";outlier_search=kdtree;frame_normals=0");
  EXPECT_EQ(LegacyFeatureParams(FeatureKind::kVfh, "region=none"),
            "region=none;outlier_search=kdtree");
  EXPECT_EQ(LegacyFeatureParams(FeatureKind::kAgex, ""), "outlier_search=kdtree");
  // specs that name the keys, as every spec() now does, are left alone
  const std::string now = (*MakeFeatureExtractor("VISH"))->feature_spec().params;
  EXPECT_EQ(LegacyFeatureParams(FeatureKind::kVish, now), now);
  const std::string fast_old = old_params + ";outlier_search=window;outlier_window=5";
  EXPECT_EQ(LegacyFeatureParams(FeatureKind::kVish, fast_old), fast_old + ";frame_normals=0");
}

// a k-NN model over two frames' VISH, the model file's feature parameters as given
PoseModel TwoFrameModel(const std::string& feature_params) {
  TrainingSet set;
  set.features = FeatureMatrix::Zero(2, 4179);
  set.features(1, 0) = 1;
  set.poses.resize(2);
  for (Pose15& p : set.poses) p.fill(Eigen::Vector3d::Zero());
  set.poses[1][0] = Eigen::Vector3d(0, 0, 1);
  PoseModel m;
  m.feature_name = "vish";
  m.feature_params = feature_params;
  m.knn = *KnnPoseEstimator::Train(set.features, set.poses, 1);
  return m;
}

TEST(OrganisedVish, AModelFileWrittenWithTheOldDefaultStillLoadsAsTheKdTreePath) {
  const std::string old_params =
      "region=-1.5,-1,0.01,1.5,1.2,2.5;outlier_k=50;outlier_sigma=1;outlier_rule=upper;"
      "splits=3x2;normals=k16;vfh_f4=1;shape_w=8";
  auto bytes = SerializeModel(TwoFrameModel(old_params));
  ASSERT_TRUE(bytes.ok()) << bytes.status().ToString();
  auto loaded = ParseModel(*bytes, "old.model");
  ASSERT_TRUE(loaded.ok()) << loaded.status().ToString();
  EXPECT_EQ(loaded->feature_params, old_params);  // the file is read as written
  auto extractor = ModelFeatureExtractor(*loaded);
  ASSERT_TRUE(extractor.ok()) << extractor.status().ToString();
  auto kdtree =
      MakeFeatureExtractor("VISH:" + old_params + ";outlier_search=kdtree;frame_normals=0");
  EXPECT_EQ((*extractor)->spec(), (*kdtree)->spec());
  EXPECT_EQ((*extractor)->preprocess().outliers.search, NeighbourSearch::kKdTree);
  // the same bytes as the k-d tree path, and not those of the new default
  const DepthImage frame = NoisyPerson(testing::StickPose::kLeftArmUp, 3);
  const Eigen::VectorXf a = *(*extractor)->Extract(frame);
  const Eigen::VectorXf b = *(*kdtree)->Extract(frame);
  const Eigen::VectorXf c = *(*MakeFeatureExtractor("VISH:" + old_params))->Extract(frame);
  ASSERT_EQ(a.size(), b.size());
  EXPECT_EQ(std::memcmp(a.data(), b.data(), sizeof(float) * a.size()), 0);
  EXPECT_GT((a - c).norm(), 0.f);
}

TEST(OrganisedVish, TrainingRecordsEveryKeySoTheFileNeverDependsOnADefault) {
  TrainingSet set;
  set.features = FeatureMatrix::Zero(2, 4179);
  set.poses.resize(2);
  for (Pose15& p : set.poses) p.fill(Eigen::Vector3d::Zero());
  ModelSpec spec;
  spec.k = 1;
  auto model = TrainPoseModel(set, spec, *FeatureSpec::Parse("VISH"));
  ASSERT_TRUE(model.ok()) << model.status().ToString();
  EXPECT_NE(model->feature_params.find("outlier_search=window;outlier_window=5"), std::string::npos)
      << model->feature_params;
  EXPECT_NE(model->feature_params.find("frame_normals=1;normals_window=3"), std::string::npos);
  auto back = ModelFeatureExtractor(*ParseModel(*SerializeModel(*model), "new.model"));
  ASSERT_TRUE(back.ok());
  EXPECT_EQ((*back)->spec(), (*MakeFeatureExtractor("VISH"))->spec());
}

// the nodes and the frame's points split between threads: the same vector, byte for byte
TEST(OrganisedVish, ExtractGivesTheSameBytesOnAnyThreadCount) {
  testing::SyntheticScene scene = testing::StickFigure(testing::StickPose::kBothArmsUp);
  scene.floor = true;
  const DepthImage in = testing::RenderSynthetic(scene, testing::Sr4000Camera(), 0.004, 5);
  auto one = MakeFeatureExtractor("VISH:region=-1.5,-1,0.01,1.5,1.2,2.5");
  ASSERT_TRUE(one.ok()) << one.status().ToString();
  const Eigen::VectorXf f1 = *(*one)->Extract(in);
  EXPECT_GT(f1.squaredNorm(), 0.f);
  for (int threads : {2, 0}) {
    auto many = MakeFeatureExtractor("VISH:region=-1.5,-1,0.01,1.5,1.2,2.5");
    (*many)->set_threads(threads);
    EXPECT_EQ((*many)->spec(), (*one)->spec());  // not part of the spec
    const Eigen::VectorXf f = *(*many)->Extract(in);
    ASSERT_EQ(f.size(), f1.size());
    EXPECT_EQ(std::memcmp(f.data(), f1.data(), sizeof(float) * f.size()), 0) << threads;
  }
}

}  // namespace
}  // namespace posecast
