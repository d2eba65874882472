// `posecast evaluate [SCENARIO] --out DIR`: the chapter-2 experiment (Tables 2.2 / 2.3,
// Figs. 2.11-2.13) on a scenario's frames; also registers train and estimate.
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <optional>
#include <string>

#include "cli_commands.h"
#include "posecast/core/atomic_file.h"
#include "posecast/experiments/experiment.h"
#include "posecast/experiments/feature_shards.h"
#include "posecast/experiments/results.h"
#include "posecast/scenarios/scenario.h"
#include "posecast/scenarios/simulation.h"

namespace posecast::cli {

void AddTrainCommand(CLI::App& app, CommandRegistry& registry);
void AddEstimateCommand(CLI::App& app, CommandRegistry& registry);

namespace {

struct EvaluateArgs {
  std::string scenario, out, experiment = "chapter2", features, knn_index;
  int every = 1, frames = 0, k = 3, threads = 0, trials = 10;
  double vish_weights = 0.5;
  int amm_subspace = -1;
  double amm_z = 0.1;
  std::string actions = "label";
  double threshold = 0.5;
  int nn_components = 256;
  std::vector<double> real_occlusion = {0.3};
  std::vector<double> occlusion_levels = ExperimentOptions{}.occlusion_levels;
  std::string occlusion_parts = "legs,upper_body,left_arm,right_arm";
  double occlusion_part_level = 0.3;
  std::string occlusion_models = "knn,svm,amm,nn-amm,nnd-amm";
  bool no_reconstruction = false;
  bool no_sweep = false;
  bool no_svm = false, no_cv = false;
  std::optional<uint64_t> seed;
  std::string shard;  // "I/N": only extract shard I's features (feature_shards.h)
};

// "a,b,c" -> {"a", "b", "c"}; "none" or "" -> {}
std::vector<std::string> SplitList(const std::string& text) {
  std::vector<std::string> out;
  if (text.empty() || text == "none") return out;
  size_t start = 0;
  while (start <= text.size()) {
    size_t end = text.find(',', start);
    if (end == std::string::npos) end = text.size();
    out.push_back(text.substr(start, end - start));
    start = end + 1;
  }
  return out;
}

Status Run(const EvaluateArgs& a) {
  // a wrong name or feature list fails before the scenario is loaded
  POSECAST_RETURN_IF_ERROR(FindExperiment(a.experiment).status());
  POSECAST_RETURN_IF_ERROR(CheckWritableFolder(a.out).WithContext("--out"));
  ExperimentOptions o;
  if (!a.features.empty()) POSECAST_RETURN_IF_ERROR(ParseFeatureList(a.features, &o));
  if (!a.knn_index.empty()) POSECAST_RETURN_IF_ERROR(ParseKnnIndexList(a.knn_index, &o));
  StatusOr<Scenario> scenario =
      a.scenario.empty() ? DefaultScenario() : LoadScenario(ResolveInput(a.scenario));
  if (!scenario.ok()) return scenario.status();
  SimulationOptions so;
  so.seed = a.seed;
  so.threads = a.threads;
  POSECAST_ASSIGN_OR_RETURN(std::unique_ptr<Simulation> sim, Simulation::Create(*scenario, so));
  o.experiment = a.experiment;
  o.out_dir = a.out;
  o.selection.every = a.every;
  o.selection.max_per_sequence = a.frames;
  o.k = a.k;
  o.svm = !a.no_svm;
  o.cross_validation = !a.no_cv;
  o.threads = a.threads;
  o.trials = a.trials;
  o.vish_alpha = a.vish_weights;
  o.amm_features_per_split = a.amm_subspace;
  o.amm_z = a.amm_z;
  o.chapter3_actions = a.actions;
  o.chapter4_threshold = a.threshold;
  o.nn_components = a.nn_components;
  o.chapter4_sweep = !a.no_sweep;
  // 0 stands for none
  o.chapter4_real_fractions.clear();
  for (double f : a.real_occlusion)
    if (f > 0) o.chapter4_real_fractions.push_back(f);
  o.occlusion_levels = a.occlusion_levels;
  o.occlusion_parts = SplitList(a.occlusion_parts);
  o.occlusion_part_level = a.occlusion_part_level;
  o.occlusion_models = SplitList(a.occlusion_models);
  o.occlusion_reconstruction = !a.no_reconstruction;
  const auto start = std::chrono::steady_clock::now();
  auto elapsed = [&] {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  };
  const bool tty = ::isatty(STDERR_FILENO);
  o.progress = [&](int64_t done, int64_t total) {
    if (tty || done == total || done % 256 < 32)
      std::fprintf(stderr, "%srendered and extracted %lld/%lld frames (%.0f s)%s", tty ? "\r" : "",
                   static_cast<long long>(done), static_cast<long long>(total), elapsed(),
                   tty && done != total ? "" : "\n");
  };
  o.log = [&](const std::string& line) {
    std::fprintf(stderr, "[%6.1f s] %s\n", elapsed(), line.c_str());
  };
  if (!a.shard.empty()) {
    POSECAST_ASSIGN_OR_RETURN(const Shard shard, ParseShard(a.shard));
    POSECAST_ASSIGN_OR_RETURN(FeatureShardReport r, ExtractExperimentShard(*sim, o, shard));
    std::printf(
        "shard %d/%d of experiment '%s': %lld of %lld frames in %d extractions (%lld rendered) "
        "into %s/cache, %.1f s; merge the parts with posecast merge, then run posecast evaluate "
        "on the merged folder\n",
        shard.index, shard.count, o.experiment.c_str(), static_cast<long long>(r.frames),
        static_cast<long long>(r.frames_total), r.jobs, static_cast<long long>(r.frames_rendered),
        a.out.c_str(), elapsed());
    return Status::Ok();
  }
  POSECAST_ASSIGN_OR_RETURN(ExperimentResult r, RunExperiment(*sim, o));
  std::printf("%d frames of scenario '%s' (%s)\n\n", r.frames, scenario->name.c_str(),
              o.selection.ToString().c_str());
  if (!r.text.empty()) {
    std::printf("%s\n", r.text.c_str());
  } else {
    for (const ProtocolResult& p : r.protocols)
      std::printf("%s", FormatProtocolTables(p, o.k).c_str());
  }
  std::printf("wrote:\n");
  for (const std::string& f : r.files) std::printf("  %s\n", f.c_str());
  std::printf("total %.1f s\n", elapsed());
  return Status::Ok();
}

}  // namespace

void AddExperimentCommands(CLI::App& app, CommandRegistry& registry) {
  AddTrainCommand(app, registry);
  AddEstimateCommand(app, registry);
  CLI::App* cmd = app.add_subcommand(
      "evaluate",
      "Run an experiment (default chapter2: VISH / VFH / AGEX x k-NN / SVM under four "
      "protocols)");
  static EvaluateArgs args;
  static uint64_t seed = 0;
  cmd->add_option("SCENARIO", args.scenario,
                  "Scenario YAML (default: the embedded default scenario; the benchmark is "
                  "scenarios/examples/benchmark.yaml)");
  cmd->add_option("--out", args.out, "Output folder (results.json, PNG figures, cache/)")
      ->required();
  std::string names;
  for (const ExperimentInfo& e : Experiments())
    names += std::string(names.empty() ? "" : "; ") + e.name + ": " + e.description;
  cmd->add_option("--features", args.features,
                  "Comma-separated features, each SPEC or LABEL=SPEC (default VISH,VFH,AGEX; e.g. "
                  "VISH,VISH-kdtree=VISH:outlier_search=kdtree;frame_normals=0)");
  cmd->add_option("--knn-index", args.knn_index,
                  "Comma-separated k-NN search indexes run beside the exact search at --k, each "
                  "key=value;... (index=flat|fp16|hnsw|ivf|ivfpq; pca, m, ef_construction, "
                  "ef_search, nlist, nprobe, pq_m, refine, seed), e.g. "
                  "index=hnsw,index=ivf;nprobe=8;pca=256");
  cmd->add_option("--experiment", args.experiment,
                  "Experiment to run (default chapter2). " + names);
  cmd->add_option("--every", args.every, "Use every N-th frame of each sequence (default 1)")
      ->check(CLI::Range(1, 100000));
  cmd->add_option("--frames", args.frames, "At most N frames per sequence (0 = all)")
      ->check(CLI::Range(0, 10000000));
  cmd->add_option("--k", args.k, "k of the k-NN tables (default 3)")->check(CLI::Range(1, 1000));
  cmd->add_option("--vish-weights", args.vish_weights,
                  "chapter3: the weighted VISH, VFH : shape blocks ALPHA : 1 (default 0.5); 0 = "
                  "the dissertation's plain concatenation")
      ->check(CLI::Range(0.0, 100.0));
  cmd->add_option("--actions", args.actions,
                  "chapter3: label (the clips' action labels, default) or clip (every clip its "
                  "own action, as the dissertation's sequences)")
      ->check(CLI::IsMember({"label", "clip"}));
  cmd->add_option("--amm-z", args.amm_z,
                  "chapter3: Eq. (3.10)'s z, added to every feature distance (default 0.1, the "
                  "dissertation's)")
      ->check(CLI::Range(1e-9, 1e9));
  cmd->add_option("--amm-subspace", args.amm_subspace,
                  "chapter3: dimensions each CART split of the AMM's classifier searches, drawn "
                  "at random (default -1 = sqrt of the feature's; 0 = all, the dissertation's "
                  "bagging)")
      ->check(CLI::Range(-1, 1000000));
  cmd->add_option("--trials", args.trials,
                  "chapter3/4: trials of 5-fold CV under the dissertation's protocol (default 10)")
      ->check(CLI::Range(1, 1000));
  cmd->add_option("--threshold", args.threshold,
                  "chapter4: NND-AMM's clustering-inconsistency threshold (default 0.5; the "
                  "dissertation's 0.6 keeps one prototype on posecast's data)")
      ->check(CLI::Range(0.0, 100.0));
  cmd->add_option("--nn-components", args.nn_components,
                  "chapter4: principal components of VISH in the networks' input layer "
                  "(default 256; 0 = every column, standardised)")
      ->check(CLI::Range(0, 100000));
  cmd->add_option("--real-occlusion", args.real_occlusion,
                  "chapter4: target fractions of the body hidden by random box occluders for "
                  "Table 4.4's real occlusion (default 0.3; 0 = none)")
      ->delimiter(',')
      ->check(CLI::Range(0.0, 0.95));
  cmd->add_option("--occlusion-levels", args.occlusion_levels,
                  "occlusion: target occluded fractions of the whole-body test sets (default "
                  "0,0.1,0.2,0.3,0.4,0.5,0.6)")
      ->delimiter(',')
      ->check(CLI::Range(0.0, 0.95));
  cmd->add_option("--occlusion-parts", args.occlusion_parts,
                  "occlusion: part groups (legs, left_leg, right_leg, lower_body, arms, left_arm, "
                  "right_arm, upper_body, head, torso) or Fig. 3.10 parts hidden in one test set "
                  "each (default legs,upper_body,left_arm,right_arm; none = no part test sets)");
  cmd->add_option("--occlusion-part-level", args.occlusion_part_level,
                  "occlusion: the part test sets' target occluded fraction (default 0.3)")
      ->check(CLI::Range(0.01, 0.95));
  cmd->add_option("--occlusion-models", args.occlusion_models,
                  "occlusion: models of knn, svm, amm, nn-amm, nnd-amm (default all; svm also "
                  "needs no --no-svm)");
  cmd->add_flag("--no-reconstruction", args.no_reconstruction,
                "occlusion: skip the clean-trained models on reconstructed VISH (Eq. 4.3-4.4)");
  cmd->add_flag("--no-sweep", args.no_sweep,
                "chapter4: skip NND-AMM at every threshold 0 .. 1.1 (Fig. 4.20-4.23)");
  cmd->add_option("--shard", args.shard,
                  "Only extract shard I of N (from 0) of the experiment's features into --out, "
                  "for posecast merge");
  cmd->add_option("--threads", args.threads, "Threads (0 = all cores)")->check(CLI::Range(0, 256));
  cmd->add_flag("--no-svm", args.no_svm, "Skip the SVM models");
  cmd->add_flag("--no-cv", args.no_cv, "Skip 5-fold cross-validation");
  CLI::Option* seed_opt = cmd->add_option("--seed", seed, "Seed (default: the scenario's)");
  registry.Bind(cmd, [seed_opt] {
    if (seed_opt->count()) args.seed = seed;
    return Run(args);
  });
}

}  // namespace posecast::cli
