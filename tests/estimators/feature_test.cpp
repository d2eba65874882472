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

// The canonical specs of extractors that do not occlude are those written before occlude_leaf
// existed: model files and feature caches are keyed by them.
TEST(FeatureFactory, SpecsWithoutOcclusionAreUnchanged) {
  const std::pair<const char*, const char*> cases[] = {
      {"VISH",
       "VISH:region=none;outlier_k=50;outlier_sigma=1;outlier_rule=upper;outlier_search=window;"
       "outlier_window=5;splits=3x2;normals=k16;vfh_f4=1;shape_w=8;frame_normals=1;"
       "normals_window=3"},
      {"VISH:outlier_search=kdtree;frame_normals=0;occlude_leaf=-1",
       "VISH:region=none;outlier_k=50;outlier_sigma=1;outlier_rule=upper;outlier_search=kdtree;"
       "splits=3x2;normals=k16;vfh_f4=1;shape_w=8;frame_normals=0"},
      {"VISH:shape_relative=1;splits=3x2/2x2",
       "VISH:region=none;outlier_k=50;outlier_sigma=1;outlier_rule=upper;outlier_search=window;"
       "outlier_window=5;splits=3x2/2x2;normals=k16;vfh_f4=1;shape_w=8;frame_normals=1;"
       "normals_window=3;shape_relative=1"},
  };
  for (const auto& [spec, canonical] : cases) {
    auto e = MakeFeatureExtractor(spec);
    ASSERT_TRUE(e.ok()) << spec << ": " << e.status().ToString();
    EXPECT_EQ((*e)->spec(), canonical) << spec;
  }
}

TEST(FeatureFactory, OccludeLeafRoundTripsAndIsCheckedAgainstTheSplits) {
  auto a = MakeFeatureExtractor("VISH:occlude_leaf=3;outlier_search=kdtree;frame_normals=0");
  ASSERT_TRUE(a.ok()) << a.status().ToString();
  EXPECT_EQ((*a)->spec(),
            "VISH:region=none;outlier_k=50;outlier_sigma=1;outlier_rule=upper;"
            "outlier_search=kdtree;splits=3x2;normals=k16;vfh_f4=1;shape_w=8;frame_normals=0;"
            "occlude_leaf=3");
  EXPECT_EQ((*a)->dimension(), 4179);
  auto b = MakeFeatureExtractor((*a)->spec());
  ASSERT_TRUE(b.ok());
  EXPECT_EQ((*b)->spec(), (*a)->spec());
  EXPECT_EQ((*a)->feature_spec().ToString(), (*a)->spec());
  // the leaves are those of the splits, whatever the order of the keys
  auto deep = MakeFeatureExtractor("VISH:occlude_leaf=23;splits=3x2/2x2");
  ASSERT_TRUE(deep.ok()) << deep.status().ToString();
  EXPECT_NE((*deep)->spec().find(";occlude_leaf=23"), std::string::npos);
  const std::pair<const char*, const char*> bad[] = {
      {"VISH:occlude_leaf=-2", "key 'occlude_leaf' = '-2', expected an integer in [-1, 5]"},
      {"VISH:occlude_leaf=6", "key 'occlude_leaf' = '6', expected an integer in [-1, 5]"},
      {"VISH:occlude_leaf=x", "key 'occlude_leaf' = 'x', expected an integer in [-1, 5]"},
      {"VISH:occlude_leaf=", "key 'occlude_leaf' = '', expected an integer in [-1, 5]"},
      {"VISH:splits=3x2/2x2;occlude_leaf=24", "expected an integer in [-1, 23]"},
      {"VFH:occlude_leaf=1", "unknown key 'occlude_leaf'"},
  };
  for (const auto& [spec, needle] : bad) {
    auto r = MakeFeatureExtractor(spec);
    ASSERT_FALSE(r.ok()) << spec;
    EXPECT_NE(r.status().message().find(needle), std::string::npos)
        << spec << " -> " << r.status().message();
  }
}

// Through the front door: a depth frame's occluded VISH, on the default organised-image path.
TEST(FeatureExtractor, OccludedVishOfAFrameHasTheLeafZeroAndTheShapesOfTheOthers) {
  const Camera cam = testing::Sr4000Camera();
  const DepthImage frame =
      testing::RenderSynthetic(testing::StickFigure(testing::StickPose::kLeftArmUp), cam, 0.004, 3);
  auto plain = MakeFeatureExtractor("VISH");
  auto occluded = MakeFeatureExtractor("VISH:occlude_leaf=4");
  ASSERT_TRUE(plain.ok() && occluded.ok());
  auto a = (*plain)->Extract(frame);
  auto b = (*occluded)->Extract(frame);
  ASSERT_TRUE(a.ok() && b.ok()) << b.status().ToString();
  EXPECT_GT(a->segment(5 * 597, 597).cwiseAbs().maxCoeff(), 0.f);
  EXPECT_EQ(b->segment(5 * 597, 597).cwiseAbs().maxCoeff(), 0.f);
  // shape features depend on a node's own points only
  for (int n : {1, 2, 3, 4, 6})
    EXPECT_EQ(b->segment(n * 597 + 308, 289), a->segment(n * 597 + 308, 289)) << n;
  EXPECT_GT((b->segment(0, 597) - a->segment(0, 597)).norm(), 0.f);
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
