// `posecast plugin info [PATH]`: what the plug-in is, which ABI it speaks, what it can do and
// which configuration keys it takes.
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "cli_commands.h"
#include "plugin_host.h"

namespace posecast::cli {

StatusOr<std::unique_ptr<LoadedPlugin>> LoadedPlugin::Load(const std::string& path) {
  // beside the executable (build tree), then <prefix>/lib/posecast (install tree)
  std::string extra_dirs;
  std::error_code ec;
  const std::filesystem::path exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    const std::filesystem::path dir = exe.parent_path();
    extra_dirs = dir.string() + ":" + (dir.parent_path() / POSECAST_PLUGIN_INSTALL_SUBDIR).string();
  }
  std::unique_ptr<LoadedPlugin> loaded(new LoadedPlugin());
  char message[8192];
  const posecast_status s =
      posecast_plugin_load(path.empty() ? nullptr : path.c_str(), extra_dirs.c_str(),
                           POSECAST_PLUGIN_ABI_VERSION, &loaded->plugin_, message, sizeof(message));
  if (s != POSECAST_OK)
    return Status(s == POSECAST_ERROR_NOT_FOUND ? StatusCode::kNotFound : StatusCode::kUnsupported,
                  message);
  loaded->report_ = message;
  return loaded;
}

namespace {

std::string Capabilities(uint64_t bits) {
  static const std::vector<std::pair<uint64_t, const char*>> names = {
      {POSECAST_CAP_DEPTH, "depth"},
      {POSECAST_CAP_LABELS, "labels"},
      {POSECAST_CAP_GROUND_TRUTH, "ground-truth"},
      {POSECAST_CAP_SENSOR_POSE, "sensor-pose"},
      {POSECAST_CAP_TRAJECTORY, "trajectory"},
      {POSECAST_CAP_IDEAL, "ideal-geometry"},
      {POSECAST_CAP_ESTIMATE, "estimate"},
      {POSECAST_CAP_VIEWPOINT, "viewpoint"}};
  std::string out;
  for (const auto& [bit, name] : names)
    if (bits & bit) out += (out.empty() ? "" : " ") + std::string(name);
  uint64_t known = 0;
  for (const auto& name : names) known |= name.first;
  if (const uint64_t unknown = bits & ~known) {
    char hex[32];
    std::snprintf(hex, sizeof(hex), "0x%llx", static_cast<unsigned long long>(unknown));
    out += (out.empty() ? "" : " ") + std::string(hex);
  }
  return out.empty() ? "none" : out;
}

Status PluginInfo(const std::string& path) {
  POSECAST_ASSIGN_OR_RETURN(std::unique_ptr<LoadedPlugin> plugin, LoadedPlugin::Load(path));
  const posecast_plugin& api = plugin->api();
  std::printf("file:         %s\n", plugin->path());
  std::printf("name:         %s\n", api.name);
  std::printf("version:      %s\n", api.version);
  std::printf("abi:          %u.%u (host %u.%u)\n", POSECAST_ABI_MAJOR_OF(api.abi_version),
              POSECAST_ABI_MINOR_OF(api.abi_version), POSECAST_PLUGIN_ABI_MAJOR,
              POSECAST_PLUGIN_ABI_MINOR);
  std::printf("capabilities: %s\n", Capabilities(api.capabilities).c_str());
  const uint32_t count = api.config_key_count();
  std::printf("config keys:  %u\n", count);
  std::printf("  %-36s %-7s %-8s %-8s %s\n", "key", "type", "default", "unit", "meaning");
  for (uint32_t i = 0; i < count; ++i) {
    posecast_config_key k{};
    k.struct_size = sizeof(k);
    if (api.config_key(i, &k) != POSECAST_OK)
      return InternalError("config_key(" + std::to_string(i) + ") failed");
    std::printf("  %-36s %-7s %-8s %-8s %s\n", k.name, k.type,
                *k.default_value ? k.default_value : "-", *k.unit ? k.unit : "-", k.help);
  }
  return Status::Ok();
}

}  // namespace

void AddPluginCommands(CLI::App& app, CommandRegistry& registry) {
  CLI::App* plugin = app.add_subcommand("plugin", "inspect the posecast plug-in (C ABI)");
  plugin->require_subcommand(1);
  auto path = std::make_shared<std::string>();
  CLI::App* info = plugin->add_subcommand(
      "info", "print the plug-in's name, versions, capabilities and configuration keys");
  info->add_option("path", *path,
                   "plug-in file; default: POSECAST_PLUGIN_PATH, beside posecast, then the "
                   "install directory");
  registry.Bind(info, [path] { return PluginInfo(*path); });
}

}  // namespace posecast::cli
