// Checks of a glTF file that Assimp 5.2.5 does not make and crashes (or reads out of bounds)
// without: a skin with no inverse bind matrices, an inverse bind matrix accessor shorter than
// the skin's joint list, a .glb chunk longer than the file.
#pragma once

#include <string>

#include "posecast/core/status.h"

namespace posecast {

/// The largest mesh file posecast opens (1 GiB, as for BVH files).
inline constexpr uint64_t kMaxMeshFileBytes = uint64_t{1} << 30;

/// For a .gltf or .glb `path`: checks the .glb container (header length, chunk lengths inside
/// the file, a JSON first chunk) and, in the JSON, that every skin names an inverseBindMatrices
/// accessor of at least as many MAT4 floats as the skin has joints, which lie inside its
/// buffer view. Other files pass. Errors name the file and the JSON path, e.g.
/// "man.gltf: skins[0].inverseBindMatrices: accessor 3 holds 1 matrix, the skin has 19 joints".
Status CheckGltfForAssimp(const std::string& path);

}  // namespace posecast
