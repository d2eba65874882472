// posecast_make_props OUT_DIR: writes the shipped furniture props, chair.glb, table.glb,
// crate.glb and cabinet.glb, into OUT_DIR as binary glTF (ExportMesh: Y up in the file, metres).
// Run it into data/props/ after changing MakeChairMesh(), MakeTableMesh(), MakeCrateMesh() or
// MakeCabinetMesh(); a test checks that the shipped files are the bytes it writes.
#include <cstdio>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "posecast/bodies/mesh_export.h"
#include "posecast/scenarios/occluders.h"

int main(int argc, char** argv) {
  if (argc != 2 || std::string(argv[1]) == "--help") {
    std::fprintf(stderr,
                 "usage: posecast_make_props OUT_DIR (writes chair.glb, table.glb, crate.glb, "
                 "cabinet.glb)\n");
    return argc == 2 ? 0 : 2;
  }
  const std::filesystem::path out = argv[1];
  std::error_code ec;
  std::filesystem::create_directories(out, ec);
  if (ec) {
    std::fprintf(stderr, "posecast_make_props: %s: cannot create the folder: %s\n",
                 out.string().c_str(), ec.message().c_str());
    return 1;
  }
  const std::vector<std::pair<std::string, posecast::TriangleMesh>> props = {
      {"chair.glb", posecast::MakeChairMesh()},
      {"table.glb", posecast::MakeTableMesh()},
      {"crate.glb", posecast::MakeCrateMesh()},
      {"cabinet.glb", posecast::MakeCabinetMesh()}};
  for (const auto& [name, mesh] : props) {
    const posecast::Status s = posecast::ExportMesh(mesh, (out / name).string());
    if (!s.ok()) {
      std::fprintf(stderr, "posecast_make_props: %s\n", s.message().c_str());
      return 1;
    }
    std::printf("%s: %d vertices, %d triangles\n", (out / name).string().c_str(),
                mesh.vertex_count(), mesh.triangle_count());
  }
  return 0;
}
