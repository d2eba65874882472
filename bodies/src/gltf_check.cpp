#include "gltf_check.h"

#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>

#include <nlohmann/json.hpp>

#include "posecast/core/file_read.h"

namespace posecast {
namespace {

using json = nlohmann::json;

uint32_t Le32(const unsigned char* p) {
  return uint32_t{p[0]} | uint32_t{p[1]} << 8 | uint32_t{p[2]} << 16 | uint32_t{p[3]} << 24;
}

// the JSON chunk of a .glb, its chunk lengths checked against the file's size
StatusOr<std::string> GlbJson(const std::string& path, uint64_t size) {
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (f == nullptr) return IoError(path + ": cannot open the glTF file");
  unsigned char head[20] = {0};
  const size_t got = std::fread(head, 1, sizeof head, f);
  auto fail = [&](const std::string& what) {
    std::fclose(f);
    return InvalidArgumentError(path + ": " + what);
  };
  if (got < sizeof head || std::memcmp(head, "glTF", 4) != 0)
    return fail("not a binary glTF file (expected the 'glTF' magic and a 20-byte header)");
  const uint32_t version = Le32(head + 4), length = Le32(head + 8);
  const uint32_t json_bytes = Le32(head + 12), json_type = Le32(head + 16);
  if (version != 2) return fail("glb version " + std::to_string(version) + ", expected 2");
  if (length > size)
    return fail("the glb header announces " + std::to_string(length) + " bytes, the file has " +
                std::to_string(size));
  if (json_type != 0x4E4F534Au) return fail("the first glb chunk is not JSON");
  if (uint64_t{json_bytes} > uint64_t{length} - 20)
    return fail("the glb JSON chunk announces " + std::to_string(json_bytes) + " bytes, the " +
                "file has " + std::to_string(length - 20) + " after the header");
  std::string text(json_bytes, '\0');
  if (json_bytes > 0 && std::fread(text.data(), 1, json_bytes, f) != json_bytes)
    return fail("cannot read the glb JSON chunk");
  // the binary chunk, if any, must fit too
  const uint64_t after = 20 + uint64_t{json_bytes};
  unsigned char bin[8];
  if (after + 8 <= length && std::fread(bin, 1, 8, f) == 8 &&
      uint64_t{Le32(bin)} > uint64_t{length} - after - 8)
    return fail("the glb binary chunk announces " + std::to_string(Le32(bin)) + " bytes, the " +
                "file has " + std::to_string(length - after - 8) + " after its header");
  std::fclose(f);
  return text;
}

// one skin's inverse bind matrices against its joints
Status CheckSkin(const json& doc, size_t s, const std::string& path) {
  const json& skin = doc["skins"][s];
  const std::string where = path + ": skins[" + std::to_string(s) + "]";
  if (!skin.is_object() || !skin.contains("joints") || !skin["joints"].is_array())
    return InvalidArgumentError(where + ": expected an object with a 'joints' list");
  const size_t joints = skin["joints"].size();
  if (!skin.contains("inverseBindMatrices"))
    return UnsupportedError(where +
                            " has no 'inverseBindMatrices' (glTF reads that as identity "
                            "matrices, but Assimp 5.2.5 crashes on it): store " +
                            std::to_string(joints) + " identity matrices");
  const json& index = skin["inverseBindMatrices"];
  const json& accessors = doc.contains("accessors") ? doc["accessors"] : json::array();
  if (!index.is_number_unsigned() || !accessors.is_array() ||
      index.get<size_t>() >= accessors.size())
    return InvalidArgumentError(where + ".inverseBindMatrices: expected the index of one of the " +
                                std::to_string(accessors.is_array() ? accessors.size() : 0) +
                                " accessors");
  const size_t a = index.get<size_t>();
  const json& acc = accessors[a];
  const std::string acc_where = where + ".inverseBindMatrices (accessor " + std::to_string(a) + ")";
  if (!acc.is_object() || acc.value("type", "") != "MAT4" || acc.value("componentType", 0) != 5126)
    return InvalidArgumentError(acc_where + ": expected a MAT4 accessor of floats (5126)");
  const json& count = acc.contains("count") ? acc["count"] : json();
  if (!count.is_number_unsigned() || count.get<uint64_t>() < joints)
    return InvalidArgumentError(acc_where + ": holds " +
                                (count.is_number() ? count.dump() : std::string("no 'count' of")) +
                                " matrices, the skin has " + std::to_string(joints) + " joints");
  if (!acc.contains("bufferView")) return Status::Ok();  // all zeros, by the spec
  const json& views = doc.contains("bufferViews") ? doc["bufferViews"] : json::array();
  const json& view = acc["bufferView"];
  if (!view.is_number_unsigned() || !views.is_array() || view.get<size_t>() >= views.size() ||
      !views[view.get<size_t>()].is_object())
    return InvalidArgumentError(acc_where + ": 'bufferView' names no buffer view");
  const json& bv = views[view.get<size_t>()];
  const uint64_t offset = acc.value("byteOffset", uint64_t{0});
  const uint64_t view_bytes = bv.value("byteLength", uint64_t{0});
  const uint64_t stride = bv.value("byteStride", uint64_t{0});
  const uint64_t step = stride > 64 ? stride : 64;
  const uint64_t n = count.get<uint64_t>();
  if (n > view_bytes || offset > view_bytes || (n > 0 && (n - 1) * step + 64 > view_bytes - offset))
    return InvalidArgumentError(acc_where + ": " + std::to_string(n) + " matrices from byte " +
                                std::to_string(offset) + " do not fit in buffer view " +
                                view.dump() + " of " + std::to_string(view_bytes) + " bytes");
  return Status::Ok();
}

}  // namespace

Status CheckGltfForAssimp(const std::string& path) {
  POSECAST_ASSIGN_OR_RETURN(const uint64_t size, CheckInputFile(path, kMaxMeshFileBytes, "mesh"));
  std::string ext = std::filesystem::path(path).extension().string();
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  std::string text;
  if (ext == ".glb") {
    POSECAST_ASSIGN_OR_RETURN(text, GlbJson(path, size));
  } else if (ext == ".gltf") {
    POSECAST_ASSIGN_OR_RETURN(text, ReadInputFile(path, kMaxMeshFileBytes, "mesh"));
  } else {
    return Status::Ok();
  }
  const json doc = json::parse(text, nullptr, /*allow_exceptions=*/false);
  if (doc.is_discarded() || !doc.is_object())
    return InvalidArgumentError(path + ": the glTF JSON does not parse as a JSON object");
  if (!doc.contains("skins")) return Status::Ok();
  if (!doc["skins"].is_array()) return InvalidArgumentError(path + ": 'skins' must be a list");
  for (size_t s = 0; s < doc["skins"].size(); ++s)
    POSECAST_RETURN_IF_ERROR(CheckSkin(doc, s, path));
  return Status::Ok();
}

}  // namespace posecast
