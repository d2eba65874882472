// Out of memory end to end: `posecast generate` of 4096 x 4096 frames under a lowered address
// space limit (RLIMIT_AS) fails with "out of memory: ..." and exit status 1, never a signal, and
// leaves no file behind (no half-written frame, no ITOP temporary).
#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include "posecast/testing/cli_files.h"

namespace posecast {
namespace {

namespace fs = std::filesystem;
using posecast::testing::ReadAll;

#if defined(__SANITIZE_ADDRESS__)
constexpr bool kAddressSanitizer = true;
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
constexpr bool kAddressSanitizer = true;
#else
constexpr bool kAddressSanitizer = false;
#endif
#else
constexpr bool kAddressSanitizer = false;
#endif

// runs posecast with `args` under an address space of `limit_mb`; its wait status
int RunLimited(const std::vector<std::string>& args, long limit_mb, const fs::path& err) {
  const pid_t pid = ::fork();
  if (pid == 0) {
    const rlim_t bytes = static_cast<rlim_t>(limit_mb) << 20;
    const rlimit limit{bytes, bytes};
    ::setrlimit(RLIMIT_AS, &limit);
    const int fd = ::open(err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    ::dup2(fd, STDERR_FILENO);
    ::dup2(fd, STDOUT_FILENO);
    std::vector<char*> argv;
    argv.push_back(const_cast<char*>(POSECAST_CLI));
    for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    ::execv(POSECAST_CLI, argv.data());
    ::_exit(127);
  }
  int status = 0;
  ::waitpid(pid, &status, 0);
  return status;
}

TEST(OutOfMemoryCli, GenerateFailsCleanlyUnderALoweredAddressSpace) {
  if (kAddressSanitizer)
    GTEST_SKIP() << "AddressSanitizer reserves terabytes of address space: RLIMIT_AS cannot "
                    "stand for the machine's memory";
  const fs::path dir = fs::temp_directory_path() / ("posecast_oom_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  {
    std::ofstream(dir / "s.yaml") << R"(schema_version: 1
name: oom
seed: 3
frames: 2
bodies:
  - {name: female, file: bodies/quaternius-human-female.glb}
clips:
  - {file: mocap/cmu-iclone/002_01.bvh, action: walk}
sensors:
  - name: cam
    preset: sr4000
    overrides: {width: 4096, height: 4096}
    pose: {position: [1.0, -2.8, 1.1], look_at: [0.0, 0.0, 0.9]}
)";
  }
  // 4096 x 4096 frames take some GiB in all; the limits cut the run at different allocations
  // (the plug-in's frame buffers, the writer's copies). Each must fail the same clean way.
  int out_of_memory = 0;
  for (long limit_mb : {1000L, 1500L, 2000L, 3000L}) {
    const fs::path out = dir / ("out" + std::to_string(limit_mb));
    const fs::path err = dir / ("err" + std::to_string(limit_mb) + ".txt");
    const int status =
        RunLimited({"generate", (dir / "s.yaml").string(), "--out", out.string()}, limit_mb, err);
    const std::string message = ReadAll(err);
    ASSERT_TRUE(WIFEXITED(status)) << limit_mb << " MiB: killed by signal "
                                   << (WIFSIGNALED(status) ? WTERMSIG(status) : 0) << "\n"
                                   << message;
    EXPECT_EQ(WEXITSTATUS(status), 1) << limit_mb << " MiB:\n" << message;
    if (message.find("out of memory: an allocation failed") != std::string::npos) ++out_of_memory;
    // nothing half-written: no file at all (the frames never completed), no temporary
    std::error_code ec;
    if (fs::exists(out, ec)) {
      for (const auto& e : fs::recursive_directory_iterator(out)) {
        EXPECT_FALSE(e.is_regular_file()) << limit_mb << " MiB left " << e.path();
      }
    }
  }
  EXPECT_GT(out_of_memory, 0) << "no limit ran out of memory";
  fs::remove_all(dir);
}

}  // namespace
}  // namespace posecast
