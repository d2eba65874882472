// `posecast train [SCENARIO|DATASET] --model FEATURE:MODEL --out FILE`: features of a scenario's
// rendered frames (or of a generated dataset folder) and one trained pose model file.
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <optional>
#include <string>

#include "cli_commands.h"
#include "posecast/core/atomic_file.h"
#include "posecast/datasets/dataset.h"
#include "posecast/estimators/model_file.h"
#include "posecast/estimators/pose_model.h"
#include "posecast/experiments/extraction.h"
#include "posecast/scenarios/scenario.h"
#include "posecast/scenarios/simulation.h"

namespace posecast::cli {
namespace {

struct TrainArgs {
  std::string input;
  std::string model;
  std::string out;
  int k = 3;
  int every = 1;
  int frames = 0;
  int threads = 0;
  double vish_weights = 0.5;
  double threshold = 0.5;
  int nn_components = 256;
  std::optional<uint64_t> seed;
};

Status Run(const TrainArgs& a) {
  // an output that cannot be written fails now, not after the rendering and the extraction
  POSECAST_RETURN_IF_ERROR(CheckWritableFile(a.out).WithContext("--out"));
  POSECAST_ASSIGN_OR_RETURN(ModelSpec spec, ModelSpec::Parse(a.model, a.k));
  spec.vish_alpha = a.vish_weights;
  spec.nn.threshold = a.threshold;
  spec.nn.input_components = a.nn_components;
  spec.nn.threads = a.threads;
  if (a.seed) spec.amm.seed = spec.amm.bagging.seed = spec.nn.seed = *a.seed;  // else 2016
  POSECAST_ASSIGN_OR_RETURN(std::unique_ptr<FeatureExtractor> extractor,
                            MakeFeatureExtractor(spec.feature));
  ExtractionOptions eo;
  eo.selection.every = a.every;
  eo.selection.max_per_sequence = a.frames;
  eo.threads = a.threads;
  const auto start = std::chrono::steady_clock::now();
  TrainingSet set;
  const std::string input = a.input.empty() ? std::string() : ResolveInput(a.input);
  if (!input.empty() && std::filesystem::is_directory(input)) {
    POSECAST_ASSIGN_OR_RETURN(Dataset dataset, Dataset::Open(input));
    POSECAST_ASSIGN_OR_RETURN(set, ExtractDatasetFeatures(dataset, extractor->feature_spec(), eo));
  } else {
    StatusOr<Scenario> scenario = input.empty() ? DefaultScenario() : LoadScenario(input);
    if (!scenario.ok()) return scenario.status();
    SimulationOptions so;
    so.seed = a.seed;
    so.threads = a.threads;
    POSECAST_ASSIGN_OR_RETURN(std::unique_ptr<Simulation> sim, Simulation::Create(*scenario, so));
    eo.progress = [](int64_t done, int64_t total) {
      std::fprintf(stderr, "\rrendered and extracted %lld/%lld frames",
                   static_cast<long long>(done), static_cast<long long>(total));
      if (done == total) std::fprintf(stderr, "\n");
    };
    POSECAST_ASSIGN_OR_RETURN(std::vector<TrainingSet> sets,
                              ExtractScenarioFeatures(*sim, {extractor->feature_spec()}, eo));
    set = std::move(sets[0]);
  }
  if (spec.kind == ModelKind::kKnn && spec.k > static_cast<int>(set.size()))
    return InvalidArgumentError("--k " + std::to_string(spec.k) + " exceeds the " +
                                std::to_string(set.size()) + " training frames");
  POSECAST_ASSIGN_OR_RETURN(PoseModel model, TrainPoseModel(set, spec, extractor->feature_spec()));
  POSECAST_RETURN_IF_ERROR(SaveModel(a.out, model));
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::printf("trained %s on %zu frames (%d values per frame) into %s in %.1f s\n", a.model.c_str(),
              set.size(), set.dimension(), a.out.c_str(), s);
  return Status::Ok();
}

}  // namespace

void AddTrainCommand(CLI::App& app, CommandRegistry& registry) {
  CLI::App* cmd = app.add_subcommand(
      "train",
      "Train a pose model (VISH/VFH/AGEX features; k-NN, SVM, the action-mixture model or its "
      "networks NN-AMM / NND-AMM) on a scenario's frames");
  static TrainArgs args;
  static uint64_t seed = 0;
  cmd->add_option("SCENARIO", args.input,
                  "Scenario YAML, or a folder written by `posecast generate` (default: the "
                  "embedded default scenario)");
  cmd->add_option("--model", args.model,
                  "FEATURE:MODEL, FEATURE in VISH, VFH, AGEX; MODEL in "
                  "knn, svm, amm, amm+kinematic, nn-amm, nnd-amm (e.g. VISH:knn, VISH:amm, "
                  "VISH:nnd-amm)")
      ->required();
  cmd->add_option("--out", args.out, "Model file to write")->required();
  cmd->add_option("--k", args.k, "k of k-NN (default 3)")->check(CLI::Range(1, 100000));
  cmd->add_option("--every", args.every, "Use every N-th frame of each sequence (default 1)")
      ->check(CLI::Range(1, 100000));
  cmd->add_option("--frames", args.frames, "At most N frames per sequence (0 = all)")
      ->check(CLI::Range(0, 10000000));
  cmd->add_option("--threads", args.threads, "Threads (0 = all cores)")->check(CLI::Range(0, 256));
  cmd->add_option("--vish-weights", args.vish_weights,
                  "VISH with k-NN or AMM: the blocks scaled from the training frames so that "
                  "VFH : shape weigh ALPHA : 1 (default 0.5, chosen by `evaluate --experiment "
                  "vish`); 0 = the dissertation's plain concatenation")
      ->check(CLI::Range(0.0, 100.0));
  cmd->add_option("--threshold", args.threshold,
                  "nnd-amm: the clustering-inconsistency threshold of its key poses (default 0.5; "
                  "the dissertation's 0.6 keeps one prototype on posecast's data)")
      ->check(CLI::Range(0.0, 100.0));
  cmd->add_option("--nn-components", args.nn_components,
                  "nn-amm, nnd-amm: principal components of the feature in the input layer "
                  "(default 256; 0 = every column, standardised)")
      ->check(CLI::Range(0, 100000));
  CLI::Option* seed_opt = cmd->add_option(
      "--seed", seed,
      "Seed of the rendering and of the model's draws and initial weights (default: the "
      "scenario's for the rendering, 2016 for the model)");
  registry.Bind(cmd, [seed_opt] {
    if (seed_opt->count()) args.seed = seed;
    return Run(args);
  });
}

}  // namespace posecast::cli
