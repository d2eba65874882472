#include "posecast/estimators/pose_model.h"

#include <gtest/gtest.h>

namespace posecast {
namespace {

TEST(ModelSpec, ParsesFeatureAndModelOnceAndNamesWhatIsWrong) {
  auto a = ModelSpec::Parse("VISH:knn", 5);
  ASSERT_TRUE(a.ok()) << a.status().ToString();
  EXPECT_EQ(a->feature.kind, FeatureKind::kVish);
  EXPECT_EQ(a->feature.params, "");
  EXPECT_STREQ(a->model_name(), "knn");
  EXPECT_EQ(a->kind, ModelKind::kKnn);
  EXPECT_EQ(a->k, 5);
  auto b = ModelSpec::Parse("agex:SVM");
  ASSERT_TRUE(b.ok());
  EXPECT_EQ(b->kind, ModelKind::kSvm);
  auto c = ModelSpec::Parse("VISH:splits=3x2;shape_w=8:knn");
  ASSERT_TRUE(c.ok()) << c.status().ToString();
  EXPECT_EQ(c->feature.params, "splits=3x2;shape_w=8");
  auto bad_key = ModelSpec::Parse("VISH:colour=red:knn");
  ASSERT_FALSE(bad_key.ok());
  EXPECT_NE(bad_key.status().message().find("colour"), std::string::npos)
      << bad_key.status().message();
  auto bad_model = ModelSpec::Parse("VFH:forest");
  ASSERT_FALSE(bad_model.ok());
  EXPECT_NE(bad_model.status().message().find(
                "'forest' must be knn, svm, amm, amm+kinematic, nn-amm or nnd-amm"),
            std::string::npos);
  EXPECT_FALSE(ModelSpec::Parse("HOG:knn").ok());
  EXPECT_FALSE(ModelSpec::Parse("VISH").ok());
  EXPECT_FALSE(ModelSpec::Parse("VISH:knn", 0).ok());
}

}  // namespace
}  // namespace posecast
