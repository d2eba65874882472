// Action labels of motion clips, read from a manifest next to the clips (data/mocap/actions.yaml).
//
// Format (schema posecast.actions/1):
//   schema: posecast.actions/1
//   clips:
//     cmu-3dsmax/131_01.bvh: walk    # clip path relative to the manifest's folder: label
#pragma once

#include <map>
#include <string>

#include "posecast/core/status.h"

namespace posecast {

/// Clip path (relative to the manifest's folder, '/' separated) -> action label.
struct ActionManifest {
  std::string folder;  ///< the folder that holds the manifest
  std::map<std::string, std::string> labels;

  /// The label of a clip given by any path inside `folder`; NotFound naming the manifest when
  /// the clip is not listed.
  StatusOr<std::string> LabelFor(const std::string& clip_path) const;
};

/// Parses a manifest; errors name the file, line and key. Labels are lowercase words joined by
/// '-' (e.g. bend-lift-arm).
StatusOr<ActionManifest> ParseActionManifest(const std::string& yaml_text,
                                             const std::string& source, const std::string& folder);
/// Reads `path` (default DataPath("mocap/actions.yaml")).
StatusOr<ActionManifest> LoadActionManifest(const std::string& path = "");

}  // namespace posecast
