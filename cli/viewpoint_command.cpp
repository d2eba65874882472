// `posecast viewpoint train SCENARIO --model FILE --out VIEWMODEL` and
// `posecast viewpoint evaluate SCENARIO --viewmodel FILE --out DIR`: best-viewpoint selection
// for a moving depth sensor (viewpoint/, experiments/viewpoint_eval.h).
#include <chrono>
#include <cstdio>
#include <optional>
#include <sstream>
#include <string>

#include "cli_commands.h"
#include "posecast/core/atomic_file.h"
#include "posecast/estimators/model_file.h"
#include "posecast/experiments/viewpoint_eval.h"
#include "posecast/scenarios/scenario.h"
#include "posecast/scenarios/simulation.h"
#include "posecast/viewpoint/view_model.h"
#include "posecast/viewpoint/viewpoint_loop.h"

namespace posecast::cli {
namespace {

struct ViewpointArgs {
  std::string scenario, model, viewmodel, out;
  std::string grid = "24x3,3.75x1,1.6";
  double horizon = 0.5;
  int every = 5, frames = 0, threads = 0;
  std::optional<uint64_t> seed;
  // evaluate
  std::string policies, predictor = "motion-matching";
  double speed = 1.5, turn = 120, min_distance = 1.5, min_height = 0.3, max_height = 2.0;
  double start_distance = 3.0, start_height = 1.0, orbit = 20, travel_cost = 0.02;
  int truth_every = 5, min_body_pixels = 200;
  bool no_obstacles = false, no_tune = false;
};

StatusOr<std::unique_ptr<Simulation>> Open(const ViewpointArgs& a) {
  POSECAST_ASSIGN_OR_RETURN(Scenario scenario, a.scenario.empty()
                                                   ? DefaultScenario()
                                                   : LoadScenario(ResolveInput(a.scenario)));
  SimulationOptions so;
  so.seed = a.seed;
  so.threads = a.threads;
  return Simulation::Create(scenario, so);
}

Status Train(const ViewpointArgs& a) {
  POSECAST_RETURN_IF_ERROR(CheckWritableFile(a.out).WithContext("--out"));
  POSECAST_ASSIGN_OR_RETURN(PoseModel model, LoadModel(a.model));
  ViewTrainOptions o;
  POSECAST_ASSIGN_OR_RETURN(o.grid, ViewpointGrid::Parse(a.grid));
  o.horizon_s = a.horizon;
  o.every = a.every;
  o.max_frames = a.frames;
  o.threads = a.threads;
  o.tune = !a.no_tune;
  POSECAST_ASSIGN_OR_RETURN(std::unique_ptr<Simulation> sim, Open(a));
  POSECAST_ASSIGN_OR_RETURN(std::unique_ptr<ViewpointScorer> scorer,
                            ViewpointScorer::Create(*sim, model, a.threads));
  o.progress = [&](int64_t done, int64_t total) {
    std::fprintf(stderr, "\rrendered %lld/%lld training poses from %d candidates",
                 static_cast<long long>(done), static_cast<long long>(total), o.grid.size());
    if (done == total) std::fprintf(stderr, "\n");
  };
  const auto start = std::chrono::steady_clock::now();
  MappingValidation v;
  POSECAST_ASSIGN_OR_RETURN(ViewModel vm, TrainViewModel(*scorer, model, o, &v));
  POSECAST_RETURN_IF_ERROR(SaveViewModel(a.out, vm));
  std::printf(
      "leave-one-sequence-out on the training poses: front %.4f m, best fixed candidate "
      "%.4f m, the mapping %.4f m (k %d, shrinkage %.2f), each pose's own best %.4f m\n",
      v.front_m, v.best_fixed_m, v.mapping_m, v.k, v.shrinkage, v.oracle_m);
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::printf(
      "trained a viewpoint model on %d poses x %d candidates (%s, estimator %s) into %s "
      "in %.1f s\n",
      vm.rows(), vm.grid.size(), vm.grid.ToString().c_str(), vm.estimator.c_str(), a.out.c_str(),
      s);
  return Status::Ok();
}

Status Evaluate(const ViewpointArgs& a) {
  POSECAST_RETURN_IF_ERROR(CheckWritableFolder(a.out).WithContext("--out"));
  POSECAST_ASSIGN_OR_RETURN(ViewModel vm, LoadViewModel(a.viewmodel));
  ViewpointEvalOptions o;
  o.out_dir = a.out;
  o.threads = a.threads;
  o.truth_every = a.truth_every;
  o.min_body_pixels = a.min_body_pixels;
  o.loop.limits.max_speed_mps = a.speed;
  o.loop.limits.max_turn_dps = a.turn;
  o.loop.limits.min_distance_m = a.min_distance;
  o.loop.limits.min_height_m = a.min_height;
  o.loop.limits.max_height_m = a.max_height;
  o.loop.start = {0, a.start_distance, a.start_height};
  o.loop.orbit_dps = a.orbit;
  o.loop.travel_cost = a.travel_cost;
  o.loop.use_obstacles = !a.no_obstacles;
  if (a.seed) o.loop.seed = *a.seed;
  POSECAST_ASSIGN_OR_RETURN(o.loop.predictor, ParsePredictor(a.predictor));
  if (!a.policies.empty()) {
    o.policies.clear();
    std::stringstream s(a.policies);
    std::string name;
    while (std::getline(s, name, ',')) {
      POSECAST_ASSIGN_OR_RETURN(ViewpointPolicy p, ParsePolicy(name));
      o.policies.push_back(p);
    }
  }
  o.log = [](const std::string& line) { std::fprintf(stderr, "%s\n", line.c_str()); };
  POSECAST_ASSIGN_OR_RETURN(std::unique_ptr<Simulation> sim, Open(a));
  POSECAST_ASSIGN_OR_RETURN(ViewpointEvalResult r, EvaluateViewpoints(*sim, vm, o));
  std::printf("%s\nthe loop ran at %.1f frames/s\n", r.table.c_str(), r.loop_frames_per_s);
  for (const std::string& f : r.files) std::printf("wrote %s\n", f.c_str());
  return Status::Ok();
}

}  // namespace

void AddViewpointCommands(CLI::App& app, CommandRegistry& registry) {
  CLI::App* vp = app.add_subcommand(
      "viewpoint", "Best-viewpoint selection for a moving depth sensor (train, evaluate)");
  vp->require_subcommand(1);
  static ViewpointArgs args;
  static uint64_t seed = 0;

  CLI::App* train = vp->add_subcommand(
      "train",
      "Render every training pose from every candidate viewpoint, score a pose model "
      "there, and write the viewpoint model");
  train->add_option("SCENARIO", args.scenario,
                    "Scenario YAML whose clips are the training poses (default: the embedded "
                    "default scenario); use clips the pose model was not trained on");
  train->add_option("--model", args.model, "Pose model file (posecast train)")->required();
  train->add_option("--out", args.out, "Viewpoint model file to write")->required();
  train->add_option("--grid", args.grid,
                    "Candidates AZIMUTHSxDISTANCESxHEIGHTS (default 24x3,3.75x1,1.6: 24 "
                    "azimuths, 3 and 3.75 m, 1 and 1.6 m high)");
  train->add_option("--horizon", args.horizon, "Prediction horizon in seconds (default 0.5)")
      ->check(CLI::Range(0.001, 60.0));
  train->add_option("--every", args.every, "Every N-th frame is a training pose (default 5)")
      ->check(CLI::Range(1, 100000));
  train->add_option("--frames", args.frames, "At most N training poses per sequence (0 = all)")
      ->check(CLI::Range(0, 10000000));
  train->add_option("--threads", args.threads, "Threads (0 = all cores)")
      ->check(CLI::Range(0, 256));
  train->add_flag("--no-tune", args.no_tune,
                  "Keep the mappings' defaults (k 5 and 15, no shrinkage) instead of choosing them "
                  "by leaving one sequence out (which needs two sequences)");
  CLI::Option* train_seed = train->add_option("--seed", seed, "Rendering seed");

  CLI::App* eval = vp->add_subcommand(
      "evaluate",
      "Run every policy of the moving-sensor loop on a scenario's sequences (clips "
      "never trained on): tables, results.json and figures");
  eval->add_option("SCENARIO", args.scenario, "Scenario YAML of the test sequences");
  eval->add_option("--viewmodel", args.viewmodel, "Viewpoint model (posecast viewpoint train)")
      ->required();
  eval->add_option("--out", args.out, "Output folder")->required();
  eval->add_option("--policies", args.policies,
                   "Comma-separated subset of fixed-front, fixed-random, orbit, random-walk, "
                   "discrete-best, continuous-best, oracle (default: all)");
  eval->add_option("--predictor", args.predictor,
                   "none, constant-velocity or motion-matching (default)");
  eval->add_option("--max-speed", args.speed, "Robot's max speed, m/s (default 1.5)")
      ->check(CLI::Range(0.001, 1000.0));
  eval->add_option("--max-turn", args.turn, "Sensor's max turn rate, deg/s (default 120)")
      ->check(CLI::Range(0.001, 100000.0));
  eval->add_option("--min-distance", args.min_distance,
                   "Closest horizontal distance to the person, m (default 1.5)")
      ->check(CLI::Range(0.0, 100.0));
  eval->add_option("--min-height", args.min_height, "Lowest sensor height, m (default 0.3)")
      ->check(CLI::Range(0.0, 100.0));
  eval->add_option("--max-height", args.max_height, "Highest sensor height, m (default 2)")
      ->check(CLI::Range(0.0, 100.0));
  eval->add_option("--start-distance", args.start_distance,
                   "The start (and fixed policies') distance, m (default 3)")
      ->check(CLI::Range(0.1, 100.0));
  eval->add_option("--start-height", args.start_height,
                   "The start (and fixed policies') height, m (default 1)")
      ->check(CLI::Range(0.0, 100.0));
  eval->add_option("--orbit", args.orbit, "Orbit's angular speed, deg/s (default 20)")
      ->check(CLI::Range(-3600.0, 3600.0));
  eval->add_option("--travel-cost", args.travel_cost,
                   "Best-viewpoint policies: metres of error a viewpoint must gain per metre "
                   "of travel to it (default 0.02)")
      ->check(CLI::Range(0.0, 100.0));
  eval->add_option("--truth-every", args.truth_every,
                   "Frames between the oracle's decisions and truth tables (default 5)")
      ->check(CLI::Range(1, 100000));
  eval->add_option("--min-body-pixels", args.min_body_pixels,
                   "A view with fewer body pixels is a failure (default 200)")
      ->check(CLI::Range(1, 10000000));
  eval->add_flag("--no-obstacles", args.no_obstacles, "Occluders are not obstacles to the robot");
  eval->add_option("--threads", args.threads, "Threads (0 = all cores)")->check(CLI::Range(0, 256));
  CLI::Option* eval_seed = eval->add_option("--seed", seed, "Seed of rendering and policies");

  registry.Bind(train, [train_seed] {
    if (train_seed->count()) args.seed = seed;
    return Train(args);
  });
  registry.Bind(eval, [eval_seed] {
    if (eval_seed->count()) args.seed = seed;
    return Evaluate(args);
  });
}

}  // namespace posecast::cli
