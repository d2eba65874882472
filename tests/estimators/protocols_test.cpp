#include "posecast/estimators/protocols.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <map>
#include <set>

namespace posecast {
namespace {

void ExpectPartition(const DataSplit& s, size_t n, bool must_cover = true) {
  std::vector<int> seen(n, 0);
  EXPECT_TRUE(std::is_sorted(s.train.begin(), s.train.end()));
  EXPECT_TRUE(std::is_sorted(s.test.begin(), s.test.end()));
  for (int i : s.train) ++seen.at(i);
  for (int i : s.test) ++seen.at(i);
  for (size_t i = 0; i < n; ++i) {
    EXPECT_LE(seen[i], 1) << "frame " << i << " is in both parts";
    if (must_cover) {
      EXPECT_EQ(seen[i], 1) << "frame " << i << " is in neither part";
    }
  }
}

// 2 bodies x 6 clips (actions: walk x3, jump x2, wave x1) x 10 frames
std::vector<FrameMetadata> Meta() {
  const std::vector<std::pair<std::string, std::string>> clips = {{"c1", "walk"}, {"c2", "walk"},
                                                                  {"c3", "walk"}, {"c4", "jump"},
                                                                  {"c5", "jump"}, {"c6", "wave"}};
  std::vector<FrameMetadata> meta;
  for (const std::string body : {"male", "female"})
    for (const auto& [clip, action] : clips)
      for (int f = 0; f < 10; ++f) meta.push_back({body + "_" + clip, f, action, body, clip});
  return meta;
}

TEST(Protocols, CrossValidationTestsEveryFrameOnce) {
  auto folds = CrossValidationFolds(103, 5, 1);
  ASSERT_TRUE(folds.ok());
  ASSERT_EQ(folds->size(), 5u);
  std::vector<int> tested(103, 0);
  for (const DataSplit& s : *folds) {
    ExpectPartition(s, 103);
    EXPECT_GE(s.test.size(), 20u);
    EXPECT_LE(s.test.size(), 21u);
    for (int i : s.test) ++tested[i];
  }
  for (int t : tested) EXPECT_EQ(t, 1);
  // seeded: the same seed gives the same folds, another seed others
  EXPECT_EQ((*CrossValidationFolds(103, 5, 1))[2].test, (*folds)[2].test);
  EXPECT_NE((*CrossValidationFolds(103, 5, 2))[2].test, (*folds)[2].test);
  EXPECT_FALSE(CrossValidationFolds(3, 5).ok());
  EXPECT_FALSE(CrossValidationFolds(10, 1).ok());
}

TEST(Protocols, RandomFrameSplitIsEightyTwenty) {
  auto s = RandomFrameSplit(1000, 0.8, 7);
  ASSERT_TRUE(s.ok());
  ExpectPartition(*s, 1000);
  EXPECT_EQ(s->train.size(), 800u);
  EXPECT_EQ(s->test.size(), 200u);
  // shuffled, not the first 800 frames
  EXPECT_NE(s->test.front(), 800);
  EXPECT_EQ(RandomFrameSplit(1000, 0.8, 7)->test, s->test);
  EXPECT_FALSE(RandomFrameSplit(1000, 1.0).ok());
  EXPECT_FALSE(RandomFrameSplit(1, 0.8).ok());
}

TEST(Protocols, CrossBodyKeepsBodiesApart) {
  const auto meta = Meta();
  auto s = CrossBodySplit(meta, "male", "female");
  ASSERT_TRUE(s.ok());
  ExpectPartition(*s, meta.size());
  for (int i : s->train) EXPECT_EQ(meta[i].body, "male");
  for (int i : s->test) EXPECT_EQ(meta[i].body, "female");
  auto missing = CrossBodySplit(meta, "male", "child");
  ASSERT_FALSE(missing.ok());
  EXPECT_NE(missing.status().message().find("'child'"), std::string::npos);
  EXPECT_FALSE(CrossBodySplit(meta, "male", "male").ok());
}

TEST(Protocols, HeldOutClipsAreWholeAndTheirActionsTrained) {
  const auto meta = Meta();
  for (uint64_t seed = 0; seed < 20; ++seed) {
    auto s = HeldOutClipSplit(meta, 0.3, seed);
    ASSERT_TRUE(s.ok()) << s.status().ToString();
    ExpectPartition(*s, meta.size());
    std::set<std::string> train_clips, test_clips, train_actions;
    for (int i : s->train) train_clips.insert(meta[i].clip), train_actions.insert(meta[i].action);
    for (int i : s->test) test_clips.insert(meta[i].clip);
    ASSERT_FALSE(test_clips.empty());
    for (const std::string& c : test_clips) EXPECT_EQ(train_clips.count(c), 0u) << c;
    for (int i : s->test) EXPECT_EQ(train_actions.count(meta[i].action), 1u) << meta[i].action;
    // "wave" has a single clip: it never leaves training
    EXPECT_EQ(test_clips.count("c6"), 0u);
    EXPECT_GE(s->test.size(), 0.3 * meta.size());
  }
  EXPECT_NE(HeldOutClipSplit(meta, 0.3, 1)->test, HeldOutClipSplit(meta, 0.3, 4)->test);
}

TEST(Protocols, HeldOutClipsRejectsBadMetadata) {
  auto meta = Meta();
  meta[5].action = "run";  // clip c1 now carries two actions
  auto s = HeldOutClipSplit(meta);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.status().message().find("clip 'c1'"), std::string::npos) << s.status().message();
  meta = Meta();
  meta[7].clip.clear();
  EXPECT_NE(HeldOutClipSplit(meta).status().message().find("frame 7"), std::string::npos);
  std::vector<FrameMetadata> single = {{"s", 0, "walk", "b", "c1"}, {"s", 1, "jump", "b", "c2"}};
  EXPECT_FALSE(HeldOutClipSplit(single).ok());
}

}  // namespace
}  // namespace posecast
