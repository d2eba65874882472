// `posecast plugin info`: each capability bit by its name, bits no ABI defines in hex.
#include <gtest/gtest.h>

#include <cstdio>
#include <string>

namespace posecast {
namespace {

// stdout of `posecast plugin info [path]`, and its exit status
std::string PluginInfo(const std::string& path, int* status) {
  const std::string command = std::string(POSECAST_CLI) + " plugin info " + path + " 2>&1";
  FILE* pipe = ::popen(command.c_str(), "r");
  std::string out;
  if (pipe == nullptr) return out;
  char buf[4096];
  while (size_t n = std::fread(buf, 1, sizeof(buf), pipe)) out.append(buf, n);
  *status = ::pclose(pipe);
  return out;
}

std::string CapabilitiesLine(const std::string& out) {
  const size_t at = out.find("capabilities: ");
  if (at == std::string::npos) return "";
  return out.substr(at, out.find('\n', at) - at);
}

TEST(PluginInfoCli, NamesEveryCapabilityOfThePlugin) {
  int status = -1;
  const std::string out = PluginInfo("", &status);
  EXPECT_EQ(status, 0) << out;
  EXPECT_EQ(CapabilitiesLine(out),
            "capabilities: depth labels ground-truth sensor-pose trajectory ideal-geometry "
            "estimate viewpoint")
      << out;
}

TEST(PluginInfoCli, UnknownBitsStayHex) {
  int status = -1;
  const std::string out = PluginInfo(FAKE_CAPS_PLUGIN, &status);
  EXPECT_EQ(status, 0) << out;
  EXPECT_EQ(CapabilitiesLine(out), "capabilities: depth estimate 0x300") << out;
}

}  // namespace
}  // namespace posecast
