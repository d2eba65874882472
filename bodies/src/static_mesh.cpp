#include "posecast/bodies/static_mesh.h"

#include <assimp/postprocess.h>
#include <assimp/scene.h>
#include <assimp/Importer.hpp>

#include <cctype>
#include <cmath>
#include <filesystem>

#include "assimp_frames.h"
#include "gltf_check.h"

namespace posecast {

StatusOr<TriangleMesh> LoadTriangleMesh(const std::string& path, MeshUpAxis up) {
  POSECAST_RETURN_IF_ERROR(CheckGltfForAssimp(path));
  Assimp::Importer importer;
  // PreTransformVertices bakes every node transform into the vertices
  const aiScene* scene =
      importer.ReadFile(path, aiProcess_Triangulate | aiProcess_JoinIdenticalVertices |
                                  aiProcess_PreTransformVertices);
  if (!scene || (scene->mFlags & AI_SCENE_FLAGS_INCOMPLETE))
    return InvalidArgumentError(path + ": cannot read mesh: " + importer.GetErrorString());
  std::string ext = std::filesystem::path(path).extension().string();
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  const bool gltf = ext == ".gltf" || ext == ".glb";
  Eigen::Matrix3d to_z_up = gltf ? YUpToZUp().toRotationMatrix() : assimp_frames::FileToZUp(scene);
  if (up == MeshUpAxis::kY) to_z_up = YUpToZUp().toRotationMatrix();
  if (up == MeshUpAxis::kZ) to_z_up = Eigen::Matrix3d::Identity();
  double unit = 1.0;
  double fbx_unit = 0;
  if (ext == ".fbx" && assimp_frames::MetadataNumber(scene, "UnitScaleFactor", &fbx_unit) &&
      fbx_unit > 0)
    unit = fbx_unit * 0.01;

  size_t vertices = 0, triangles = 0;
  for (unsigned m = 0; m < scene->mNumMeshes; ++m) {
    vertices += scene->mMeshes[m]->mNumVertices;
    for (unsigned f = 0; f < scene->mMeshes[m]->mNumFaces; ++f)
      triangles += scene->mMeshes[m]->mFaces[f].mNumIndices == 3;
  }
  if (triangles == 0) return InvalidArgumentError(path + ": expected triangles, found none");
  if (vertices > UINT32_MAX) return InvalidArgumentError(path + ": more than 2^32 vertices");
  TriangleMesh out;
  out.vertices.resize(3, static_cast<Eigen::Index>(vertices));
  out.triangles.resize(3, static_cast<Eigen::Index>(triangles));
  size_t v0 = 0, t = 0;
  for (unsigned m = 0; m < scene->mNumMeshes; ++m) {
    const aiMesh* mesh = scene->mMeshes[m];
    for (unsigned v = 0; v < mesh->mNumVertices; ++v) {
      const aiVector3D& p = mesh->mVertices[v];
      if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z))
        return InvalidArgumentError(path + ": mesh '" + mesh->mName.C_Str() + "' vertex " +
                                    std::to_string(v) +
                                    " has a non-finite position; expected "
                                    "finite coordinates");
      out.vertices.col(static_cast<Eigen::Index>(v0 + v)) =
          (unit * (to_z_up * Eigen::Vector3d(p.x, p.y, p.z))).cast<float>();
    }
    for (unsigned f = 0; f < mesh->mNumFaces; ++f) {
      const aiFace& face = mesh->mFaces[f];
      if (face.mNumIndices != 3) continue;  // points and lines are not surfaces
      for (int k = 0; k < 3; ++k)
        out.triangles(k, static_cast<Eigen::Index>(t)) =
            static_cast<uint32_t>(v0 + face.mIndices[k]);
      ++t;
    }
    v0 += mesh->mNumVertices;
  }
  return out;
}

}  // namespace posecast
