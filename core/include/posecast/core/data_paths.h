// Where posecast finds its data: bodies, motion capture, joint maps, sensor presets, props.
//
// The data is a search path, first match wins:
//   1. each folder of $POSECAST_DATA_PATH (colon-separated; `posecast --data DIR` puts DIR in
//      front of it, so the plug-in the CLI loads sees the same path);
//   2. the user's folder, $XDG_DATA_HOME/posecast (default ~/.local/share/posecast);
//   3. the shipped data, ShippedDataDir().
// A user adds a joint map, a preset or a body by dropping it into the same relative place of
// one of their folders (e.g. maps/my_rig.yaml); nothing of the shipped tree is copied.
#pragma once

#include <string>
#include <vector>

namespace posecast {

/// One folder of the data search path and where it came from ("POSECAST_DATA_PATH", "user",
/// "shipped"); `exists` says whether it is a folder now.
struct DataFolder {
  std::string path;
  std::string origin;
  bool exists = false;
};

/// The search path in order, folders that do not exist included (they are what was searched).
std::vector<DataFolder> DataSearchPath();

/// The shipped data folder: $POSECAST_DATA_DIR when set; else the share/posecast of the
/// installed tree that holds the binary with this code (the CLI in <prefix>/bin, the plug-in in
/// <prefix>/lib/posecast), found from the binary's own file, so a moved or relocated install
/// finds its own data; else, for a binary of the build tree, the source tree's data/; else the
/// configured install prefix's share/posecast.
std::string ShippedDataDir();

/// Same as ShippedDataDir(); the name older callers use.
std::string DataDir();

/// `relative` in every folder of the search path, in order, whether it exists or not, e.g.
/// DataCandidates("presets/sr4000.yaml"): what an error names as searched.
std::vector<std::string> DataCandidates(const std::string& relative);

/// The first candidate of DataCandidates(relative) that exists; the shipped one when none does
/// (so an error about it names a real place), e.g. DataPath("bodies/cesium-man.glb").
std::string DataPath(const std::string& relative);

/// The candidates of DataCandidates(relative) that are folders, in search order (e.g. every
/// maps/ folder a joint map may come from).
std::vector<std::string> DataFolders(const std::string& relative);

/// The candidates joined by ", " for a message: "a/maps, b/maps, c/maps".
std::string DataCandidatesText(const std::string& relative);

/// Puts `folder` (made absolute) in front of $POSECAST_DATA_PATH for this process and everything
/// it loads, after the folders added before it (what each `posecast --data DIR` does, so the
/// first one given is searched first).
void AddDataFolder(const std::string& folder);

/// posecast's version string, e.g. "0.1.0".
const char* PosecastVersion();

}  // namespace posecast
