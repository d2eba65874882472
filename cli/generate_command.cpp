// `posecast generate [SCENARIO] --out DIR`: render a scenario into datasets.
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <optional>
#include <string>

#include "abi_frame_source.h"
#include "cli_commands.h"
#include "plugin_host.h"
#include "posecast/bodies/bvh.h"
#include "posecast/core/atomic_file.h"
#include "posecast/datasets/generator.h"
#include "posecast/datasets/shards.h"
#include "posecast/experiments/feature_shards.h"
#include "posecast/experiments/occlusion_figures.h"
#include "posecast/scenarios/scenario.h"

namespace posecast::cli {
namespace {

struct GenerateArgs {
  std::string scenario;
  std::string out;
  int frames = 0;
  std::optional<uint64_t> seed;
  bool force = false;
  int previews = 0;
  int writer_threads = 1;
  int png_level = PngEncodeOptions().level;
  std::string plugin;  // empty = the CLI's own plug-in, found as plugin_host.h says
  std::string shard;   // "I/N", empty = the whole run
  int plan_shards = 0;
};

struct MergeArgs {
  std::vector<std::string> parts;
  std::string out;
};

// the partition of the run into `count` shards, one line per shard, and its balance
void PrintPlan(const FrameSource& source, const std::optional<int>& cap, int count) {
  std::vector<int> frames;
  int64_t total = 0;
  for (const SequenceSpec& s : source.sequences()) {
    frames.push_back(cap ? std::min(s.frame_count, *cap) : s.frame_count);
    total += frames.back();
  }
  std::printf("%lld frames of %zu sequences in %d shards:\n", static_cast<long long>(total),
              frames.size(), count);
  for (int i = 0; i < count; ++i) {
    const std::vector<ShardRange> ranges = ShardRanges(frames, {i, count});
    int64_t n = 0;
    std::string where;
    for (const ShardRange& r : ranges) {
      n += r.frames();
      if (!where.empty()) where += ", ";
      where += source.sequences()[r.sequence].name + " " + std::to_string(r.first) + "-" +
               std::to_string(r.end - 1);
    }
    std::printf("  shard %d/%d: %lld frames: %s\n", i, count, static_cast<long long>(n),
                where.empty() ? "(none)" : where.c_str());
  }
  std::printf("balance (largest shard / mean): %.4f\n", ShardBalance(frames, count));
}

std::string Clock(double seconds) {
  const int s = static_cast<int>(seconds + 0.5);
  char buf[32];
  if (s >= 3600)
    std::snprintf(buf, sizeof buf, "%dh%02dm", s / 3600, s / 60 % 60);
  else
    std::snprintf(buf, sizeof buf, "%dm%02ds", s / 60, s % 60);
  return buf;
}

// What the scenario's BVH clips carry as warnings (BvhClip::warnings: rows beyond 'Frames:'),
// on stderr, once per clip file however many bodies it is retargeted onto. The plug-in that
// renders the run reads the clips too, but its ABI has no channel for warnings; a clip that
// does not parse is left for it to report as the error it is.
void PrintClipWarnings(const Scenario& scenario) {
  std::vector<std::string> seen;
  for (const ScenarioClip& clip : scenario.clips) {
    if (std::find(seen.begin(), seen.end(), clip.file) != seen.end()) continue;
    seen.push_back(clip.file);
    StatusOr<BvhClip> bvh = LoadBvh(clip.file);
    if (!bvh.ok()) continue;
    for (const std::string& w : bvh->warnings)
      std::fprintf(stderr, "warning: clip %s: %s\n", clip.file.c_str(), w.c_str());
  }
}

Status Run(const GenerateArgs& a) {
  // a folder that cannot be written fails before the bodies load (--plan-shards writes nothing)
  if (a.plan_shards == 0 && !a.out.empty())
    POSECAST_RETURN_IF_ERROR(CheckWritableFolder(a.out).WithContext("--out"));
  StatusOr<Scenario> scenario =
      a.scenario.empty() ? DefaultScenario() : LoadScenario(ResolveInput(a.scenario));
  if (!scenario.ok()) return scenario.status();
  // the sequences and frames come through the plug-in ABI, like any host's; the plug-in
  // instance holds the run's one Simulation
  POSECAST_ASSIGN_OR_RETURN(std::unique_ptr<LoadedPlugin> plugin, LoadedPlugin::Load(a.plugin));
  POSECAST_ASSIGN_OR_RETURN(
      std::unique_ptr<AbiFrameSource> frames,
      AbiFrameSource::Create(std::move(plugin), std::move(scenario).value(),
                             a.scenario.empty() ? std::string() : ResolveInput(a.scenario),
                             a.seed));
  if (a.plan_shards > 0) {
    PrintPlan(*frames, a.frames > 0 ? std::optional<int>(a.frames) : std::nullopt, a.plan_shards);
    return Status::Ok();
  }
  if (a.out.empty()) return InvalidArgumentError("'--out' must name a folder");
  PrintClipWarnings(frames->scenario());
  GenerateOptions go;
  go.out_dir = a.out;
  if (!a.shard.empty()) {
    POSECAST_ASSIGN_OR_RETURN(Shard shard, ParseShard(a.shard));
    go.shard = shard;
  }
  if (a.frames > 0) go.frames = a.frames;
  go.force = a.force;
  go.preview_every = a.previews;
  go.writer_threads = a.writer_threads;
  go.png.level = a.png_level;
  const bool tty = ::isatty(STDERR_FILENO);
  const auto start = std::chrono::steady_clock::now();
  int64_t first_done = -1;
  go.progress = [&](int64_t done, int64_t total) {
    if (!tty) return;
    if (first_done < 0) first_done = done - 1;
    const double elapsed =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    const double rate = elapsed > 0 ? (done - first_done) / elapsed : 0;
    const int width = 30;
    const int filled = total ? static_cast<int>(width * done / total) : width;
    std::fprintf(stderr, "\r[%.*s%.*s] %lld/%lld frames  %.1f frames/s  ETA %s   ", filled,
                 "##############################", width - filled, "..............................",
                 static_cast<long long>(done), static_cast<long long>(total), rate,
                 rate > 0 ? Clock((total - done) / rate).c_str() : "--");
    std::fflush(stderr);
  };
  POSECAST_ASSIGN_OR_RETURN(GenerateReport report, Generate(*frames, go));
  if (tty) std::fprintf(stderr, "\n");
  const double elapsed =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (go.shard) {
    int64_t n = 0;
    for (const ShardRange& r : report.ranges) n += r.frames();
    std::printf("shard %d/%d: %lld frames in %zu ranges; merge the parts with posecast merge\n",
                go.shard->index, go.shard->count, static_cast<long long>(n), report.ranges.size());
  }
  std::printf(
      "generated %d %s into %s: %lld frames written, %lld already complete, "
      "%lld previews, mean occluded fraction %.3f, %.1f s\n",
      report.sequences, go.shard ? "sequence ranges" : "sequences", a.out.c_str(),
      static_cast<long long>(report.frames_written), static_cast<long long>(report.frames_resumed),
      static_cast<long long>(report.previews), report.mean_occluded_fraction, elapsed);
  // frames/s end to end, and where the time went: rendering (this thread), waiting for the
  // writer thread, and the writer's own parts (which overlap the rendering)
  const GenerateTimes& t = report.times;
  const int64_t frames_done = report.frames_written;
  std::printf(
      "%lld frames in %.2f s: %.1f frames/s (render %.2f s, waiting for the writer %.2f s; "
      "writer: frame files %.2f s, ITOP %.2f s, previews %.2f s, finishing with fsync "
      "%.2f s; %s)\n",
      static_cast<long long>(frames_done), t.total_s, t.total_s > 0 ? frames_done / t.total_s : 0.0,
      t.render_s, t.wait_s, t.write_s, t.itop_s, t.preview_s, t.finish_s,
      a.writer_threads == 0 ? "serial" : "on a writer thread");
  std::printf("frames rendered through %s\n", frames->plugin().report().c_str());
  // the occlusion figure is drawn from the summary the generator wrote (the charts live in
  // experiments, which the datasets module does not reach)
  if (!report.occlusion_summary.empty()) {
    const std::string png = (std::filesystem::path(a.out) / "occlusion_histogram.png").string();
    POSECAST_RETURN_IF_ERROR(WriteOcclusionHistogram(report.occlusion_summary, png));
    std::printf("occlusion summary: %s, %s\n", report.occlusion_summary.c_str(), png.c_str());
  }
  return Status::Ok();
}

Status RunMerge(const MergeArgs& a) {
  if (a.parts.empty()) return InvalidArgumentError("no part folders given");
  POSECAST_RETURN_IF_ERROR(CheckWritableFolder(a.out).WithContext("--out"));
  // the parts of a sharded extraction (posecast evaluate --shard) or of a sharded generation
  POSECAST_ASSIGN_OR_RETURN(const std::string format, ShardPartFormat(a.parts.front()));
  if (format == kFeatureShardFormat) {
    POSECAST_ASSIGN_OR_RETURN(FeatureMergeReport report, MergeFeatureShards(a.parts, a.out));
    std::printf(
        "merged %d shards into %s/cache: %d feature files, %lld rows, %.1f s; posecast evaluate "
        "--out %s reads them\n",
        report.shards, a.out.c_str(), report.files, static_cast<long long>(report.frames),
        report.seconds, a.out.c_str());
    return Status::Ok();
  }
  POSECAST_ASSIGN_OR_RETURN(MergeReport report, MergeShards(a.parts, a.out));
  std::printf("merged %d shards into %s: %d sequences, %lld frames, %d ITOP pairs, %.1f s\n",
              report.shards, a.out.c_str(), report.sequences, static_cast<long long>(report.frames),
              report.itop_pairs, report.seconds);
  if (!report.occlusion_summary.empty()) {
    const std::string png = (std::filesystem::path(a.out) / "occlusion_histogram.png").string();
    POSECAST_RETURN_IF_ERROR(WriteOcclusionHistogram(report.occlusion_summary, png));
    std::printf("occlusion summary: %s, %s\n", report.occlusion_summary.c_str(), png.c_str());
  }
  return Status::Ok();
}

}  // namespace

void AddGenerateCommands(CLI::App& app, CommandRegistry& registry) {
  CLI::App* gen = app.add_subcommand(
      "generate", "Render a scenario's sequences into depth, label, joint and ITOP files");
  static GenerateArgs args;
  static uint64_t seed = 0;
  gen->add_option("SCENARIO", args.scenario,
                  "Scenario YAML (default: the embedded default scenario)");
  gen->add_option("--out", args.out, "Output folder (a shard's part folder with --shard)");
  gen->add_option("--shard", args.shard,
                  "Write only shard I of N (from 0) of the run's frames, for posecast merge");
  gen->add_option("--plan-shards", args.plan_shards,
                  "Print how the run's frames split into N shards, and render nothing")
      ->check(CLI::Range(1, kMaxShards));
  gen->add_option("--frames", args.frames, "At most this many frames per sequence (0 = all)")
      ->check(CLI::Range(0, 10000000));
  CLI::Option* seed_opt =
      gen->add_option("--seed", seed, "Seed of the run (default: the scenario's)");
  gen->add_flag("--force", args.force, "Overwrite sequences generated from another scenario");
  gen->add_option("--plugin", args.plugin,
                  "Plug-in to render with (default: POSECAST_PLUGIN_PATH, then the CLI's own)");
  gen->add_option("--previews", args.previews,
                  "Write a preview montage every N frames (0 = as the scenario says)")
      ->check(CLI::Range(0, 1000000));
  gen->add_option("--writer-threads", args.writer_threads,
                  "1 = write on a thread while the next frame renders, 0 = serial (same bytes)")
      ->check(CLI::Range(0, 1));
  gen->add_option("--png-level", args.png_level,
                  "zlib level of the depth and label PNGs, 0-9 (default: the dataset default)")
      ->check(CLI::Range(0, 9));
  registry.Bind(gen, [seed_opt] {
    if (seed_opt->count()) args.seed = seed;
    return Run(args);
  });

  CLI::App* merge = app.add_subcommand(
      "merge", "Join the part folders of every shard of a run into the run's dataset");
  static MergeArgs merge_args;
  merge->add_option("PARTS", merge_args.parts, "The shards' part folders, in any order")
      ->required();
  merge->add_option("--out", merge_args.out, "Output folder (new, or empty)")->required();
  registry.Bind(merge, [] { return RunMerge(merge_args); });
}

}  // namespace posecast::cli
