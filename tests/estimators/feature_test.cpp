#include "posecast/estimators/feature.h"

#include <gtest/gtest.h>

#include "posecast/testing/synthetic_depth.h"

namespace posecast {
namespace {

TEST(FeatureFactory, DefaultsAndDimensions) {
  EXPECT_EQ(FeatureExtractorNames(), (std::vector<std::string>{"VISH", "VFH", "AGEX"}));
  auto vish = MakeFeatureExtractor("VISH");
  auto vfh = MakeFeatureExtractor("vfh");
  auto agex = MakeFeatureExtractor("AGEX");
  ASSERT_TRUE(vish.ok() && vfh.ok() && agex.ok());
  EXPECT_EQ((*vish)->dimension(), 4179);
  EXPECT_EQ((*vfh)->dimension(), 308);
  EXPECT_EQ((*vfh)->name(), "VFH");
  EXPECT_EQ((*agex)->dimension(), 20);
  EXPECT_EQ((*vish)->spec(),
            "VISH:region=none;outlier_k=50;outlier_sigma=1;outlier_rule=upper;"
            "outlier_search=window;outlier_window=5;splits=3x2;normals=k16;vfh_f4=1;shape_w=8;"
            "frame_normals=1;normals_window=3");
  auto other = MakeFeatureExtractor("VISH:splits=3x2/2x2;shape_w=4");
  ASSERT_TRUE(other.ok());
  EXPECT_EQ((*other)->dimension(), 31 * (308 + 81));
}

TEST(FeatureSpec, ParsesOnceCaseInsensitiveAndRoundTrips) {
  auto a = FeatureSpec::Parse("vish:splits=3x2;shape_w=8");
  ASSERT_TRUE(a.ok()) << a.status().ToString();
  EXPECT_EQ(a->kind, FeatureKind::kVish);
  EXPECT_EQ(a->params, "splits=3x2;shape_w=8");
  EXPECT_EQ(a->ToString(), "VISH:splits=3x2;shape_w=8");
  auto b = FeatureSpec::Parse(a->ToString());
  ASSERT_TRUE(b.ok());
  EXPECT_EQ(b->kind, a->kind);
  EXPECT_EQ(b->params, a->params);
  auto agex = FeatureSpec::Parse("Agex");
  ASSERT_TRUE(agex.ok());
  EXPECT_EQ(agex->kind, FeatureKind::kAgex);
  EXPECT_EQ(agex->ToString(), "AGEX");
  auto bad = FeatureSpec::Parse("HOG:bins=9");
  ASSERT_FALSE(bad.ok());
  EXPECT_EQ(bad.status().message(), "unknown feature 'HOG', expected VISH, VFH or AGEX");
  // the canonical spec of an extractor parses back to its kind
  auto vfh = MakeFeatureExtractor("vfh");
  ASSERT_TRUE(vfh.ok());
  EXPECT_EQ((*vfh)->feature_spec().kind, FeatureKind::kVfh);
  EXPECT_EQ((*vfh)->feature_spec().ToString(), (*vfh)->spec());
}

TEST(FeatureFactory, SpecsRoundTrip) {
  for (const char* spec :
       {"VISH:region=-1,-0.5,0.01,1,0.7,2.3;outlier_k=0;splits=2x2/6;normals=r0.025;shape_w=3",
        "VFH:outlier_k=30;outlier_sigma=1.5;outlier_rule=two_sided;vfh_f4=0",
        "AGEX:extrema=7;edge_m=0.06;region=none", "AGEX"}) {
    auto a = MakeFeatureExtractor(spec);
    ASSERT_TRUE(a.ok()) << spec << ": " << a.status().ToString();
    auto b = MakeFeatureExtractor((*a)->spec());
    ASSERT_TRUE(b.ok()) << (*a)->spec();
    EXPECT_EQ((*a)->spec(), (*b)->spec());
    EXPECT_EQ((*a)->dimension(), (*b)->dimension());
  }
  auto a = MakeFeatureExtractor("VISH:region=-1,-0.5,0.01,1,0.7,2.3;outlier_k=0");
  ASSERT_TRUE(a.ok());
  ASSERT_TRUE((*a)->preprocess().region.has_value());
  EXPECT_FLOAT_EQ((*a)->preprocess().region->min.z(), 0.01f);
  EXPECT_FALSE((*a)->preprocess().remove_outliers);
}

TEST(FeatureFactory, ErrorsNameTheKey) {
  const std::pair<const char*, const char*> cases[] = {
      {"HOG", "unknown feature 'HOG'"},
      {"VISH:foo=1", "unknown key 'foo'"},
      {"VISH:shape_w=-2", "'shape_w'"},
      {"VISH:shape_w=8x", "'shape_w'"},
      {"VISH:splits=3by2", "'splits'"},
      {"VFH:normals=k1", "'normals'"},
      {"VFH:region=1,2,3", "'region'"},
      {"VFH:region=1,0,0,0,1,1", "'region'"},
      {"AGEX:edge_m=0", "'edge_m'"},
      {"AGEX:extrema=0", "'extrema'"},
      {"AGEX:shape_w=3", "unknown key 'shape_w'"},
      {"VISH:outlier_rule=lower", "'outlier_rule'"},
      {"VISH:outlier_k", "not key=value"},
      {"VISH:shape_w=1;shape_w=2", "given twice"},
  };
  for (const auto& [spec, needle] : cases) {
    auto r = MakeFeatureExtractor(spec);
    ASSERT_FALSE(r.ok()) << spec;
    EXPECT_NE(r.status().message().find(needle), std::string::npos)
        << spec << " -> " << r.status().message();
  }
}

TEST(FeatureExtractor, ExtractGivesTheDimensionAndTheRegionRemovesTheRoom) {
  const Camera cam = testing::Sr4000Camera();
  testing::SyntheticScene room = testing::StickFigure(testing::StickPose::kLeftArmSide);
  const DepthImage alone = testing::RenderSynthetic(room, cam);
  room.floor = true;
  room.wall_y = 1.2;
  // the room fills only the pixels that miss the figure, so the figure's readings are the same
  // bytes in both frames
  DepthImage with_room = testing::RenderSynthetic(room, cam);
  for (size_t i = 0; i < alone.depth_m.size(); ++i) {
    if (alone.depth_m[i] > 0) with_room.depth_m[i] = alone.depth_m[i];
  }
  const std::string region = "region=-1.5,-1,0.005,1.5,0.8,2.5";
  for (const std::string name : {"VISH", "VFH", "AGEX"}) {
    auto cropped = MakeFeatureExtractor(std::string(name) + ":" + region);
    auto plain = MakeFeatureExtractor(std::string(name));
    ASSERT_TRUE(cropped.ok() && plain.ok());
    auto a = (*cropped)->Extract(with_room);
    auto b = (*plain)->Extract(alone);
    auto c = (*plain)->Extract(with_room);
    ASSERT_TRUE(a.ok() && b.ok() && c.ok()) << name;
    EXPECT_EQ(a->size(), (*cropped)->dimension());
    EXPECT_TRUE(a->allFinite());
    // the crop leaves exactly the figure's points, so the features agree
    EXPECT_EQ((*a - *b).cwiseAbs().maxCoeff(), 0.f) << name;
    EXPECT_GT((*c - *b).norm(), 0.05 * b->norm()) << name;
  }
  DepthImage bad = alone;
  bad.depth_m.pop_back();
  auto r = (*MakeFeatureExtractor("VISH"))->Extract(bad);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("'depth_m'"), std::string::npos);
}

}  // namespace
}  // namespace posecast
