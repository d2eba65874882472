// `posecast estimate --model FILE --depth FRAME.png --camera camera.json [--frame N]`: the 15
// joints of one recorded depth frame as JSON, world metres.
#include <cctype>
#include <cstdio>
#include <filesystem>
#include <string>

#include <nlohmann/json.hpp>
#include "cli_commands.h"

#include "posecast/datasets/dataset.h"
#include "posecast/estimators/model_file.h"
#include "posecast/estimators/pose_model.h"

namespace posecast::cli {
namespace {

// {"frame": ..., "joints": [{"name": "head", "world_m": [x, y, z]}, ...]} in ITOP order
// the joints and, for an AMM, the action probabilities g_a
std::string PoseJson(const Pose15& world, const std::vector<std::string>& actions,
                     const Eigen::VectorXd& votes) {
  using json = nlohmann::json;
  json joints = json::array();
  for (int j = 0; j < kJointCount; ++j)
    joints.push_back({{"name", std::string(kJointNames[j])},
                      {"world_m", {world[j].x(), world[j].y(), world[j].z()}}});
  json out{{"frame", "world, Z up, metres"}, {"joints", joints}};
  if (!actions.empty() && votes.size() == static_cast<Eigen::Index>(actions.size())) {
    json a = json::array();
    for (size_t i = 0; i < actions.size(); ++i)
      a.push_back({{"action", actions[i]}, {"probability", votes(static_cast<Eigen::Index>(i))}});
    out["actions"] = a;
  }
  return out.dump(2);
}

struct EstimateArgs {
  std::string model, depth, camera;
  int frame = -1;
};

Status Run(const EstimateArgs& a) {
  POSECAST_ASSIGN_OR_RETURN(PoseModel model, LoadModel(a.model));
  POSECAST_ASSIGN_OR_RETURN(std::unique_ptr<FeatureExtractor> extractor,
                            ModelFeatureExtractor(model));
  int frame = a.frame;
  if (frame < 0) {
    // depth/NNNNNN.png names its frame
    const std::string stem = std::filesystem::path(a.depth).stem().string();
    if (stem.empty() || stem.find_first_not_of("0123456789") != std::string::npos)
      return InvalidArgumentError("--depth '" + a.depth +
                                  "': the file name is not a frame number; give --frame N");
    frame = std::stoi(stem);
  }
  POSECAST_ASSIGN_OR_RETURN(Camera camera, LoadSequenceCamera(a.camera, frame));
  POSECAST_ASSIGN_OR_RETURN(DepthImage input, LoadDepthImage(a.depth, camera));
  Eigen::VectorXd votes;
  StatusOr<Pose15> pose = EstimateWorldPose(model, *extractor, input, &votes);
  if (!pose.ok()) return pose.status().WithContext(a.depth);
  std::printf("%s\n", PoseJson(*pose, model.actions(), votes).c_str());
  return Status::Ok();
}

}  // namespace

void AddEstimateCommand(CLI::App& app, CommandRegistry& registry) {
  CLI::App* cmd = app.add_subcommand(
      "estimate",
      "Estimate the 15 joints of a 16-bit depth PNG with a trained model (JSON; an AMM model "
      "adds the action probabilities)");
  static EstimateArgs args;
  cmd->add_option("--model", args.model, "Model file written by `posecast train`")->required();
  cmd->add_option("--depth", args.depth, "16-bit depth PNG in millimetres (depth/NNNNNN.png)")
      ->required();
  cmd->add_option("--camera", args.camera, "The sequence's camera.json")->required();
  cmd->add_option("--frame", args.frame,
                  "Frame number in camera.json (default: from the PNG's file name)")
      ->check(CLI::Range(0, 100000000));
  registry.Bind(cmd, [] { return Run(args); });
}

}  // namespace posecast::cli
