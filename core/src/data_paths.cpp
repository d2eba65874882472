#include "posecast/core/data_paths.h"

#include <link.h>

#include <cstdint>
#include <cstdlib>
#include <filesystem>

namespace posecast {
namespace fs = std::filesystem;

namespace {

bool IsFolder(const fs::path& p) {
  std::error_code ec;
  return fs::is_directory(p, ec);
}

struct FindObject {
  uintptr_t address = 0;
  std::string name;
  bool found = false;
};

// the loaded object (executable or shared library) whose segments hold `address`
int VisitObject(struct dl_phdr_info* info, size_t, void* data) {
  auto* find = static_cast<FindObject*>(data);
  for (int i = 0; i < info->dlpi_phnum; ++i) {
    const ElfW(Phdr)& ph = info->dlpi_phdr[i];
    if (ph.p_type != PT_LOAD) continue;
    const uintptr_t begin = info->dlpi_addr + ph.p_vaddr;
    if (find->address >= begin && find->address < begin + ph.p_memsz) {
      find->name = info->dlpi_name ? info->dlpi_name : "";
      find->found = true;
      return 1;
    }
  }
  return 0;
}

// The file of the binary this code is linked into: the CLI, a test, or the plug-in (core is a
// static library, so each of them holds its own copy). The main program has an empty name in
// the loader's list, hence /proc/self/exe for it.
fs::path ContainingBinary() {
  FindObject find;
  find.address = reinterpret_cast<uintptr_t>(&ContainingBinary);
  dl_iterate_phdr(VisitObject, &find);
  std::error_code ec;
  fs::path file = (find.found && !find.name.empty()) ? fs::path(find.name)
                                                     : fs::read_symlink("/proc/self/exe", ec);
  if (ec || file.empty()) return {};
  const fs::path canonical = fs::weakly_canonical(file, ec);
  return ec ? file : canonical;
}

// whether `file` lies inside `folder` (both canonical)
bool Inside(const fs::path& file, const fs::path& folder) {
  auto f = file.begin();
  for (auto d = folder.begin(); d != folder.end(); ++d, ++f) {
    if (d->empty()) continue;  // a trailing separator
    if (f == file.end() || *f != *d) return false;
  }
  return true;
}

std::string LocateShippedData() {
  const fs::path binary = ContainingBinary();
  // an installed binary, <prefix>/bin/posecast or <prefix>/lib/posecast/libposecast_plugin.so:
  // <prefix>/share/posecast is within three folders up, wherever the prefix was moved
  if (!binary.empty()) {
    fs::path dir = binary.parent_path();
    for (int up = 0; up < 3 && !dir.empty(); ++up, dir = dir.parent_path()) {
      const fs::path data = dir / POSECAST_DATA_INSTALL_SUBDIR;
      if (IsFolder(data / "maps")) return data.string();
      if (dir == dir.root_path()) break;
    }
  }
  // a binary of the build tree: the source tree's data
  std::error_code ec;
  const fs::path build_dir = fs::weakly_canonical(POSECAST_BUILD_DIR, ec);
  if (!binary.empty() && !ec && Inside(binary, build_dir) && IsFolder(POSECAST_SOURCE_DATA_DIR))
    return POSECAST_SOURCE_DATA_DIR;
  if (IsFolder(POSECAST_INSTALL_DATA_DIR)) return POSECAST_INSTALL_DATA_DIR;
  // a binary copied out of its tree: the source tree is the last place data can be
  if (IsFolder(POSECAST_SOURCE_DATA_DIR)) return POSECAST_SOURCE_DATA_DIR;
  return POSECAST_INSTALL_DATA_DIR;
}

std::string UserDataDir() {
  if (const char* xdg = std::getenv("XDG_DATA_HOME"); xdg && xdg[0] == '/')
    return (fs::path(xdg) / "posecast").string();
  if (const char* home = std::getenv("HOME"); home && *home)
    return (fs::path(home) / ".local" / "share" / "posecast").string();
  return {};
}

}  // namespace

std::string ShippedDataDir() {
  if (const char* env = std::getenv("POSECAST_DATA_DIR"); env && *env) return env;
  static const std::string located = LocateShippedData();
  return located;
}

std::string DataDir() { return ShippedDataDir(); }

std::vector<DataFolder> DataSearchPath() {
  std::vector<DataFolder> path;
  if (const char* env = std::getenv("POSECAST_DATA_PATH"); env) {
    const std::string list = env;
    size_t begin = 0;
    while (begin <= list.size()) {
      size_t end = list.find(':', begin);
      if (end == std::string::npos) end = list.size();
      if (end > begin) path.push_back({list.substr(begin, end - begin), "POSECAST_DATA_PATH"});
      begin = end + 1;
    }
  }
  if (std::string user = UserDataDir(); !user.empty()) path.push_back({user, "user"});
  path.push_back({ShippedDataDir(), "shipped"});
  for (DataFolder& f : path) f.exists = IsFolder(f.path);
  return path;
}

std::vector<std::string> DataCandidates(const std::string& relative) {
  std::vector<std::string> candidates;
  for (const DataFolder& f : DataSearchPath())
    candidates.push_back((fs::path(f.path) / relative).string());
  return candidates;
}

std::string DataPath(const std::string& relative) {
  const std::vector<std::string> candidates = DataCandidates(relative);
  for (const std::string& c : candidates) {
    std::error_code ec;
    if (fs::exists(c, ec)) return c;
  }
  return candidates.back();
}

std::vector<std::string> DataFolders(const std::string& relative) {
  std::vector<std::string> folders;
  for (const std::string& c : DataCandidates(relative))
    if (IsFolder(c)) folders.push_back(c);
  return folders;
}

std::string DataCandidatesText(const std::string& relative) {
  std::string text;
  for (const std::string& c : DataCandidates(relative)) text += (text.empty() ? "" : ", ") + c;
  return text;
}

void AddDataFolder(const std::string& folder) {
  // the folders added so far and $POSECAST_DATA_PATH as the process started
  static std::vector<std::string> added;
  static const std::string original = [] {
    const char* env = std::getenv("POSECAST_DATA_PATH");
    return std::string(env ? env : "");
  }();
  std::error_code ec;
  const fs::path absolute = fs::absolute(folder, ec);
  added.push_back(ec ? folder : absolute.lexically_normal().string());
  std::string value;
  for (const std::string& a : added) value += (value.empty() ? "" : ":") + a;
  if (!original.empty()) value += ":" + original;
  setenv("POSECAST_DATA_PATH", value.c_str(), 1);
}

const char* PosecastVersion() { return POSECAST_VERSION; }

}  // namespace posecast
