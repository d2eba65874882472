// glTF files Assimp 5.2.5 crashes on or reads out of bounds, and non-finite vertices: each is a
// one-line error naming the file and what was expected. The files are built here: a skinned
// triangle on two joints, its buffer embedded as a data URI.
#include <unistd.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "posecast/bodies/skinned_mesh.h"
#include "posecast/bodies/static_mesh.h"

namespace posecast {
namespace {

namespace fs = std::filesystem;

std::string Base64(const std::string& in) {
  static const char* k = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  size_t i = 0;
  for (; i + 2 < in.size(); i += 3) {
    const uint32_t v =
        uint32_t(uint8_t(in[i])) << 16 | uint32_t(uint8_t(in[i + 1])) << 8 | uint8_t(in[i + 2]);
    for (int s = 18; s >= 0; s -= 6) out += k[(v >> s) & 63];
  }
  if (i + 1 == in.size()) {
    const uint32_t v = uint32_t(uint8_t(in[i])) << 16;
    out += std::string{k[(v >> 18) & 63], k[(v >> 12) & 63], '=', '='};
  } else if (i + 2 == in.size()) {
    const uint32_t v = uint32_t(uint8_t(in[i])) << 16 | uint32_t(uint8_t(in[i + 1])) << 8;
    out += std::string{k[(v >> 18) & 63], k[(v >> 12) & 63], k[(v >> 6) & 63], '='};
  }
  return out;
}

template <typename T>
void Put(std::string* bytes, const std::vector<T>& v) {
  bytes->append(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(T));
}

struct GltfSpec {
  bool inverse_bind = true;
  int inverse_bind_count = 2;  // the skin has 2 joints
  float first_x = 0.0f;        // x of vertex 0
};

// a .gltf of one skinned triangle: positions (36 bytes), joints (12), weights (48), then the
// inverse bind matrices (64 each)
std::string MakeGltf(const GltfSpec& spec) {
  std::string buf;
  Put(&buf, std::vector<float>{spec.first_x, 0, 0, 1, 0, 0, 0, 1, 0});
  Put(&buf, std::vector<uint8_t>{0, 1, 0, 0, 0, 1, 0, 0, 1, 0, 0, 0});
  Put(&buf, std::vector<float>{1, 0, 0, 0, 0.5f, 0.5f, 0, 0, 1, 0, 0, 0});
  const int n_ibm = spec.inverse_bind_count;
  for (int m = 0; m < n_ibm; ++m)
    Put(&buf, std::vector<float>{1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1});
  const std::string ibm = spec.inverse_bind ? R"(, "inverseBindMatrices": 3)" : std::string();
  return R"({"asset": {"version": "2.0"}, "scene": 0, "scenes": [{"nodes": [0, 1]}],
  "nodes": [{"mesh": 0, "skin": 0}, {"name": "root", "children": [2]},
            {"name": "tip", "translation": [0, 1, 0]}],
  "meshes": [{"primitives": [{"attributes": {"POSITION": 0, "JOINTS_0": 1, "WEIGHTS_0": 2}}]}],
  "skins": [{"joints": [1, 2])" +
         ibm + R"(}],
  "accessors": [
    {"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3",
     "min": [0, 0, 0], "max": [1, 1, 0]},
    {"bufferView": 1, "componentType": 5121, "count": 3, "type": "VEC4"},
    {"bufferView": 2, "componentType": 5126, "count": 3, "type": "VEC4"},
    {"bufferView": 3, "componentType": 5126, "count": )" +
         std::to_string(spec.inverse_bind_count) + R"(, "type": "MAT4"}],
  "bufferViews": [{"buffer": 0, "byteOffset": 0, "byteLength": 36},
                  {"buffer": 0, "byteOffset": 36, "byteLength": 12},
                  {"buffer": 0, "byteOffset": 48, "byteLength": 48},
                  {"buffer": 0, "byteOffset": 96, "byteLength": )" +
         std::to_string(64 * n_ibm) + R"(}],
  "buffers": [{"byteLength": )" +
         std::to_string(buf.size()) + R"(, "uri": "data:application/octet-stream;base64,)" +
         Base64(buf) + R"("}]})";
}

class GltfCheckTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("posecast_gltf_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string Write(const std::string& name, const std::string& bytes) const {
    const std::string path = (dir_ / name).string();
    std::ofstream(path, std::ios::binary) << bytes;
    return path;
  }
  fs::path dir_;
};

TEST_F(GltfCheckTest, TheValidSkinLoads) {
  const std::string path = Write("ok.gltf", MakeGltf({}));
  auto mesh = LoadSkinnedMesh(path);
  ASSERT_TRUE(mesh.ok()) << mesh.status().ToString();
  EXPECT_EQ(mesh->bind_vertices.cols(), 3);
  EXPECT_EQ(mesh->skeleton.joint_names.size(), 2u);
}

TEST_F(GltfCheckTest, SkinWithoutInverseBindMatricesIsRefused) {
  GltfSpec spec;
  spec.inverse_bind = false;
  const std::string path = Write("no_ibm.gltf", MakeGltf(spec));
  auto mesh = LoadSkinnedMesh(path);
  ASSERT_FALSE(mesh.ok());
  EXPECT_EQ(mesh.status().code(), StatusCode::kUnsupported);
  EXPECT_EQ(mesh.status().message(),
            path +
                ": skins[0] has no 'inverseBindMatrices' (glTF reads that as identity "
                "matrices, but Assimp 5.2.5 crashes on it): store 2 identity matrices");
}

TEST_F(GltfCheckTest, InverseBindMatricesShorterThanTheJointsAreRefused) {
  GltfSpec spec;
  spec.inverse_bind_count = 1;
  const std::string path = Write("short_ibm.gltf", MakeGltf(spec));
  auto mesh = LoadSkinnedMesh(path);
  ASSERT_FALSE(mesh.ok());
  EXPECT_EQ(mesh.status().message(),
            path +
                ": skins[0].inverseBindMatrices (accessor 3): holds 1 matrices, the skin has "
                "2 joints");
}

TEST_F(GltfCheckTest, NonFiniteVertexIsRefusedNamingTheVertex) {
  GltfSpec spec;
  spec.first_x = std::nanf("");
  const std::string path = Write("nan.gltf", MakeGltf(spec));
  auto mesh = LoadSkinnedMesh(path);
  ASSERT_FALSE(mesh.ok());
  EXPECT_NE(mesh.status().message().find(path + ": mesh '"), std::string::npos)
      << mesh.status().message();
  EXPECT_NE(mesh.status().message().find("' vertex 0 is at (nan, 0.000000, 0.000000); expected "
                                         "finite coordinates"),
            std::string::npos)
      << mesh.status().message();
  auto props = LoadTriangleMesh(path);
  ASSERT_FALSE(props.ok());
  EXPECT_NE(props.status().message().find("vertex 0 has a non-finite position"), std::string::npos)
      << props.status().message();
}

TEST_F(GltfCheckTest, GlbJsonChunkLongerThanTheFileIsRefused) {
  // a 28-byte .glb whose JSON chunk claims 2^31 bytes
  std::string glb(28, '\0');
  auto le32 = [&](size_t at, uint32_t v) {
    for (int b = 0; b < 4; ++b) glb[at + b] = static_cast<char>((v >> (8 * b)) & 0xff);
  };
  std::memcpy(glb.data(), "glTF", 4);
  le32(4, 2);
  le32(8, 28);
  le32(12, 0x80000000u);
  le32(16, 0x4E4F534Au);  // "JSON"
  const std::string path = Write("huge.glb", glb);
  auto mesh = LoadSkinnedMesh(path);
  ASSERT_FALSE(mesh.ok());
  EXPECT_EQ(mesh.status().message(),
            path +
                ": the glb JSON chunk announces 2147483648 bytes, the file has 8 after the "
                "header");
}

TEST_F(GltfCheckTest, DeviceIsRefusedByName) {
  const std::string path = (dir_ / "zero.glb").string();
  fs::create_symlink("/dev/zero", path);
  auto mesh = LoadSkinnedMesh(path);
  ASSERT_FALSE(mesh.ok());
  EXPECT_EQ(mesh.status().message(),
            path + ": is a character device, expected a regular mesh file");
}

}  // namespace
}  // namespace posecast
