#include "posecast/bodies/mesh_export.h"

#include <atomic>
#include <cctype>
#include <filesystem>
#include <memory>

#include <unistd.h>

#include <assimp/material.h>
#include <assimp/scene.h>
#include <assimp/Exporter.hpp>

namespace posecast {
namespace {

bool EndsWith(const std::string& s, const std::string& suffix) {
  if (s.size() < suffix.size()) return false;
  for (size_t i = 0; i < suffix.size(); ++i) {
    const char c = static_cast<char>(
        std::tolower(static_cast<unsigned char>(s[s.size() - suffix.size() + i])));
    if (c != suffix[i]) return false;
  }
  return true;
}

// an aiScene holding one triangle mesh; aiScene's destructor frees what is allocated here
std::unique_ptr<aiScene> MakeScene(const TriangleMesh& mesh, bool y_up) {
  auto scene = std::make_unique<aiScene>();
  scene->mRootNode = new aiNode("posecast_mesh");
  scene->mRootNode->mNumMeshes = 1;
  scene->mRootNode->mMeshes = new unsigned[1]{0};
  scene->mNumMaterials = 1;
  scene->mMaterials = new aiMaterial* [1] { new aiMaterial() };
  scene->mNumMeshes = 1;
  scene->mMeshes = new aiMesh* [1] { new aiMesh() };
  aiMesh* m = scene->mMeshes[0];
  m->mName = "body";
  m->mMaterialIndex = 0;
  m->mPrimitiveTypes = aiPrimitiveType_TRIANGLE;
  m->mNumVertices = static_cast<unsigned>(mesh.vertex_count());
  m->mVertices = new aiVector3D[m->mNumVertices];
  for (unsigned i = 0; i < m->mNumVertices; ++i) {
    const auto v = mesh.vertices.col(i);
    m->mVertices[i] = y_up ? aiVector3D(v.x(), v.z(), -v.y()) : aiVector3D(v.x(), v.y(), v.z());
  }
  m->mNumFaces = static_cast<unsigned>(mesh.triangle_count());
  m->mFaces = new aiFace[m->mNumFaces];
  for (unsigned t = 0; t < m->mNumFaces; ++t) {
    aiFace& f = m->mFaces[t];
    f.mNumIndices = 3;
    f.mIndices = new unsigned[3]{mesh.triangles(0, t), mesh.triangles(1, t), mesh.triangles(2, t)};
  }
  return scene;
}

}  // namespace

Status ExportMesh(const TriangleMesh& mesh, const std::string& path) {
  const char* format = nullptr;
  bool y_up = false;
  if (EndsWith(path, ".ascii.ply")) {
    format = "ply";
  } else if (EndsWith(path, ".ply")) {
    format = "plyb";
  } else if (EndsWith(path, ".glb")) {
    format = "glb2";
    y_up = true;
  } else {
    return InvalidArgumentError(path + ": unknown mesh extension '" +
                                std::filesystem::path(path).extension().string() +
                                "', expected .glb, .ply or .ascii.ply");
  }
  if (mesh.triangles.size() != 0 &&
      mesh.triangles.maxCoeff() >= static_cast<uint32_t>(mesh.vertex_count()))
    return InvalidArgumentError(path + ": a triangle indexes vertex " +
                                std::to_string(mesh.triangles.maxCoeff()) + " of " +
                                std::to_string(mesh.vertex_count()));

  const std::unique_ptr<aiScene> scene = MakeScene(mesh, y_up);
  // a unique temporary in the same folder so the rename is atomic
  static std::atomic<unsigned> counter{0};
  const std::string tmp =
      path + ".tmp" + std::to_string(::getpid()) + "_" + std::to_string(counter.fetch_add(1));
  Assimp::Exporter exporter;
  if (exporter.Export(scene.get(), format, tmp) != AI_SUCCESS) {
    std::error_code ec;
    std::filesystem::remove(tmp, ec);
    return IoError(path + ": could not write the mesh: " + exporter.GetErrorString());
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    std::filesystem::remove(tmp, ec);
    return IoError(path + ": could not move the finished file into place: " + ec.message());
  }
  return Status::Ok();
}

}  // namespace posecast
