// Rigid meshes from files (occluders: furniture, walls), loaded with Assimp.
#pragma once

#include <string>

#include "posecast/core/status.h"
#include "posecast/core/triangle_mesh.h"

namespace posecast {

/// Which way is up in a mesh file.
enum class MeshUpAxis {
  kFromFile,  ///< glTF: Y; FBX: its metadata; formats without metadata (OBJ, PLY, STL): Y
  kY,         ///< the file is Y up
  kZ,         ///< the file is Z up already (e.g. a .ply that posecast exported)
};

/// Loads every mesh of a file (any format Assimp reads) into one triangle mesh with all node
/// transforms applied, normalised to the posecast world frame as LoadSkinnedMesh does (metres;
/// FBX units from its metadata) without moving it onto the floor. Errors name the file.
StatusOr<TriangleMesh> LoadTriangleMesh(const std::string& path,
                                        MeshUpAxis up = MeshUpAxis::kFromFile);

}  // namespace posecast
