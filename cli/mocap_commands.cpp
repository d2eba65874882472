// `posecast mocap info|joints`: inspect motion capture and export ground-truth joints.
#include <cstdio>
#include <filesystem>
#include <string>

#include "cli_commands.h"
#include "posecast/bodies/actions.h"
#include "posecast/bodies/body.h"
#include "posecast/bodies/bvh.h"
#include "posecast/bodies/joint_map.h"
#include "posecast/bodies/retarget.h"
#include "posecast/core/atomic_file.h"
#include "posecast/core/data_paths.h"

namespace posecast::cli {
namespace {

Status MocapInfo(const std::string& path) {
  POSECAST_ASSIGN_OR_RETURN(BvhClip clip, LoadBvh(path));
  POSECAST_ASSIGN_OR_RETURN(std::vector<JointMap> maps, LoadJointMaps());
  std::vector<std::string> names;
  for (const BvhJoint& j : clip.joints) names.push_back(j.name);
  auto map = DetectJointMap(names, maps);
  std::printf("clip:       %s\n", path.c_str());
  std::printf("naming:     %s\n", map.ok() ? map->name.c_str() : "(unknown: no joint map matches)");
  std::printf("joints:     %d (root %s)\n", static_cast<int>(clip.joints.size()),
              clip.joints.empty() ? "-" : clip.joints[0].name.c_str());
  std::printf("channels:   %d\n", clip.channel_count);
  std::printf("frames:     %d%s\n", clip.frame_count(),
              clip.has_reference_frame ? " (frame 0 is an added reference pose, skipped)" : "");
  std::printf("rate_hz:    %.3f\n", clip.rate_hz());
  std::printf("duration_s: %.3f\n", clip.duration_s());
  if (!map.ok()) {
    // what the user needs to write the map: the joint names, and a draft from them
    std::printf(
        "no joint map matches; a draft from the joint names (check it, then save it as a "
        ".yaml file in %s):\n%s",
        JointMapFolderHint().c_str(),
        DraftJointMap(names, true, std::filesystem::path(path).stem().string()).c_str());
  }
  for (const std::string& w : clip.warnings) std::printf("warning:    %s\n", w.c_str());
  auto manifest = LoadActionManifest();
  if (manifest.ok()) {
    auto label = manifest->LabelFor(path);
    std::printf("action:     %s\n", label.ok() ? label->c_str() : "(not in the action manifest)");
  }
  return Status::Ok();
}

struct JointsArgs {
  std::string body = "bodies/quaternius-human-male.glb";
  std::string clip = "mocap/cmu-3dsmax/131_01.bvh";
  double fps = 25;
  std::string out;
};

Status MocapJoints(const JointsArgs& a) {
  POSECAST_RETURN_IF_ERROR(CheckWritableFile(a.out).WithContext("--out"));
  POSECAST_ASSIGN_OR_RETURN(Body body, LoadBody(ResolveInput(a.body)));
  RetargetOptions options;
  options.fps = a.fps;
  POSECAST_ASSIGN_OR_RETURN(RetargetedClip clip, RetargetFile(body, ResolveInput(a.clip), options));
  std::string csv = "frame,time_s,joint,x,y,z\n";
  char line[160];
  for (int f = 0; f < clip.frame_count(); ++f)
    for (int j = 0; j < kJointCount; ++j) {
      const Eigen::Vector3d& p = clip.joints[f][j];
      std::snprintf(line, sizeof line, "%d,%.6f,%s,%.6f,%.6f,%.6f\n", f, clip.times_s[f],
                    std::string(kJointNames[j]).c_str(), p.x(), p.y(), p.z());
      csv += line;
    }
  POSECAST_RETURN_IF_ERROR(AtomicFile::WriteAll(a.out, csv));
  std::fprintf(stderr, "wrote %s: %d frames x %d joints at %.3f fps (%s naming)\n", a.out.c_str(),
               clip.frame_count(), kJointCount, clip.fps, clip.naming.c_str());
  return Status::Ok();
}

}  // namespace

void AddMocapCommands(CLI::App& app, CommandRegistry& registry) {
  CLI::App* mocap = app.add_subcommand("mocap", "Inspect motion capture and export joints");
  mocap->require_subcommand(1);

  CLI::App* info =
      mocap->add_subcommand("info", "Naming, joints, frames, rate and duration of a BVH clip");
  static std::string info_path;
  info->add_option("FILE", info_path, "BVH clip")->required();
  registry.Bind(info, [] { return MocapInfo(ResolveInput(info_path)); });

  CLI::App* joints = mocap->add_subcommand(
      "joints",
      "Retarget a clip onto a body and write its 15 ground-truth joints per frame as CSV");
  static JointsArgs args;
  joints
      ->add_option("--body", args.body,
                   "Rigged mesh; relative paths also resolve in the shipped data")
      ->capture_default_str();
  joints->add_option("--clip", args.clip, "BVH clip")->capture_default_str();
  joints->add_option("--fps", args.fps, "Output rate in frames/s (0 = the clip's rate)")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 1000.0));
  joints->add_option("--out", args.out, "Output CSV: frame,time_s,joint,x,y,z (world metres)")
      ->required();
  registry.Bind(joints, [] { return MocapJoints(args); });
}

}  // namespace posecast::cli
