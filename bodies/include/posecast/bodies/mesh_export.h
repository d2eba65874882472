// Writing posed triangle meshes to files for inspection in a viewer (Blender, MeshLab).
#pragma once

#include <string>

#include "posecast/core/status.h"
#include "posecast/core/triangle_mesh.h"

namespace posecast {

/// Writes a world-frame triangle mesh (metres, Z up) to `path`; the format follows the
/// extension (case-insensitive):
///   .glb  binary glTF 2.0; vertices are rotated into glTF's Y-up frame, (x, y, z) -> (x, z, -y),
///         so the body stands upright in a glTF viewer.
///   .ply  binary little-endian PLY in the posecast frame;  .ascii.ply  ASCII PLY.
/// The file is written under a temporary name in the same folder and renamed when complete, so
/// a failure leaves no partial file. An unknown extension is an InvalidArgument error naming it;
/// a mesh with an out-of-range vertex index is an InvalidArgument error; a failed write is an
/// IoError naming the path.
Status ExportMesh(const TriangleMesh& mesh, const std::string& path);

}  // namespace posecast
