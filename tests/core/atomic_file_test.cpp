#include "posecast/core/atomic_file.h"

#include <sys/wait.h>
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

TEST_F(AtomicFileTest, ParsesOnlyItsOwnTemporaryNames) {
  long long pid = 0;
  AtomicFile f((dir_ / "x.h5").string());
  EXPECT_TRUE(ParseAtomicTempName(fs::path(f.temp_path()).filename().string(), &pid));
  EXPECT_EQ(pid, static_cast<long long>(::getpid()));
  EXPECT_TRUE(ParseAtomicTempName("a.json.tmp-123-45", &pid));
  EXPECT_EQ(pid, 123);
  for (const char* other : {"a.json", ".tmp-1-2", "a.tmp-1", "a.tmp-1-", "a.tmp--2", "a.tmp-x-2",
                            "a.tmp-1-2b", "a.tmp-1-2-3"}) {
    EXPECT_FALSE(ParseAtomicTempName(other, nullptr)) << other;
  }
}

// a process that has ended: its pid is free (until the system reuses it)
long long DeadPid() {
  const pid_t child = ::fork();
  if (child == 0) ::_exit(0);
  int status = 0;
  ::waitpid(child, &status, 0);
  return child;
}

TEST_F(AtomicFileTest, RemovesOnlyTheTemporariesOfEndedProcesses) {
  const long long dead = DeadPid(), self = ::getpid(), parent = ::getppid();
  auto touch = [&](const std::string& name) { std::ofstream(dir_ / name) << "x"; };
  const std::string stale1 = "a.h5.tmp-" + std::to_string(dead) + "-0";
  const std::string stale2 = "b.png.tmp-" + std::to_string(dead) + "-17";
  const std::string mine = "a.h5.tmp-" + std::to_string(self) + "-3";
  const std::string live = "c.json.tmp-" + std::to_string(parent) + "-1";
  for (const std::string& n : {stale1, stale2, mine, live, std::string("d.json"),
                               std::string("e.tmp-x-1"), std::string("f.tmp-1")}) {
    touch(n);
  }
  fs::create_directories(dir_ / "sub");
  { std::ofstream(dir_ / "sub" / stale1) << "x"; }
  EXPECT_EQ(RemoveStaleTemporaries(dir_.string()), 2);
  EXPECT_FALSE(fs::exists(dir_ / stale1));
  EXPECT_FALSE(fs::exists(dir_ / stale2));
  for (const std::string& n : {mine, live, std::string("d.json"), std::string("e.tmp-x-1"),
                               std::string("f.tmp-1"), std::string("sub/") + stale1}) {
    EXPECT_TRUE(fs::exists(dir_ / n)) << n;
  }
  EXPECT_EQ(RemoveStaleTemporaries((dir_ / "missing").string()), 0);
}

TEST_F(AtomicFileTest, ChecksOutputsBeforeTheWork) {
  // a folder that exists, one still to create, and a file in either
  EXPECT_TRUE(CheckWritableFolder(dir_.string()).ok());
  EXPECT_TRUE(CheckWritableFolder((dir_ / "new" / "deeper").string()).ok());
  EXPECT_FALSE(fs::exists(dir_ / "new"));  // checking creates nothing
  EXPECT_TRUE(CheckWritableFile((dir_ / "model.bin").string()).ok());
  EXPECT_EQ(FileCount(), 0u);  // the probe is gone
  // a regular file where a folder should be
  { std::ofstream(dir_ / "plain") << "x"; }
  const Status under_file = CheckWritableFolder((dir_ / "plain" / "out").string());
  EXPECT_FALSE(under_file.ok());
  EXPECT_NE(under_file.message().find("plain is not a folder"), std::string::npos)
      << under_file.message();
  EXPECT_FALSE(CheckWritableFile((dir_ / "plain" / "m.bin").string()).ok());
  // a missing folder for a file, and a folder given as the file
  const Status missing = CheckWritableFile((dir_ / "nope" / "m.bin").string());
  EXPECT_EQ(missing.code(), StatusCode::kNotFound);
  EXPECT_NE(missing.message().find("does not exist"), std::string::npos) << missing.message();
  const Status folder = CheckWritableFile(dir_.string());
  EXPECT_NE(folder.message().find("is a folder, not a file"), std::string::npos);
  // a folder without write permission (root writes anyway; /proc refuses everyone)
  const Status proc = CheckWritableFile("/proc/posecast-model.bin");
  EXPECT_FALSE(proc.ok());
  EXPECT_NE(proc.message().find("cannot write in /proc"), std::string::npos) << proc.message();
  EXPECT_FALSE(CheckWritableFolder("/proc/posecast-out").ok());
  if (::geteuid() != 0) {
    fs::create_directories(dir_ / "ro");
    fs::permissions(dir_ / "ro", fs::perms::owner_read | fs::perms::owner_exec);
    EXPECT_FALSE(CheckWritableFolder((dir_ / "ro" / "out").string()).ok());
    fs::permissions(dir_ / "ro", fs::perms::owner_all);
  }
}

}  // namespace
}  // namespace posecast
