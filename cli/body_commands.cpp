// `posecast body info|pose`: inspect and pose rigged body meshes.
#include <cstdio>
#include <filesystem>
#include <string>

#include "cli_commands.h"
#include "posecast/bodies/body.h"
#include "posecast/bodies/mesh_export.h"
#include "posecast/bodies/retarget.h"
#include "posecast/bodies/skinning.h"
#include "posecast/bodies/static_mesh.h"
#include "posecast/core/atomic_file.h"
#include "posecast/core/data_paths.h"
#include "posecast/renderer/png_io.h"
#include "posecast/renderer/preview.h"
#include "posecast/renderer/renderer.h"

namespace posecast::cli {
namespace {

Status BodyInfo(const std::string& path) {
  StatusOr<Body> loaded = LoadBody(path);
  if (!loaded.ok()) {
    // no map knows the rig: its joint names and a draft map, to write one from
    if (loaded.status().message().find("no joint map matches") != std::string::npos) {
      StatusOr<SkinnedMesh> mesh = LoadSkinnedMesh(path);
      if (mesh.ok())
        std::printf(
            "no joint map matches; a draft from the rig's joint names (check it, then "
            "save it as a .yaml file in %s):\n%s",
            JointMapFolderHint().c_str(),
            DraftJointMap(mesh->skeleton.joint_names, false,
                          std::filesystem::path(path).stem().string())
                .c_str());
    }
    return loaded.status();
  }
  Body& body = *loaded;
  const RestPoseKind rest = ClassifyRestPose(body);
  std::printf("body:       %s\n", path.c_str());
  std::printf("vertices:   %d\n", body.mesh.vertex_count());
  std::printf("triangles:  %d\n", body.mesh.triangle_count());
  std::printf("joints:     %d\n", body.mesh.skeleton.joint_count());
  std::printf("height_m:   %.3f\n", RestHeight(body.mesh));
  std::printf("rest_pose:  %s (upper arms %.1f deg below horizontal)\n", rest.name.c_str(),
              rest.arm_angle_deg);
  std::printf("joint_map:  %s (%s)\n", body.map.name.c_str(), body.map.source.c_str());
  std::printf("animations: %zu\n", body.mesh.animations.size());
  int found = 0;
  for (int j = 0; j < kJointCount; ++j) found += body.JointIndexFor(static_cast<Joint>(j)) >= 0;
  std::printf("ground-truth joints found: %d of %d\n", found, kJointCount);
  for (int j = 0; j < kJointCount; ++j) {
    const int index = body.JointIndexFor(static_cast<Joint>(j));
    std::printf("  %-15s <- %s\n", std::string(kJointNames[j]).c_str(),
                index >= 0 ? body.mesh.skeleton.joint_names[index].c_str() : "(missing)");
  }
  return Status::Ok();
}

struct PoseArgs {
  std::string body = "bodies/quaternius-human-male.glb";
  std::string clip = "mocap/cmu-3dsmax/131_01.bvh";
  int frame = 0;
  double fps = 0;
  std::string out;
  std::string preview;
};

// front and side depth views of the mesh file just written, read back through Assimp: what a
// user would see opening it in a viewer
Status PreviewMeshFile(const std::string& mesh_path, const std::string& png_path) {
  // .glb is written Y up for glTF viewers; .ply in posecast's own Z-up frame
  const bool ply = mesh_path.size() > 4 && mesh_path.compare(mesh_path.size() - 4, 4, ".ply") == 0;
  POSECAST_ASSIGN_OR_RETURN(
      TriangleMesh mesh, LoadTriangleMesh(mesh_path, ply ? MeshUpAxis::kZ : MeshUpAxis::kFromFile));
  POSECAST_ASSIGN_OR_RETURN(std::unique_ptr<DepthRenderer> renderer,
                            CreateRenderer(RendererBackend::kEmbree));
  POSECAST_RETURN_IF_ERROR(renderer->SetBody(mesh));
  const Eigen::Vector3f lo = mesh.vertices.rowwise().minCoeff();
  const Eigen::Vector3f hi = mesh.vertices.rowwise().maxCoeff();
  const Eigen::Vector3d centre = (0.5f * (lo + hi)).cast<double>();
  std::vector<RgbImage> tiles;
  for (double azimuth : {0.0, 90.0}) {
    const Camera cam = OrbitObserver(centre, 3.2, azimuth, 5.0, 360, 480, 40);
    POSECAST_ASSIGN_OR_RETURN(GeometryFrame g, renderer->Render(cam));
    double near = 1e9, far = 0;
    for (float z : g.depth_m)
      if (z > 0) near = std::min<double>(near, z), far = std::max<double>(far, z);
    POSECAST_ASSIGN_OR_RETURN(RgbImage img,
                              DepthPreview(g.width, g.height, g.depth_m, near, far, 1));
    tiles.push_back(std::move(img));
  }
  return WritePngRgb8(png_path, Montage(tiles));
}

Status BodyPose(const PoseArgs& a) {
  POSECAST_RETURN_IF_ERROR(CheckWritableFile(a.out).WithContext("--out"));
  POSECAST_ASSIGN_OR_RETURN(Body body, LoadBody(ResolveInput(a.body)));
  RetargetOptions options;
  options.fps = a.fps;
  POSECAST_ASSIGN_OR_RETURN(RetargetedClip clip, RetargetFile(body, ResolveInput(a.clip), options));
  if (a.frame < 0 || a.frame >= clip.frame_count())
    return InvalidArgumentError("'--frame' must be in [0, " +
                                std::to_string(clip.frame_count() - 1) + "] for this clip at " +
                                std::to_string(clip.fps) + " fps, got " + std::to_string(a.frame));
  LinearBlendSkinner skinner(body.mesh);
  TriangleMesh posed;
  skinner.Skin(clip.poses[a.frame], &posed);
  POSECAST_RETURN_IF_ERROR(ExportMesh(posed, a.out));
  if (!a.preview.empty()) POSECAST_RETURN_IF_ERROR(PreviewMeshFile(a.out, a.preview));
  std::printf("wrote %s: frame %d (t = %.3f s) of %s, %d vertices\n", a.out.c_str(), a.frame,
              clip.times_s[a.frame], a.clip.c_str(), posed.vertex_count());
  return Status::Ok();
}

}  // namespace

void AddBodyCommands(CLI::App& app, CommandRegistry& registry) {
  CLI::App* body = app.add_subcommand("body", "Inspect and pose rigged body meshes");
  body->require_subcommand(1);

  CLI::App* info = body->add_subcommand(
      "info", "Counts, height, rest pose and ground-truth joints of a rigged mesh");
  static std::string info_path;
  info->add_option("FILE", info_path, "Rigged mesh (.glb, .gltf, .fbx, .dae)")->required();
  registry.Bind(info, [] { return BodyInfo(ResolveInput(info_path)); });

  CLI::App* pose = body->add_subcommand("pose", "Write the mesh posed at one frame of a clip");
  static PoseArgs args;
  pose->add_option("--body", args.body,
                   "Rigged mesh; relative paths also resolve in the shipped data")
      ->capture_default_str();
  pose->add_option("--clip", args.clip, "BVH clip")->capture_default_str();
  pose->add_option("--frame", args.frame, "Frame index at the output rate")->capture_default_str();
  pose->add_option("--fps", args.fps, "Output rate in frames/s (0 = the clip's rate)")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 1000.0));
  pose->add_option("--out", args.out, "Output mesh, .glb or .ply")->required();
  pose->add_option(
      "--preview", args.preview,
      "Also write a PNG of the written file read back, seen from the front and the side");
  registry.Bind(pose, [] { return BodyPose(args); });
}

}  // namespace posecast::cli
