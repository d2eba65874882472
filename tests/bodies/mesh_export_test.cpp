#include "posecast/bodies/mesh_export.h"

#include <filesystem>
#include <string>

#include <assimp/postprocess.h>
#include <assimp/scene.h>
#include <gtest/gtest.h>
#include <assimp/Importer.hpp>

namespace posecast {
namespace {

// a unit tetrahedron standing on the floor, 1 m tall along z
TriangleMesh Tetrahedron() {
  TriangleMesh m;
  m.vertices.resize(3, 4);
  m.vertices << 0, 1, 0, 0.25f,  //
      0, 0, 1, 0.25f,            //
      0, 0, 0, 1;
  m.triangles.resize(3, 4);
  m.triangles << 0, 0, 0, 1,  //
      2, 1, 3, 2,             //
      1, 3, 2, 3;
  return m;
}

std::string TempFolder(const std::string& name) {
  const std::string dir = ::testing::TempDir() + "/mesh_export_" + name;
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

int FileCount(const std::string& dir) {
  int n = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir)) n += e.is_regular_file();
  return n;
}

// reads a file back with Assimp and returns its only mesh's vertices in file coordinates
Eigen::Matrix3Xf ReadBack(const std::string& path, int* triangles) {
  Assimp::Importer importer;
  const aiScene* scene = importer.ReadFile(path, 0);
  EXPECT_NE(scene, nullptr) << importer.GetErrorString();
  if (scene == nullptr || scene->mNumMeshes != 1) return {};
  const aiMesh* mesh = scene->mMeshes[0];
  *triangles = static_cast<int>(mesh->mNumFaces);
  Eigen::Matrix3Xf v(3, mesh->mNumVertices);
  for (unsigned i = 0; i < mesh->mNumVertices; ++i)
    v.col(i) << mesh->mVertices[i].x, mesh->mVertices[i].y, mesh->mVertices[i].z;
  return v;
}

// exporters may reorder or duplicate vertices: compare as point sets
double SetDistance(const Eigen::Matrix3Xf& a, const Eigen::Matrix3Xf& b) {
  double worst = 0;
  for (int i = 0; i < a.cols(); ++i)
    worst =
        std::max(worst, static_cast<double>((b.colwise() - a.col(i)).colwise().norm().minCoeff()));
  for (int i = 0; i < b.cols(); ++i)
    worst =
        std::max(worst, static_cast<double>((a.colwise() - b.col(i)).colwise().norm().minCoeff()));
  return worst;
}

TEST(ExportMeshTest, PlyBinaryAndAsciiRoundTrip) {
  const std::string dir = TempFolder("ply");
  const TriangleMesh mesh = Tetrahedron();
  for (const char* name : {"tet.ply", "tet.ascii.ply"}) {
    const std::string path = dir + "/" + name;
    ASSERT_TRUE(ExportMesh(mesh, path).ok());
    int triangles = 0;
    const Eigen::Matrix3Xf v = ReadBack(path, &triangles);
    EXPECT_EQ(triangles, 4) << name;
    ASSERT_GT(v.cols(), 0);
    EXPECT_LT(SetDistance(v, mesh.vertices), 1e-6) << name;
  }
  EXPECT_EQ(FileCount(dir), 2);  // no temporary left behind
}

TEST(ExportMeshTest, GlbIsWrittenYUp) {
  const std::string dir = TempFolder("glb");
  const TriangleMesh mesh = Tetrahedron();
  const std::string path = dir + "/tet.glb";
  ASSERT_TRUE(ExportMesh(mesh, path).ok());
  int triangles = 0;
  const Eigen::Matrix3Xf v = ReadBack(path, &triangles);
  EXPECT_EQ(triangles, 4);
  // posecast (x, y, z) is glTF (x, z, -y): the apex at z = 1 is at glTF y = 1
  Eigen::Matrix3Xf expected(3, mesh.vertices.cols());
  expected.row(0) = mesh.vertices.row(0);
  expected.row(1) = mesh.vertices.row(2);
  expected.row(2) = -mesh.vertices.row(1);
  EXPECT_LT(SetDistance(v, expected), 1e-6);
  EXPECT_EQ(FileCount(dir), 1);
}

TEST(ExportMeshTest, UnknownExtensionIsRejectedAndNamed) {
  const std::string dir = TempFolder("bad");
  const Status s = ExportMesh(Tetrahedron(), dir + "/tet.stl");
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(s.message().find(".stl"), std::string::npos) << s.message();
  EXPECT_EQ(FileCount(dir), 0);
}

TEST(ExportMeshTest, BadIndexAndUnwritableFolderAreErrors) {
  TriangleMesh mesh = Tetrahedron();
  mesh.triangles(2, 3) = 9;
  const std::string dir = TempFolder("index");
  EXPECT_EQ(ExportMesh(mesh, dir + "/tet.ply").code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(FileCount(dir), 0);
  // triangles without any vertex index past the end too
  TriangleMesh no_vertices = Tetrahedron();
  no_vertices.vertices.resize(3, 0);
  for (const char* name : {"/none.ply", "/none.glb"})
    EXPECT_EQ(ExportMesh(no_vertices, dir + name).code(), StatusCode::kInvalidArgument) << name;
  EXPECT_EQ(FileCount(dir), 0);
  const Status s = ExportMesh(Tetrahedron(), dir + "/no/such/folder/tet.ply");
  EXPECT_EQ(s.code(), StatusCode::kIoError);
  EXPECT_NE(s.message().find("tet.ply"), std::string::npos);
}

}  // namespace
}  // namespace posecast
