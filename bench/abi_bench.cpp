// Frames per second through the plug-in's C ABI (dlopen, create, set_frame, render into host
// buffers) against the same rendering called directly in C++ (Simulation::RenderFrame), in one
// run, same scenario and seed. Batches of frames alternate between the two paths so that both
// see the same machine state; the figures are medians over the batches.
//
// Estimate section: a 1-NN VISH model trained on every 4th frame of the scenario (the default
// spec, the organised-image path) is saved as a model file, loaded through the ABI's
// load_model(), and estimate() is called on 24 other frames from one host thread, against
// EstimateWorldPose with the same file's model and extractor called directly.
//
//   posecast_bench_abi [batches] [frames_per_batch] [threads]
#include <algorithm>
#include <array>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include <unistd.h>

#include "posecast/estimators/model_file.h"
#include "posecast/estimators/pose_model.h"
#include "posecast/experiments/extraction.h"
#include "posecast/plugin/loader.h"
#include "posecast/scenarios/scenario.h"
#include "posecast/scenarios/simulation.h"

#include "bench_json.h"

using namespace posecast;

namespace {

constexpr const char* kYaml = R"(schema_version: 1
name: abi-bench
seed: 3
bodies:
  - {name: male, file: bodies/quaternius-human-male.glb}
clips:
  - {file: mocap/cmu-3dsmax/131_01.bvh, action: walk}
sensors:
  - name: orbit
    preset: sr4000
    trajectory: {type: orbit, centre: [0, 0, 0.95], radius_m: 3, height_m: 1.1, speed_deg_s: 30}
occluders:
  - {type: box, position: [0.1, -1.5, 0.45], size_m: [0.8, 0.3, 0.9]}
noise:
  enabled: true
  axial: true
  mixed_pixels: true
  dropouts: true
  phase_wrapping: true
  range_limits: true
  quantisation: true
  wiggling: true
  motion_blur: true
  outliers: true
)";

double Seconds(const std::function<bool()>& fn) {
  const auto t0 = std::chrono::steady_clock::now();
  if (!fn()) {
    std::fprintf(stderr, "posecast_bench_abi: a render failed\n");
    std::exit(1);
  }
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

// ---- the estimate section ----

struct EstimateFigures {
  int train_frames = 0, query_frames = 0;
  double abi_fps = 0, direct_fps = 0, abi_over_direct_time = 0;
  int differing = 0;  // queries whose joints differ between the two paths
};

// trains the bench's model and writes it to `path`; returns the training frame count
StatusOr<int> TrainBenchModel(Simulation& sim, const std::string& path) {
  POSECAST_ASSIGN_OR_RETURN(ModelSpec spec, ModelSpec::Parse("VISH:knn", 1));
  ExtractionOptions eo;
  eo.selection.every = 4;
  POSECAST_ASSIGN_OR_RETURN(std::vector<TrainingSet> sets,
                            ExtractScenarioFeatures(sim, {spec.feature}, eo));
  POSECAST_ASSIGN_OR_RETURN(PoseModel model, TrainPoseModel(sets[0], spec, spec.feature));
  POSECAST_RETURN_IF_ERROR(SaveModel(path, model));
  return static_cast<int>(sets[0].size());
}

StatusOr<EstimateFigures> EstimateSection(const posecast_plugin* api, posecast_instance* instance,
                                          Simulation& sim, int frame_count, int batches) {
  EstimateFigures fig;
  const std::string path = (std::filesystem::temp_directory_path() /
                            ("posecast_bench_abi_" + std::to_string(::getpid()) + ".model"))
                               .string();
  StatusOr<int> trained = TrainBenchModel(sim, path);
  if (!trained.ok()) return trained.status();
  fig.train_frames = *trained;
  if (api->load_model(instance, path.c_str()) != POSECAST_OK)
    return InternalError(std::string("load_model: ") + api->last_error(instance));
  StatusOr<PoseModel> model = LoadModel(path);
  std::remove(path.c_str());
  if (!model.ok()) return model.status();
  POSECAST_ASSIGN_OR_RETURN(std::unique_ptr<FeatureExtractor> extractor,
                            ModelFeatureExtractor(*model));

  // queries between the training frames, rendered once before timing
  std::vector<DepthImage> queries;
  std::vector<posecast_pose> poses;
  for (int f = 2; f < frame_count && queries.size() < 24; f += 4) {
    POSECAST_ASSIGN_OR_RETURN(SimulatedFrame frame, sim.RenderFrame(0, f));
    queries.push_back(ToDepthImage(frame));
    posecast_pose p{};
    p.struct_size = sizeof(p);
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) p.R[3 * r + c] = frame.camera.pose.R(r, c);
    for (int c = 0; c < 3; ++c) p.centre[c] = frame.camera.pose.centre[c];
    poses.push_back(p);
  }
  fig.query_frames = static_cast<int>(queries.size());
  std::vector<std::array<double, 45>> abi_out(queries.size()), direct_out(queries.size());
  bool failed = false;
  auto abi_batch = [&] {
    for (size_t q = 0; q < queries.size(); ++q)
      if (api->estimate(instance, queries[q].depth_m.data(), queries[q].depth_m.size(), &poses[q],
                        abi_out[q].data()) != POSECAST_OK)
        return false;
    return true;
  };
  auto direct_batch = [&] {
    for (size_t q = 0; q < queries.size(); ++q) {
      StatusOr<Pose15> pose = EstimateWorldPose(*model, *extractor, queries[q]);
      if (!pose.ok()) return failed = true, false;
      for (int j = 0; j < kJointCount; ++j)
        for (int c = 0; c < 3; ++c) direct_out[q][3 * j + c] = (*pose)[j][c];
    }
    return true;
  };
  if (!abi_batch() || !direct_batch())  // warm up both
    return InternalError(failed ? "EstimateWorldPose failed"
                                : std::string("estimate: ") + api->last_error(instance));
  for (size_t q = 0; q < queries.size(); ++q) fig.differing += abi_out[q] != direct_out[q];
  std::vector<double> t_abi, t_direct;
  for (int b = 0; b < batches; ++b) {
    if (b % 2 == 0) {
      t_abi.push_back(Seconds(abi_batch));
      t_direct.push_back(Seconds(direct_batch));
    } else {
      t_direct.push_back(Seconds(direct_batch));
      t_abi.push_back(Seconds(abi_batch));
    }
  }
  fig.abi_fps = queries.size() / Median(t_abi);
  fig.direct_fps = queries.size() / Median(t_direct);
  fig.abi_over_direct_time = Median(t_abi) / Median(t_direct);
  return fig;
}

}  // namespace

int main(int argc, char** argv) {
  const int batches = argc > 1 ? std::max(3, std::atoi(argv[1])) : 9;
  const int per_batch = argc > 2 ? std::max(1, std::atoi(argv[2])) : 20;
  const std::string threads = argc > 3 ? argv[3] : "0";

  posecast_loaded_plugin loaded{};
  char message[8192];
  if (posecast_plugin_load(POSECAST_PLUGIN_FILE, nullptr, POSECAST_PLUGIN_ABI_VERSION, &loaded,
                           message, sizeof(message)) != POSECAST_OK) {
    std::fprintf(stderr, "posecast_bench_abi: %s\n", message);
    return 1;
  }
  std::printf("%s\n", message);
  const posecast_plugin* api = loaded.api;
  const posecast_kv config[] = {{"scenario_yaml", kYaml}, {"threads", threads.c_str()}};
  posecast_instance* instance = nullptr;
  if (api->create(config, 2, &instance, message, sizeof(message)) != POSECAST_OK) {
    std::fprintf(stderr, "posecast_bench_abi: %s\n", message);
    return 1;
  }
  posecast_instance_info info{};
  info.struct_size = sizeof(info);
  api->get_info(instance, &info);

  auto scenario = ParseScenario(kYaml, "scenario_yaml");
  SimulationOptions options;
  options.threads = std::atoi(threads.c_str());
  auto direct = scenario.ok() ? Simulation::Create(*scenario, options)
                              : StatusOr<std::unique_ptr<Simulation>>(scenario.status());
  if (!direct.ok()) {
    std::fprintf(stderr, "posecast_bench_abi: %s\n", direct.status().ToString().c_str());
    return 1;
  }
  Simulation& sim = **direct;
  const int frame_count = info.frame_count;

  // host buffers as a typical host allocates them: depth, validity, labels
  const size_t pixels = static_cast<size_t>(info.width) * info.height;
  std::vector<float> depth(pixels);
  std::vector<uint8_t> valid(pixels), labels(pixels);
  int next_abi = 0, next_direct = 0;
  double checksum = 0;
  auto abi_batch = [&] {
    for (int i = 0; i < per_batch; ++i, next_abi = (next_abi + 1) % frame_count) {
      posecast_frame frame{};
      frame.struct_size = sizeof(frame);
      frame.pixel_capacity = pixels;
      frame.depth_m = depth.data();
      frame.valid = valid.data();
      frame.body_part = labels.data();
      if (api->set_frame(instance, next_abi) != POSECAST_OK) return false;
      if (api->render(instance, &frame) != POSECAST_OK) return false;
      checksum += frame.joints_camera_m[2];
    }
    return true;
  };
  SimulatedFrame f;
  auto direct_batch = [&] {
    for (int i = 0; i < per_batch; ++i, next_direct = (next_direct + 1) % frame_count) {
      if (!sim.RenderFrameInto(0, next_direct, &f).ok()) return false;
      checksum += f.joints_camera[0].z();
    }
    return true;
  };

  abi_batch();  // warm up both paths
  direct_batch();
  std::vector<double> t_abi, t_direct;
  for (int b = 0; b < batches; ++b) {
    // alternate which path goes first
    if (b % 2 == 0) {
      t_abi.push_back(Seconds(abi_batch));
      t_direct.push_back(Seconds(direct_batch));
    } else {
      t_direct.push_back(Seconds(direct_batch));
      t_abi.push_back(Seconds(abi_batch));
    }
  }
  const double fps_abi = per_batch / Median(t_abi);
  const double fps_direct = per_batch / Median(t_direct);
  std::printf(
      "scenario: SR4000 %dx%d orbiting a walking person, box occluder, every ToF effect and "
      "motion blur (3 instants)\n",
      info.width, info.height);
  std::printf("batches %d x %d frames, threads %s (0 = one per core)\n", batches, per_batch,
              threads.c_str());
  std::printf("direct C++ RenderFrameInto          %8.1f frames/s (median batch %.4f s)\n",
              fps_direct, Median(t_direct));
  std::printf("through the C ABI (set_frame+render) %8.1f frames/s (median batch %.4f s)\n",
              fps_abi, Median(t_abi));
  std::printf("ABI overhead: %+.2f %% of the direct frame time (time ratio %.4f)\n",
              100.0 * (Median(t_abi) / Median(t_direct) - 1.0), Median(t_abi) / Median(t_direct));
  std::printf("(checksum %.3f)\n", checksum);

  StatusOr<EstimateFigures> est = EstimateSection(api, instance, sim, frame_count, batches);
  if (!est.ok()) {
    std::fprintf(stderr, "posecast_bench_abi: estimate: %s\n", est.status().ToString().c_str());
    return 1;
  }
  std::printf(
      "\nestimate: 1-NN VISH model of %d frames (model file, load_model), %d query "
      "frames, one host thread, %d batches\n",
      est->train_frames, est->query_frames, batches);
  std::printf("direct C++ EstimateWorldPose         %8.1f frames/s\n", est->direct_fps);
  std::printf("through the C ABI (estimate)         %8.1f frames/s (time ratio %.4f)\n",
              est->abi_fps, est->abi_over_direct_time);
  std::printf("queries whose joints differ between the two: %d\n", est->differing);
  posecast::bench::JsonLine("abi")
      .Add("width", info.width)
      .Add("height", info.height)
      .Add("direct_fps", fps_direct)
      .Add("abi_fps", fps_abi)
      .Add("abi_over_direct_time", Median(t_abi) / Median(t_direct))
      .Add("estimate_fps", est->abi_fps)
      .Add("estimate_direct_fps", est->direct_fps)
      .Add("estimate_abi_over_direct_time", est->abi_over_direct_time)
      .Add("estimate_train_frames", est->train_frames)
      .Print();
  api->destroy(instance);
  posecast_plugin_unload(&loaded);
  return 0;
}
