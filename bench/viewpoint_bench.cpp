// The moving-sensor loop's rate (render, estimate with k-NN on VISH, predict, select, move: one
// frame of `posecast viewpoint evaluate`) against rendering and estimating the same frames from
// the same sensor poses, replayed (the work every policy pays; the loop adds the prediction,
// the selection and the robot's step), in one run. Batches alternate between the two; figures
// are medians.
//
//   posecast_bench_viewpoint [VIEWMODEL|-] [batches] [threads]
//
// Each batch runs the continuous-best policy over the walk's 71 frames at 25 fps.
//
// VIEWMODEL: a file from `posecast viewpoint train` (its embedded pose model estimates); "-"
// or none trains a small one in process: 1-NN VISH on a walk (71 frames) seen from four sides,
// every second frame, and a 24 x 2 x 2 viewpoint model on 8 poses (frames 0 and 50 of each).
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "posecast/estimators/pose_model.h"
#include "posecast/experiments/extraction.h"
#include "posecast/scenarios/scenario.h"
#include "posecast/scenarios/simulation.h"
#include "posecast/viewpoint/view_model.h"
#include "posecast/viewpoint/viewpoint_loop.h"

#include "bench_json.h"

using namespace posecast;

namespace {

constexpr const char* kYaml = R"(schema_version: 1
name: viewpoint-bench
seed: 5
frames: 150
bodies:
  - {name: male, file: bodies/quaternius-human-male.glb}
clips:
  - {file: mocap/cmu-iclone/002_01.bvh, action: walk}
sensors:
  - {name: s, preset: sr4000, follow: true, pose: {position: [0.0, -3.0, 1.0], look_at: [0.0, 0.0, 0.95]}}
  - {name: e, preset: sr4000, follow: true, pose: {position: [3.0, 0.0, 1.0], look_at: [0.0, 0.0, 0.95]}}
  - {name: n, preset: sr4000, follow: true, pose: {position: [0.0, 3.0, 1.0], look_at: [0.0, 0.0, 0.95]}}
  - {name: w, preset: sr4000, follow: true, pose: {position: [-3.0, 0.0, 1.0], look_at: [0.0, 0.0, 0.95]}}
noise:
  enabled: true
  motion_blur: true
)";

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0 : v[v.size() / 2];
}

int Fail(const Status& s) {
  std::fprintf(stderr, "posecast_bench_viewpoint: %s\n", s.ToString().c_str());
  return 1;
}

}  // namespace

int main(int argc, char** argv) {
  const std::string file = argc > 1 ? argv[1] : "-";
  const int batches = argc > 2 ? std::max(1, std::atoi(argv[2])) : 5;
  const int threads = argc > 3 ? std::max(0, std::atoi(argv[3])) : 0;
  auto scenario = ParseScenario(kYaml, "viewpoint-bench.yaml");
  if (!scenario.ok()) return Fail(scenario.status());
  SimulationOptions so;
  so.threads = threads;
  auto sim = Simulation::Create(*scenario, so);
  if (!sim.ok()) return Fail(sim.status());

  ViewModel vm;
  if (file != "-") {
    auto loaded = LoadViewModel(file);
    if (!loaded.ok()) return Fail(loaded.status());
    vm = std::move(loaded).value();
  } else {
    auto spec = ModelSpec::Parse("VISH:knn", 1);
    ExtractionOptions eo;
    eo.selection.every = 2;
    eo.threads = threads;
    auto sets = ExtractScenarioFeatures(**sim, {spec->feature}, eo);
    if (!sets.ok()) return Fail(sets.status());
    auto model = TrainPoseModel((*sets)[0], *spec, spec->feature);
    if (!model.ok()) return Fail(model.status());
    auto scorer = ViewpointScorer::Create(**sim, *model, threads);
    if (!scorer.ok()) return Fail(scorer.status());
    ViewTrainOptions o;
    o.every = 50;
    o.threads = threads;
    auto trained = TrainViewModel(**scorer, *model, o);
    if (!trained.ok()) return Fail(trained.status());
    vm = std::move(trained).value();
  }
  auto pose_model = vm.LoadPoseModel();
  if (!pose_model.ok()) return Fail(pose_model.status());
  auto scorer = ViewpointScorer::Create(**sim, *pose_model, threads);
  if (!scorer.ok()) return Fail(scorer.status());
  (*scorer)->set_anchor(vm.anchor_offset);
  std::printf(
      "pose model %s (%d-dimensional), viewpoint model %s on %d poses; %d batches, "
      "threads %d\n",
      vm.estimator.c_str(), pose_model->dimension(), vm.grid.ToString().c_str(), vm.rows(), batches,
      threads);

  // the walk, seen by the first sensor's sequence
  LoopOptions lo;
  std::vector<double> loop_fps, replay_fps, ratio;
  const int sequence = 0;
  const SequenceSpec& q = (*sim)->sequences()[sequence];
  const int n = q.frame_count;
  double checksum = 0;
  for (int b = 0; b < batches; ++b) {
    auto t0 = std::chrono::steady_clock::now();
    auto loop = RunViewpointLoop(**scorer, vm, sequence, ViewpointPolicy::kContinuousBest, lo);
    if (!loop.ok()) return Fail(loop.status());
    const double loop_s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    for (int f = 0; f < n; ++f) checksum += (*loop)[f].error_m;
    t0 = std::chrono::steady_clock::now();
    for (int f = 0; f < n; ++f) {
      auto v = (*scorer)->View(sequence, f / q.fps, (*loop)[f].sensor_pose, f);
      if (!v.ok()) return Fail(v.status());
      checksum += v->error_m;
    }
    const double replay_s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    loop_fps.push_back(n / loop_s);
    replay_fps.push_back(n / replay_s);
    ratio.push_back(loop_s / replay_s);
    std::printf("batch %d: loop %.1f frames/s, replayed %.1f frames/s, time ratio %.3f\n", b,
                loop_fps.back(), replay_fps.back(), ratio.back());
  }
  std::printf(
      "median: the loop %.1f frames/s (the SR4000 runs at 25), render + estimate of the "
      "same views replayed %.1f frames/s, loop / replay time %.3f (checksum %.6f)\n",
      Median(loop_fps), Median(replay_fps), Median(ratio), checksum);
  bench::JsonLine("viewpoint")
      .Add("frames", n)
      .Add("batches", batches)
      .Add("threads", threads)
      .Add("candidates", vm.grid.size())
      .Add("training_poses", vm.rows())
      .Add("loop_fps", Median(loop_fps))
      .Add("replay_fps", Median(replay_fps))
      .Add("loop_over_replay_time", Median(ratio))
      .Print();
  return 0;
}
