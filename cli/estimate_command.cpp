// `posecast estimate --model FILE --depth FRAME.png --camera camera.json [--frame N]`: the 15
// joints of one recorded depth frame as JSON, world metres; a frame without a person is the
// error "no person found" with exit code 3.
// `posecast estimate --model FILE --sequence DIR --out PRED.csv`: every frame of a generated
// sequence or dataset, the model loaded once, on every core, into the prediction CSV that
// `posecast score` reads (experiments/predictions.h).
#include <cctype>
#include <cstdio>
#include <filesystem>
#include <string>

#include <nlohmann/json.hpp>
#include "cli_commands.h"

#include "posecast/core/atomic_file.h"
#include "posecast/datasets/dataset.h"
#include "posecast/estimators/model_file.h"
#include "posecast/estimators/pose_model.h"
#include "posecast/experiments/predictions.h"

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
  std::string model, depth, camera, sequence, out;
  int frame = -1;
  int threads = 0;
};

Status RunSequence(const EstimateArgs& a, const PoseModel& model) {
  if (a.out.empty()) return InvalidArgumentError("--sequence needs --out PRED.csv");
  // the output is checked before the work
  const std::filesystem::path out(a.out);
  const std::filesystem::path parent = out.has_parent_path() ? out.parent_path() : ".";
  std::error_code ec;
  if (!std::filesystem::is_directory(parent, ec))
    return NotFoundError("--out " + a.out + ": the folder " + parent.string() + " does not exist");
  POSECAST_ASSIGN_OR_RETURN(Dataset dataset, Dataset::Open(ResolveInput(a.sequence)));
  POSECAST_ASSIGN_OR_RETURN(std::vector<FrameEstimate> estimates,
                            EstimateDataset(model, dataset, a.threads));
  POSECAST_RETURN_IF_ERROR(AtomicFile::WriteAll(a.out, PredictionsCsv(estimates)));
  int no_person = 0, failed = 0;
  std::string first_failure;
  for (const FrameEstimate& e : estimates) {
    if (e.status.ok()) continue;
    if (e.status.code() == StatusCode::kNoPerson) {
      ++no_person;
    } else {
      ++failed;
    }
    if (first_failure.empty())
      first_failure = e.sequence + " frame " + std::to_string(e.frame) + ": " + e.status.message();
  }
  std::printf(
      "estimated %zu frames of %zu sequences into %s: %zu with a pose, %d without a person, "
      "%d failed\n",
      estimates.size(), dataset.sequences().size(), a.out.c_str(),
      estimates.size() - no_person - failed, no_person, failed);
  if (!first_failure.empty())
    std::printf("first frame without a pose: %s\n", first_failure.c_str());
  return Status::Ok();
}

Status Run(const EstimateArgs& a) {
  if (a.sequence.empty() && (a.depth.empty() || a.camera.empty()))
    return InvalidArgumentError(
        "give --depth FRAME.png and --camera camera.json (one frame), or --sequence DIR and --out "
        "PRED.csv (every frame of a generated sequence or dataset)");
  if (!a.sequence.empty() && !a.depth.empty())
    return InvalidArgumentError("--sequence and --depth exclude each other");
  POSECAST_ASSIGN_OR_RETURN(PoseModel model, LoadModel(a.model));
  if (!a.sequence.empty()) return RunSequence(a, model);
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
  cmd->add_option("--depth", args.depth, "16-bit depth PNG in millimetres (depth/NNNNNN.png)");
  cmd->add_option("--camera", args.camera, "The sequence's camera.json");
  cmd->add_option("--sequence", args.sequence,
                  "A generated sequence folder, or a dataset folder of them: estimate every frame");
  cmd->add_option("--out", args.out,
                  "With --sequence: the prediction CSV to write (posecast score reads it)");
  cmd->add_option("--threads", args.threads, "With --sequence: threads (0 = all cores)")
      ->check(CLI::Range(0, 256));
  cmd->add_option("--frame", args.frame,
                  "Frame number in camera.json (default: from the PNG's file name)")
      ->check(CLI::Range(0, 100000000));
  registry.Bind(cmd, [] { return Run(args); });
}

}  // namespace posecast::cli
