// Rigid meshes from files (occluders: furniture, walls), loaded with Assimp.
#pragma once

#include <string>

#include "posecast/core/status.h"
#include "posecast/core/triangle_mesh.h"

namespace posecast {

/// Loads every mesh of a file (any format Assimp reads) into one triangle mesh with all node
/// transforms applied, normalised to the posecast world frame as LoadSkinnedMesh does (glTF is
/// Y up and metres; other formats follow their up-axis and unit metadata), without moving it
/// onto the floor. Errors name the file.
StatusOr<TriangleMesh> LoadTriangleMesh(const std::string& path);

}  // namespace posecast
