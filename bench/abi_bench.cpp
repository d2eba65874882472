// Frames per second through the plug-in's C ABI (dlopen, create, set_frame, render into host
// buffers) against the same rendering called directly in C++ (Simulation::RenderFrame), in one
// run, same scenario and seed. Batches of frames alternate between the two paths so that both
// see the same machine state; the figures are medians over the batches.
//
//   posecast_bench_abi [batches] [frames_per_batch] [threads]
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <functional>
#include <string>
#include <vector>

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
  auto direct_batch = [&] {
    for (int i = 0; i < per_batch; ++i, next_direct = (next_direct + 1) % frame_count) {
      auto f = sim.RenderFrame(0, next_direct);
      if (!f.ok()) return false;
      checksum += f->joints_camera[0].z();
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
  std::printf("scenario: SR4000 %dx%d orbiting a walking person, box occluder, all ToF effects\n",
              info.width, info.height);
  std::printf("batches %d x %d frames, threads %s (0 = one per core)\n", batches, per_batch,
              threads.c_str());
  std::printf("direct C++ Simulation::RenderFrame   %8.1f frames/s (median batch %.4f s)\n",
              fps_direct, Median(t_direct));
  std::printf("through the C ABI (set_frame+render) %8.1f frames/s (median batch %.4f s)\n",
              fps_abi, Median(t_abi));
  std::printf("ABI overhead: %+.2f %% of the direct frame time (time ratio %.4f)\n",
              100.0 * (Median(t_abi) / Median(t_direct) - 1.0), Median(t_abi) / Median(t_direct));
  std::printf("(checksum %.3f)\n", checksum);
  posecast::bench::JsonLine("abi")
      .Add("width", info.width)
      .Add("height", info.height)
      .Add("direct_fps", fps_direct)
      .Add("abi_fps", fps_abi)
      .Add("abi_over_direct_time", Median(t_abi) / Median(t_direct))
      .Print();
  api->destroy(instance);
  posecast_plugin_unload(&loaded);
  return 0;
}
