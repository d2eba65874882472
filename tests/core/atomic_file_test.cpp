#include "posecast/core/atomic_file.h"

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <gtest/gtest.h>

namespace posecast {
namespace {

namespace fs = std::filesystem;

std::string Slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

class AtomicFileTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("posecast_atomic_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  size_t FileCount() const {
    return std::distance(fs::directory_iterator(dir_), fs::directory_iterator());
  }
  fs::path dir_;
};

TEST_F(AtomicFileTest, EveryGuardHasItsOwnTempInTheSameFolder) {
  const std::string path = (dir_ / "a.json").string();
  AtomicFile a(path), b(path);
  const std::string prefix = path + ".tmp-" + std::to_string(::getpid()) + "-";
  EXPECT_EQ(a.temp_path().rfind(prefix, 0), 0u) << a.temp_path();
  EXPECT_EQ(b.temp_path().rfind(prefix, 0), 0u) << b.temp_path();
  EXPECT_NE(a.temp_path(), b.temp_path());
  // both commit; the later one wins and neither temporary stays
  ASSERT_TRUE(a.Open().ok());
  ASSERT_TRUE(b.Open().ok());
  ASSERT_TRUE(a.Write("first").ok());
  ASSERT_TRUE(b.Write("second").ok());
  ASSERT_TRUE(a.Commit().ok());
  ASSERT_TRUE(b.Commit().ok());
  EXPECT_EQ(Slurp(path), "second");
  EXPECT_EQ(FileCount(), 1u);
}

TEST_F(AtomicFileTest, ADiscardedWriteCannotBeCommittedLater) {
  const fs::path path = dir_ / "d.txt";
  AtomicFile f(path.string());
  ASSERT_TRUE(f.Open().ok());
  ASSERT_TRUE(f.Write("never").ok());
  f.Discard();
  EXPECT_FALSE(fs::exists(f.temp_path()));
  const Status again = f.Commit();
  EXPECT_FALSE(again.ok());
  EXPECT_NE(again.message().find("discarded"), std::string::npos) << again.message();
  EXPECT_FALSE(f.committed());
  EXPECT_FALSE(fs::exists(path));
}

TEST_F(AtomicFileTest, CommitReplacesAndLeavesNoTemp) {
  const fs::path path = dir_ / "a.txt";
  { std::ofstream(path) << "old"; }
  AtomicFile f(path.string());
  ASSERT_TRUE(f.Open().ok());
  ASSERT_TRUE(f.Write("new contents").ok());
  // until the commit, readers still see the old file, and the new bytes sit in the temporary
  EXPECT_EQ(Slurp(path), "old");
  EXPECT_TRUE(fs::exists(f.temp_path()));
  ASSERT_TRUE(f.Commit().ok());
  EXPECT_EQ(Slurp(path), "new contents");
  EXPECT_FALSE(fs::exists(f.temp_path()));
  EXPECT_EQ(FileCount(), 1u);
}

TEST_F(AtomicFileTest, DestroyedWithoutCommitRemovesTemp) {
  const fs::path path = dir_ / "b.txt";
  std::string temp;
  {
    AtomicFile f(path.string());
    ASSERT_TRUE(f.Open().ok());
    ASSERT_TRUE(f.Write("half").ok());
    temp = f.temp_path();
    EXPECT_TRUE(fs::exists(temp));
  }
  EXPECT_FALSE(fs::exists(temp));
  EXPECT_FALSE(fs::exists(path));
  EXPECT_EQ(FileCount(), 0u);
}

TEST_F(AtomicFileTest, MovedGuardOwnsTheTemp) {
  const fs::path path = dir_ / "c.txt";
  AtomicFile outer((dir_ / "other.txt").string());
  {
    AtomicFile inner(path.string());
    ASSERT_TRUE(inner.Open().ok());
    ASSERT_TRUE(inner.Write("moved").ok());
    outer = std::move(inner);
  }  // the moved-from guard must not remove the temporary
  EXPECT_EQ(outer.path(), path.string());
  ASSERT_TRUE(outer.Commit().ok());
  EXPECT_EQ(Slurp(path), "moved");
  EXPECT_EQ(FileCount(), 1u);
}

TEST_F(AtomicFileTest, ExternalWriterThenCommit) {
  const fs::path path = dir_ / "d.bin";
  AtomicFile f(path.string());
  // nothing was written to the temporary: the commit fails and creates nothing
  EXPECT_FALSE(f.Commit().ok());
  EXPECT_FALSE(fs::exists(path));
  AtomicFile g(path.string());
  { std::ofstream(g.temp_path()) << "by a library"; }
  ASSERT_TRUE(g.Commit().ok());
  EXPECT_EQ(Slurp(path), "by a library");
}

TEST_F(AtomicFileTest, FailuresAreStatuses) {
  const fs::path missing = dir_ / "no" / "such" / "folder" / "e.txt";
  EXPECT_EQ(AtomicFile::WriteAll(missing.string(), "x").code(), StatusCode::kIoError);
  AtomicFile f((dir_ / "f.txt").string());
  EXPECT_FALSE(f.Write("before open").ok());
  ASSERT_TRUE(AtomicFile::WriteAll((dir_ / "g.txt").string(), "abc").ok());
  EXPECT_EQ(Slurp(dir_ / "g.txt"), "abc");
  EXPECT_EQ(FileCount(), 1u);
}

}  // namespace
}  // namespace posecast
