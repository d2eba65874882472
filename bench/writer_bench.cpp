// posecast_bench_writer: what writing a dataset costs, with rendering taken out.
//
//   posecast_bench_writer [FRAMES_PER_SEQUENCE [RENDERED [REPS]]]
//
// 1. Renders RENDERED (default 12) frames of the default scenario (SR4000, every effect on),
//    spread over its sequences.
// 2. PNG level study: encodes their 16-bit depth (millimetres) and 8-bit label images at every
//    zlib level 0-9 with each row-filter choice, REPS (default 5) passes; prints the median time
//    per image and the mean size. Level 6 with all filters is checked against png_io's writer.
// 3. Writer throughput: Generate() over the default scenario's 22 sequences with
//    FRAMES_PER_SEQUENCE (default 20) frames each, from a source that replays the pre-rendered
//    frames (so rendering costs nothing), into a temporary folder: serial, on a writer thread,
//    at level 6 with all filters, then without previews / point clouds / the ITOP pair / fsync.
//    frames/s here is an upper bound of `posecast generate` on this machine.
// Ends with one JSON line.
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "bench_json.h"
#include "posecast/datasets/generator.h"
#include "posecast/datasets/png_encoder.h"
#include "posecast/renderer/png_io.h"
#include "posecast/scenarios/scenario.h"
#include "posecast/scenarios/simulation.h"

namespace {

using namespace posecast;
namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

double Seconds(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0 : v[v.size() / 2];
}

// the default scenario's sequences, with frames replayed from a few rendered ones
class ReplaySource final : public FrameSource {
 public:
  ReplaySource(const Simulation& sim, Scenario scenario, const std::vector<SimulatedFrame>& frames)
      : sim_(sim), scenario_(std::move(scenario)), frames_(frames) {}
  const Scenario& scenario() const override { return scenario_; }
  uint64_t seed() const override { return sim_.seed(); }
  const std::vector<SequenceSpec>& sequences() const override { return sim_.sequences(); }
  const SensorPreset& preset(int sequence) const override { return sim_.preset(sequence); }
  StatusOr<SimulatedFrame> Render(int sequence, int frame) override {
    SimulatedFrame f = frames_[(sequence * 7 + frame) % frames_.size()];
    f.sequence = sequence;
    f.frame = frame;
    return f;
  }
  // copies into the recycled frame, as a source that renders in place would fill it
  Status RenderInto(int sequence, int frame, SimulatedFrame* out) override {
    *out = frames_[(sequence * 7 + frame) % frames_.size()];
    out->sequence = sequence;
    out->frame = frame;
    return Status::Ok();
  }

 private:
  const Simulation& sim_;
  Scenario scenario_;
  const std::vector<SimulatedFrame>& frames_;
};

std::string ReadAll(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

struct Run {
  std::string name;
  double fps = 0, total_s = 0;
  GenerateTimes times;
  int64_t frames = 0;
};

}  // namespace

int main(int argc, char** argv) {
  const int per_sequence = argc > 1 ? std::max(1, std::atoi(argv[1])) : 20;
  const int rendered = argc > 2 ? std::max(1, std::atoi(argv[2])) : 12;
  const int reps = argc > 3 ? std::max(1, std::atoi(argv[3])) : 5;

  auto scenario = DefaultScenario();
  auto sim = scenario.ok() ? Simulation::Create(*scenario)
                           : StatusOr<std::unique_ptr<Simulation>>(scenario.status());
  if (!sim.ok()) {
    std::fprintf(stderr, "posecast_bench_writer: %s\n", sim.status().ToString().c_str());
    return 1;
  }
  Simulation& simulation = **sim;
  const int sequence_count = static_cast<int>(simulation.sequences().size());

  // 1. real frames: spread over the sequences and over time
  std::vector<SimulatedFrame> frames;
  const auto t_render = Clock::now();
  for (int i = 0; i < rendered; ++i) {
    const int s = (i * 5) % sequence_count;
    const int f = (i * 37) % std::max(1, simulation.sequences()[s].frame_count);
    auto frame = simulation.RenderFrame(s, f);
    if (!frame.ok()) {
      std::fprintf(stderr, "posecast_bench_writer: %s\n", frame.status().ToString().c_str());
      return 1;
    }
    frames.push_back(std::move(frame).value());
  }
  const double render_fps = rendered / Seconds(t_render);
  const int w = frames[0].depth.width, h = frames[0].depth.height;
  std::printf("%d frames of %s (%dx%d) rendered at %.1f frames/s\n", rendered,
              simulation.preset(0).name.c_str(), w, h, render_fps);
  std::vector<Gray16Image> depth_mm;
  for (const SimulatedFrame& f : frames)
    depth_mm.push_back(*DepthToMillimetres(w, h, f.depth.depth_m));

  // 2. the level study
  std::printf("\nPNG encoding (median of %d passes over the %d frames; KiB = mean file size)\n",
              reps, rendered);
  std::printf("%-6s %-6s %12s %10s %12s %10s\n", "level", "filter", "depth us", "depth KiB",
              "labels us", "labels KiB");
  const PngFilters filter_choices[] = {PngFilters::kAll, PngFilters::kNone, PngFilters::kUp,
                                       PngFilters::kPaeth};
  std::vector<double> all_depth_us, all_depth_kib, all_label_us, all_label_kib;
  for (PngFilters filters : filter_choices) {
    for (int level = 0; level <= 9; ++level) {
      PngEncodeOptions o;
      o.level = level;
      o.filters = filters;
      PngEncoder enc = *PngEncoder::Create(o);
      std::vector<double> depth_pass, label_pass;
      double depth_bytes = 0, label_bytes = 0;
      for (int r = 0; r < reps; ++r) {
        auto t0 = Clock::now();
        for (const Gray16Image& d : depth_mm) {
          (void)enc.EncodeGray16(w, h, d.pixels);
          if (r == 0) depth_bytes += enc.bytes().size();
        }
        depth_pass.push_back(Seconds(t0) / rendered * 1e6);
        t0 = Clock::now();
        for (const SimulatedFrame& f : frames) {
          (void)enc.EncodeGray8(w, h, f.depth.body_part);
          if (r == 0) label_bytes += enc.bytes().size();
        }
        label_pass.push_back(Seconds(t0) / rendered * 1e6);
      }
      const double du = Median(depth_pass), lu = Median(label_pass);
      const double dk = depth_bytes / rendered / 1024, lk = label_bytes / rendered / 1024;
      std::printf("%-6d %-6s %12.0f %10.2f %12.0f %10.2f\n", level, PngFiltersName(filters), du, dk,
                  lu, lk);
      if (filters == PngFilters::kAll) {
        all_depth_us.push_back(du);
        all_depth_kib.push_back(dk);
        all_label_us.push_back(lu);
        all_label_kib.push_back(lk);
      }
    }
  }
  // the encoder at png_io's settings writes png_io's bytes
  const fs::path tmp =
      fs::temp_directory_path() / ("posecast_bench_writer_" + std::to_string(::getpid()));
  fs::create_directories(tmp);
  PngEncodeOptions six;
  six.level = 6;
  six.filters = PngFilters::kAll;
  PngEncoder enc6 = *PngEncoder::Create(six);
  (void)enc6.EncodeGray16(w, h, depth_mm[0].pixels);
  (void)WritePngGray16((tmp / "png_io.png").string(), depth_mm[0]);
  const std::string io = ReadAll((tmp / "png_io.png").string());
  const bool same_as_png_io = io.size() == enc6.bytes().size() &&
                              std::memcmp(io.data(), enc6.bytes().data(), io.size()) == 0;
  std::printf("level 6, all filters == png_io's WritePngGray16 bytes: %s\n",
              same_as_png_io ? "yes" : "NO");

  // what a preview costs: the montage (its point-cloud view is drawn with OSMesa) and its PNG
  std::vector<double> montage_ms, preview_png_ms;
  double preview_kib = 0;
  for (const SimulatedFrame& f : frames) {
    auto t0 = Clock::now();
    auto preview = FramePreview(f);
    montage_ms.push_back(Seconds(t0) * 1e3);
    if (!preview.ok()) continue;
    t0 = Clock::now();
    (void)WritePngRgb8((tmp / "preview.png").string(), *preview);
    preview_png_ms.push_back(Seconds(t0) * 1e3);
    preview_kib += fs::file_size(tmp / "preview.png") / 1024.0 / rendered;
  }
  std::printf("preview: montage %.1f ms, its PNG (png_io, level 6) %.1f ms, %.0f KiB (medians)\n",
              Median(montage_ms), Median(preview_png_ms), preview_kib);
  // the same montages with the dataset's settings
  std::vector<double> preview_enc_ms;
  double preview_enc_kib = 0;
  PngEncoder enc_default = *PngEncoder::Create();
  for (const SimulatedFrame& f : frames) {
    auto preview = FramePreview(f);
    if (!preview.ok()) continue;
    const auto t0 = Clock::now();
    (void)enc_default.EncodeRgb8(preview->width, preview->height, preview->rgb);
    (void)enc_default.WriteFile((tmp / "preview.png").string());
    preview_enc_ms.push_back(Seconds(t0) * 1e3);
    preview_enc_kib += enc_default.bytes().size() / 1024.0 / rendered;
  }
  std::printf("preview PNG with the dataset default (level %d, filters %s): %.1f ms, %.0f KiB\n",
              PngEncodeOptions().level, PngFiltersName(PngEncodeOptions().filters),
              Median(preview_enc_ms), preview_enc_kib);

  // 3. the writer alone
  std::vector<Run> runs;
  auto measure = [&](const std::string& name, auto&& configure) {
    Scenario sc = simulation.scenario();
    GenerateOptions o;
    o.out_dir = (tmp / name).string();
    o.frames = per_sequence;
    configure(sc, o);
    ReplaySource source(simulation, sc, frames);
    auto report = Generate(source, o);
    if (!report.ok()) {
      std::fprintf(stderr, "posecast_bench_writer: %s\n", report.status().ToString().c_str());
      std::exit(1);
    }
    Run r;
    r.name = name;
    r.times = report->times;
    r.total_s = report->times.total_s;
    r.frames = report->frames_written;
    r.fps = r.frames / r.total_s;
    runs.push_back(r);
    std::error_code ec;
    fs::remove_all(o.out_dir, ec);
  };
  const int default_level = PngEncodeOptions().level;
  auto nothing = [](Scenario&, GenerateOptions&) {};
  measure("serial", [](Scenario&, GenerateOptions& o) { o.writer_threads = 0; });
  measure("threaded", nothing);
  // the settings of png_io (and of the datasets before the level study)
  measure("level6_all_filters", [](Scenario&, GenerateOptions& o) {
    o.png.level = 6;
    o.png.filters = PngFilters::kAll;
  });
  measure("no_previews", [](Scenario& s, GenerateOptions&) { s.outputs.previews = false; });
  measure("no_pcd", [](Scenario& s, GenerateOptions&) { s.outputs.cloud_pcd = false; });
  measure("no_itop", [](Scenario& s, GenerateOptions&) { s.outputs.itop_h5 = false; });
  measure("no_fsync", [](Scenario&, GenerateOptions& o) { o.fsync = false; });
  measure("threaded_again", nothing);
  measure("serial_again", [](Scenario&, GenerateOptions& o) { o.writer_threads = 0; });
  std::error_code ec;
  fs::remove_all(tmp, ec);

  std::printf(
      "\nwriter alone: %d sequences x %d frames replayed (default outputs, level %d unless "
      "named); ms per frame\n",
      sequence_count, per_sequence, default_level);
  std::printf("%-18s %8s %8s %8s %8s %8s %8s %8s\n", "run", "frames/s", "files", "itop", "previews",
              "finish", "render", "wait");
  for (const Run& r : runs) {
    const double per = 1e3 / r.frames;
    std::printf("%-18s %8.1f %8.2f %8.2f %8.2f %8.2f %8.2f %8.2f\n", r.name.c_str(), r.fps,
                r.times.write_s * per, r.times.itop_s * per, r.times.preview_s * per,
                r.times.finish_s * per, r.times.render_s * per, r.times.wait_s * per);
  }

  bench::JsonLine json("writer");
  json.Add("width", w)
      .Add("height", h)
      .Add("rendered_frames", rendered)
      .Add("render_fps", render_fps);
  json.Add("png_depth_us_by_level", all_depth_us).Add("png_depth_kib_by_level", all_depth_kib);
  json.Add("png_labels_us_by_level", all_label_us).Add("png_labels_kib_by_level", all_label_kib);
  json.Add("default_level", default_level).Add("level6_equals_png_io", same_as_png_io);
  json.Add("preview_montage_ms", Median(montage_ms)).Add("preview_png_ms", Median(preview_png_ms));
  json.Add("preview_png_default_ms", Median(preview_enc_ms))
      .Add("preview_png_default_kib", preview_enc_kib);
  json.Add("frames_per_run", static_cast<double>(runs[0].frames));
  for (const Run& r : runs) json.Add(r.name + "_fps", r.fps);
  json.Print();
  return same_as_png_io ? 0 : 1;
}
