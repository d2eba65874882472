// `posecast generate --shard` as concurrent processes, and `posecast merge`: the merged folder
// is the single run's, file for file and byte for byte, for 1, 2, 4 and 7 shards.
#include <gtest/gtest.h>

#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include "posecast/testing/cli_files.h"

namespace {

namespace fs = std::filesystem;
using posecast::testing::Files;
using posecast::testing::ReadAll;

std::string Cli() { return std::string(POSECAST_CLI) + " "; }

TEST(ShardCliTest, ShardsAsProcessesMergeIntoTheSingleRun) {
  const fs::path dir =
      fs::temp_directory_path() / ("posecast_shardcli_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  // the embedded default scenario: 22 sequences, 2 frames each
  const std::string common = " --frames 2 --plugin " + std::string(POSECAST_PLUGIN_FILE);
  ASSERT_EQ(std::system((Cli() + "generate --out " + (dir / "single").string() + common + " > " +
                         (dir / "single.log").string() + " 2>&1")
                            .c_str()),
            0)
      << ReadAll(dir / "single.log");
  const auto single = Files(dir / "single");
  ASSERT_GT(single.size(), 100u);
  for (int count : {1, 2, 4, 7}) {
    SCOPED_TRACE(count);
    // every shard at once, as a job array runs them
    std::string cmd = "(";
    std::string parts;
    for (int i = 0; i < count; ++i) {
      const fs::path part = dir / ("n" + std::to_string(count)) / ("shard-" + std::to_string(i));
      cmd += Cli() + "generate --out " + part.string() + " --shard " + std::to_string(i) + "/" +
             std::to_string(count) + common + " > " + part.string() + ".log 2>&1 & ";
      parts += " " + part.string();
    }
    cmd += "wait)";
    fs::create_directories(dir / ("n" + std::to_string(count)));
    ASSERT_EQ(std::system(cmd.c_str()), 0);
    const fs::path merged = dir / ("merged" + std::to_string(count));
    const fs::path log = dir / ("merge" + std::to_string(count) + ".log");
    ASSERT_EQ(std::system((Cli() + "merge" + parts + " --out " + merged.string() + " > " +
                           log.string() + " 2>&1")
                              .c_str()),
              0)
        << ReadAll(log);
    EXPECT_NE(ReadAll(log).find("merged " + std::to_string(count) + " shards"), std::string::npos)
        << ReadAll(log);
    const auto got = Files(merged);
    EXPECT_EQ(got.size(), single.size());
    for (const auto& [name, bytes] : single) {
      auto it = got.find(name);
      ASSERT_NE(it, got.end()) << name;
      EXPECT_TRUE(it->second == bytes) << name << " differs";
    }
  }
  // a missing shard is named, and nothing is written
  const fs::path out = dir / "incomplete";
  const std::string cmd = Cli() + "merge " + (dir / "n4" / "shard-0").string() + " " +
                          (dir / "n4" / "shard-1").string() + " " +
                          (dir / "n4" / "shard-3").string() + " --out " + out.string() + " > " +
                          (dir / "missing.log").string() + " 2>&1";
  EXPECT_NE(std::system(cmd.c_str()), 0);
  EXPECT_NE(ReadAll(dir / "missing.log").find("missing: 2/4"), std::string::npos)
      << ReadAll(dir / "missing.log");
  EXPECT_FALSE(fs::exists(out));
  fs::remove_all(dir);
}

}  // namespace
