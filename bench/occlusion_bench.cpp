// Controlled occlusion: how often the placed occluders meet the drawn target (|measured -
// target| <= 0.02), for each occluder kind, with a fixed sensor and with one orbiting the
// person, and what the placement costs against rendering the same frames without it (same run).
//
//   posecast_bench_occlusion [frames per sequence, default 40] [threads, default 0 = all]
//
// Targets are drawn per frame uniform in [0, 0.6] on three clips (walk, jump, bend) of the male
// body, every ToF effect on; then every kind at once aimed at part groups, with the share of the
// hidden pixels that lie on the aimed-at parts. The last line is one JSON object with the
// figures.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "bench_json.h"
#include "posecast/scenarios/occlusion.h"
#include "posecast/scenarios/simulation.h"

namespace {

using posecast::Scenario;
using posecast::Simulation;

std::string Yaml(const std::string& sensor, const std::string& occlusion, int frames) {
  return "schema_version: 1\nname: occlusion-bench\nseed: 1313\nframes: " + std::to_string(frames) +
         "\nbodies:\n  - {name: male, file: bodies/quaternius-human-male.glb}\n"
         "clips:\n"
         "  - {file: mocap/cmu-3dsmax/131_02.bvh, action: walk}\n"
         "  - {file: mocap/cmu-iclone/002_04.bvh, action: jump}\n"
         "  - {file: mocap/cmu-iclone/002_06.bvh, action: bend-lift-arm}\n"
         "sensors:\n" +
         sensor + "noise: {enabled: true, motion_blur: true}\n" + occlusion;
}

const char* kFixed =
    "  - name: fixed\n    preset: sr4000\n    follow: true\n"
    "    pose: {position: [0.0, -3.0, 1.0], look_at: [0.0, 0.0, 0.95]}\n";
const char* kOrbit =
    "  - name: orbit\n    preset: sr4000\n    follow: true\n    trajectory: {type: orbit, "
    "centre: [0.0, 0.0, 0.95], radius_m: 3.0, height_m: 1.1, speed_deg_s: 36}\n";

struct Figures {
  int frames = 0, met = 0;
  std::vector<double> gaps;
  double seconds = 0;
  // hidden pixels on the aimed-at parts, and in all; the aimed-at parts' pixels, and the body's
  double aimed_hidden = 0, hidden = 0, aimed_pixels = 0, body_pixels = 0;
};

bool Run(const std::string& yaml, Figures* out, const std::vector<uint8_t>& aimed = {}) {
  auto scenario = posecast::ParseScenario(yaml, "occlusion-bench.yaml");
  if (!scenario.ok()) {
    std::fprintf(stderr, "%s\n", scenario.status().ToString().c_str());
    return false;
  }
  auto sim = Simulation::Create(*scenario);
  if (!sim.ok()) {
    std::fprintf(stderr, "%s\n", sim.status().ToString().c_str());
    return false;
  }
  posecast::SimulatedFrame f;
  const auto t0 = std::chrono::steady_clock::now();
  for (size_t s = 0; s < (*sim)->sequences().size(); ++s)
    for (int i = 0; i < (*sim)->sequences()[s].frame_count; ++i) {
      const posecast::Status st = (*sim)->RenderFrameInto(static_cast<int>(s), i, &f);
      if (!st.ok()) {
        std::fprintf(stderr, "%s\n", st.ToString().c_str());
        return false;
      }
      ++out->frames;
      if (std::isnan(f.occlusion_target)) continue;
      const double gap = std::abs(f.occluded_fraction - f.occlusion_target);
      out->gaps.push_back(gap);
      out->met += gap <= 0.02;
      for (int p = 1; p < posecast::kBodyPartCount; ++p) {
        const double h = f.part_occluded[p] * f.part_pixels[p];
        out->hidden += h;
        out->body_pixels += f.part_pixels[p];
        if (std::find(aimed.begin(), aimed.end(), p) == aimed.end()) continue;
        out->aimed_hidden += h;
        out->aimed_pixels += f.part_pixels[p];
      }
    }
  out->seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return true;
}

double Quantile(std::vector<double> v, double q) {
  if (v.empty()) return std::nan("");
  std::sort(v.begin(), v.end());
  return v[static_cast<size_t>(q * (v.size() - 1) + 0.5)];
}

}  // namespace

int main(int argc, char** argv) {
  const int frames = argc > 1 ? std::max(1, std::atoi(argv[1])) : 40;
  posecast::bench::JsonLine json("occlusion");
  json.Add("frames_per_sequence", frames);
  std::printf("%-8s %-10s %7s %9s %10s %10s %12s\n", "sensor", "kind", "frames", "met_0.02",
              "median_gap", "p90_gap", "time_ratio");
  const char* kinds[] = {"box", "cylinder", "wall", "doorframe", "furniture", "person"};
  double worst = 1;
  for (const auto& [sensor_name, sensor] :
       {std::pair{"fixed", kFixed}, std::pair{"orbit", kOrbit}}) {
    Figures clean;
    if (!Run(Yaml(sensor, "", frames), &clean)) return 1;
    for (const char* kind : kinds) {
      Figures f;
      const std::string block =
          std::string("occlusion: {target: [0.0, 0.6], kinds: [") + kind + "]}\n";
      if (!Run(Yaml(sensor, block, frames), &f)) return 1;
      const double share = f.gaps.empty() ? 0 : static_cast<double>(f.met) / f.gaps.size();
      worst = std::min(worst, share);
      const double ratio = f.seconds / clean.seconds;
      std::printf("%-8s %-10s %7d %8.1f%% %10.4f %10.4f %12.2f\n", sensor_name, kind, f.frames,
                  100 * share, Quantile(f.gaps, 0.5), Quantile(f.gaps, 0.9), ratio);
      const std::string key = std::string(sensor_name) + "_" + kind;
      json.Add(key + "_met_share", share);
      json.Add(key + "_p90_gap", Quantile(f.gaps, 0.9));
      json.Add(key + "_time_ratio", ratio);
    }
    json.Add(std::string(sensor_name) + "_clean_fps", clean.frames / clean.seconds);
  }
  // aimed at part groups, every kind drawn per frame, fixed and orbiting sensor
  std::printf("\n%-8s %-11s %7s %9s %10s %14s %14s\n", "sensor", "parts", "frames", "met_0.02",
              "p90_gap", "hidden_on_aim", "aim_of_body");
  for (const auto& [sensor_name, sensor] : {std::pair{"fixed", kFixed}, std::pair{"orbit", kOrbit}})
    for (const char* group : {"legs", "upper_body", "left_arm", "right_arm"}) {
      Figures f;
      auto aimed = posecast::ExpandOcclusionParts({group});
      if (!aimed.ok()) return 1;
      const std::string block = std::string("occlusion: {target: [0.0, 0.6], parts: [") + group +
                                "], kinds: [box, cylinder, wall, doorframe, furniture, person]}\n";
      if (!Run(Yaml(sensor, block, frames), &f, *aimed)) return 1;
      const double share = f.gaps.empty() ? 0 : static_cast<double>(f.met) / f.gaps.size();
      worst = std::min(worst, share);
      const double on_aim = f.hidden > 0 ? f.aimed_hidden / f.hidden : 0;
      const std::string key = std::string(sensor_name) + "_" + group;
      const double aim_of_body = f.body_pixels > 0 ? f.aimed_pixels / f.body_pixels : 0;
      std::printf("%-8s %-11s %7d %8.1f%% %10.4f %13.1f%% %13.1f%%\n", sensor_name, group,
                  f.frames, 100 * share, Quantile(f.gaps, 0.9), 100 * on_aim, 100 * aim_of_body);
      json.Add(key + "_aim_of_body", aim_of_body);
      json.Add(key + "_met_share", share);
      json.Add(key + "_hidden_on_aim", on_aim);
    }
  std::printf("worst share within 0.02: %.1f %% (the issue asks >= 90 %%)\n", 100 * worst);
  json.Add("worst_met_share", worst);
  json.Print();
  return 0;
}
