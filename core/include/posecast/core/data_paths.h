// Where posecast finds the data it ships: bodies, motion capture, joint maps, sensor presets.
#pragma once

#include <string>

namespace posecast {

/// The shipped data folder: $POSECAST_DATA_DIR when set, else the source tree's data/ when it
/// exists (a build tree), else the install prefix's share/posecast.
std::string DataDir();

/// `relative` resolved against DataDir(), e.g. DataPath("bodies/cesium-man.glb").
std::string DataPath(const std::string& relative);

/// posecast's version string, e.g. "0.1.0".
const char* PosecastVersion();

}  // namespace posecast
