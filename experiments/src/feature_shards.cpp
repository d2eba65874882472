#include "posecast/experiments/feature_shards.h"

#include <chrono>
#include <filesystem>
#include <map>

#include <nlohmann/json.hpp>

#include "posecast/core/atomic_file.h"
#include "posecast/core/data_paths.h"
#include "posecast/core/file_read.h"

namespace posecast {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

constexpr uint64_t kMaxManifestBytes = uint64_t{64} << 20;

// a part's manifest, parsed
struct FeaturePart {
  std::string folder;
  Shard shard;
  json run;  // what every part of one extraction shares
  std::vector<FeatureShardFile> files;
};

json FileJson(const FeatureShardFile& f) {
  return {{"file", f.file},
          {"key", f.key},
          {"part_file", f.part_file},
          {"part_key", f.part_key},
          {"frames", f.frames},
          {"first", f.first},
          {"end", f.end}};
}

StatusOr<json> ReadManifest(const std::string& part) {
  const std::string path = (fs::path(part) / kShardManifestFile).string();
  std::error_code ec;
  if (!fs::is_directory(part, ec)) return NotFoundError(part + ": no such part folder");
  if (!fs::is_regular_file(path, ec))
    return InvalidArgumentError(path +
                                ": missing, so the part is not complete (its shard did not run "
                                "to the end: rerun it with the same command)");
  POSECAST_ASSIGN_OR_RETURN(const std::string text,
                            ReadInputFile(path, kMaxManifestBytes, "shard manifest"));
  json j = json::parse(text, nullptr, false);
  if (j.is_discarded() || !j.is_object() || !j.contains("format") || !j["format"].is_string())
    return InvalidArgumentError(path + ": not a posecast shard manifest");
  return j;
}

StatusOr<FeaturePart> ReadPart(const std::string& folder) {
  POSECAST_ASSIGN_OR_RETURN(json j, ReadManifest(folder));
  const std::string path = (fs::path(folder) / kShardManifestFile).string();
  if (j["format"] != kFeatureShardFormat)
    return InvalidArgumentError(path + ": a " + j["format"].get<std::string>() +
                                " part, not a sharded extraction's");
  FeaturePart p;
  p.folder = folder;
  try {
    p.shard.index = j.at("shard").get<int>();
    p.shard.count = j.at("shards").get<int>();
    if (p.shard.count < 1 || p.shard.count > kMaxShards || p.shard.index < 0 ||
        p.shard.index >= p.shard.count)
      return InvalidArgumentError(path + ": 'shard' " + ShardText(p.shard.index, p.shard.count) +
                                  " is no shard I/N with 0 <= I < N");
    json run = {{"shards", p.shard.count},
                {"experiment", j.at("experiment")},
                {"posecast", j.at("posecast")}};
    json keys = json::array();
    for (const json& f : j.at("files")) {
      FeatureShardFile s;
      s.file = f.at("file").get<std::string>();
      s.key = f.at("key").get<std::string>();
      s.part_file = f.at("part_file").get<std::string>();
      s.part_key = f.at("part_key").get<std::string>();
      s.frames = f.at("frames").get<int64_t>();
      s.first = f.at("first").get<int64_t>();
      s.end = f.at("end").get<int64_t>();
      for (const std::string* name : {&s.file, &s.part_file})
        if (name->empty() || name->find('/') != std::string::npos || *name == "." || *name == "..")
          return InvalidArgumentError(path + ": '" + *name + "' is no cache file name");
      // the slice must be the partition's
      if (s.frames < 0 || s.first != s.frames * p.shard.index / p.shard.count ||
          s.end != s.frames * (p.shard.index + 1) / p.shard.count)
        return InvalidArgumentError(path + ": the slice of " + s.file + " is not shard " +
                                    ShardText(p.shard.index, p.shard.count) + "'s");
      keys.push_back({s.file, s.key, s.frames});
      p.files.push_back(std::move(s));
    }
    run["files"] = keys;
    p.run = std::move(run);
  } catch (const std::exception& e) {
    return InvalidArgumentError(path + ": malformed manifest (" + std::string(e.what()) + ")");
  }
  return p;
}

}  // namespace

StatusOr<std::string> ShardPartFormat(const std::string& part) {
  POSECAST_ASSIGN_OR_RETURN(json j, ReadManifest(part));
  return j["format"].get<std::string>();
}

StatusOr<FeatureShardReport> ExtractExperimentShard(Simulation& simulation,
                                                    const ExperimentOptions& options, Shard shard) {
  POSECAST_RETURN_IF_ERROR(PrepareExperiment(options));
  POSECAST_ASSIGN_OR_RETURN(const ExperimentInfo* e, FindExperiment(options.experiment));
  if (e->plan == nullptr)
    return InvalidArgumentError("experiment '" + options.experiment +
                                "' has no extraction plan, so it cannot be sharded");
  POSECAST_ASSIGN_OR_RETURN(std::vector<ExtractionJob> jobs, e->plan(simulation, options));
  // an earlier manifest says the part was complete: it is not while the shard runs again
  const fs::path manifest = fs::path(options.out_dir) / kShardManifestFile;
  std::error_code ec;
  fs::remove(manifest, ec);
  ExtractionOptions eo = options.Extraction();
  eo.shard = shard;
  FeatureShardReport report;
  json files = json::array();
  for (const ExtractionJob& job : jobs) {
    std::unique_ptr<Simulation> owned;
    Simulation* sim = &simulation;
    if (job.scenario) {
      SimulationOptions so;
      so.seed = simulation.seed();
      so.threads = options.threads;
      StatusOr<std::unique_ptr<Simulation>> made = Simulation::Create(*job.scenario, so);
      if (!made.ok()) return made.status().WithContext(job.name);
      owned = std::move(made).value();
      sim = owned.get();
    }
    if (options.log) options.log("extracting " + job.name);
    ExtractionReport rep;
    StatusOr<std::vector<TrainingSet>> sets = ExtractScenarioFeatures(*sim, job.features, eo, &rep);
    if (!sets.ok()) return sets.status().WithContext(job.name);
    ++report.jobs;
    report.frames += rep.frames;
    report.frames_rendered += rep.frames_rendered;
    // the job's frames, once for all its features
    if (!rep.shard_files.empty()) report.frames_total += rep.shard_files.front().frames;
    for (const FeatureShardFile& f : rep.shard_files) files.push_back(FileJson(f));
    report.files.insert(report.files.end(), rep.cache_files.begin(), rep.cache_files.end());
  }
  const json j = {{"format", kFeatureShardFormat},
                  {"version", 1},
                  {"shard", shard.index},
                  {"shards", shard.count},
                  {"experiment", e->name},
                  {"scenario_name", simulation.scenario().name},
                  {"seed", simulation.seed()},
                  {"posecast", PosecastVersion()},
                  {"files", files}};
  POSECAST_RETURN_IF_ERROR(AtomicFile::WriteAll(manifest.string(), j.dump(2) + "\n"));
  return report;
}

StatusOr<FeatureMergeReport> MergeFeatureShards(const std::vector<std::string>& parts,
                                                const std::string& out_dir) {
  const auto start = std::chrono::steady_clock::now();
  if (parts.empty()) return InvalidArgumentError("no part folders given");
  std::vector<FeaturePart> read;
  std::map<int, size_t> by_index;
  for (const std::string& folder : parts) {
    POSECAST_ASSIGN_OR_RETURN(FeaturePart p, ReadPart(folder));
    if (!read.empty() && p.run != read.front().run)
      return InvalidArgumentError(folder + ": belongs to another extraction than " +
                                  read.front().folder +
                                  " (another experiment, scenario, seed, frame selection, "
                                  "feature, shard count or posecast version)");
    const auto [it, fresh] = by_index.emplace(p.shard.index, read.size());
    if (!fresh)
      return InvalidArgumentError("shard " + ShardText(p.shard.index, p.shard.count) +
                                  " is given twice: " + read[it->second].folder + " and " + folder);
    read.push_back(std::move(p));
  }
  const int count = read.front().shard.count;
  std::set<int> given;
  for (const auto& [index, part] : by_index) given.insert(index);
  POSECAST_RETURN_IF_ERROR(
      CheckEveryShard(given, count, "run posecast evaluate with --shard I/N for each, then merge"));

  MergeFolder folder(out_dir);
  POSECAST_RETURN_IF_ERROR(folder.Create());
  const fs::path cache = fs::path(folder.path()) / "cache";
  FeatureMergeReport report;
  report.shards = count;
  const std::vector<FeatureShardFile>& files = read.front().files;
  for (size_t f = 0; f < files.size(); ++f) {
    // the slices in shard order, end to end
    std::vector<TrainingSet> slices;
    int64_t rows = 0;
    int dimension = 0;
    for (int i = 0; i < count; ++i) {
      const FeaturePart& p = read[by_index[i]];
      const FeatureShardFile& s = p.files[f];
      if (s.first == s.end) continue;  // an empty slice (more shards than frames)
      const std::string path = (fs::path(p.folder) / "cache" / s.part_file).string();
      POSECAST_ASSIGN_OR_RETURN(TrainingSet slice, ReadFeatureCache(path, s.part_key));
      if (static_cast<int64_t>(slice.size()) != s.end - s.first)
        return InvalidArgumentError(path + ": holds " + std::to_string(slice.size()) +
                                    " frames, the manifest says " +
                                    std::to_string(s.end - s.first));
      if (dimension != 0 && slice.dimension() != dimension)
        return InvalidArgumentError(path + ": its features have " +
                                    std::to_string(slice.dimension()) + " values, the others " +
                                    std::to_string(dimension));
      dimension = slice.dimension();
      rows += static_cast<int64_t>(slice.size());
      slices.push_back(std::move(slice));
    }
    if (rows != files[f].frames)
      return InternalError(files[f].file + ": the slices hold " + std::to_string(rows) +
                           " frames, the run " + std::to_string(files[f].frames));
    TrainingSet set;
    set.features.resize(static_cast<Eigen::Index>(rows), dimension);
    Eigen::Index at = 0;
    for (const TrainingSet& s : slices) {
      set.features.middleRows(at, s.features.rows()) = s.features;
      at += s.features.rows();
      set.poses.insert(set.poses.end(), s.poses.begin(), s.poses.end());
      set.meta.insert(set.meta.end(), s.meta.begin(), s.meta.end());
    }
    POSECAST_RETURN_IF_ERROR(
        WriteFeatureCache((cache / files[f].file).string(), files[f].key, set));
    ++report.files;
    report.frames += rows;
  }
  POSECAST_RETURN_IF_ERROR(folder.Commit(true));
  report.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return report;
}

}  // namespace posecast
