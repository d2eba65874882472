#include "posecast/experiments/extraction.h"

#include <algorithm>
#include <filesystem>
#include <memory>

#include "posecast/core/parallel.h"

namespace posecast {
namespace {

namespace fs = std::filesystem;

// the canonical spec of a spec (fails on bad parameters)
StatusOr<FeatureSpec> Canonical(const FeatureSpec& spec) {
  POSECAST_ASSIGN_OR_RETURN(std::unique_ptr<FeatureExtractor> e, MakeFeatureExtractor(spec));
  return e->feature_spec();
}

// extracts every frame of `inputs` with every spec of `todo`; one extractor per worker and spec
Status ExtractBatch(const std::vector<DepthImage>& inputs, const std::vector<FeatureSpec>& specs,
                    const std::vector<int>& todo, int threads,
                    const std::vector<std::string>& names,
                    std::vector<std::vector<Eigen::VectorXf>>* out) {
  const int workers = std::max(1, std::min<int>(threads > 0 ? threads : DefaultThreadCount(),
                                                static_cast<int>(inputs.size())));
  std::vector<Status> status(workers, Status::Ok());
  out->assign(specs.size(), std::vector<Eigen::VectorXf>(inputs.size()));
  ParallelFor(
      workers,
      [&](size_t begin, size_t end) {
        for (size_t w = begin; w < end; ++w) {
          std::vector<std::unique_ptr<FeatureExtractor>> ex(specs.size());
          for (int s : todo) {
            auto e = MakeFeatureExtractor(specs[s]);
            if (!e.ok()) {
              status[w] = e.status();
              return;
            }
            ex[s] = std::move(e).value();
          }
          for (size_t i = w; i < inputs.size(); i += workers) {
            for (int s : todo) {
              StatusOr<Eigen::VectorXf> f = ex[s]->Extract(inputs[i]);
              if (!f.ok()) {
                status[w] = f.status().WithContext(names[i] + ": feature " + specs[s].ToString());
                return;
              }
              (*out)[s][i] = std::move(f).value();
            }
          }
        }
      },
      workers, 1);
  for (const Status& s : status) POSECAST_RETURN_IF_ERROR(s);
  return Status::Ok();
}

Pose15 ToPose(const std::array<Eigen::Vector3d, kJointCount>& joints) {
  Pose15 p;
  for (int j = 0; j < kJointCount; ++j) p[j] = joints[j];
  return p;
}

// reads the features that have a valid cache file; the rest are left to do
std::vector<int> ReadCached(const std::vector<std::string>& paths,
                            const std::vector<std::string>& keys, size_t frames,
                            std::vector<TrainingSet>* out, ExtractionReport* rep) {
  std::vector<int> todo;
  for (size_t s = 0; s < paths.size(); ++s) {
    if (!paths[s].empty() && fs::exists(paths[s])) {
      StatusOr<TrainingSet> cached = ReadFeatureCache(paths[s], keys[s]);
      if (cached.ok() && cached->size() == frames) {
        (*out)[s] = std::move(cached).value();
        rep->from_cache[s] = true;
        continue;
      }
      rep->notes.push_back(
          "cache " + paths[s] + " not used (" +
          (cached.ok() ? std::string("frame count differs") : cached.status().message()) +
          "): recomputed");
    }
    todo.push_back(static_cast<int>(s));
  }
  return todo;
}

FrameMetadata SimulatedMeta(const Simulation& simulation, const SequenceSpec& seq, int frame,
                            const SimulatedFrame& sf) {
  FrameMetadata m;
  m.sequence = seq.name;
  m.frame = frame;
  m.action = seq.action;
  m.body = simulation.scenario().bodies[seq.body].name;
  m.clip = fs::path(simulation.scenario().clips[seq.clip].file).stem().string();
  m.occluded_fraction = sf.occluded_fraction;
  m.occlusion_target = sf.occlusion_target;
  m.joint_occlusion = sf.joint_occlusion;
  return m;
}

}  // namespace

std::vector<int> SelectedFrames(int frame_count, const FrameSelection& s) {
  std::vector<int> out;
  for (int f = 0; f < frame_count; f += std::max(1, s.every)) {
    if (s.max_per_sequence > 0 && static_cast<int>(out.size()) >= s.max_per_sequence) break;
    out.push_back(f);
  }
  return out;
}

StatusOr<std::vector<TrainingSet>> ExtractScenarioFeatures(Simulation& simulation,
                                                           const std::vector<FeatureSpec>& features,
                                                           const ExtractionOptions& options,
                                                           ExtractionReport* report) {
  ExtractionReport local;
  ExtractionReport& rep = report ? *report : local;
  rep = ExtractionReport{};
  const size_t nf = features.size();
  if (nf == 0) return InvalidArgumentError("no feature to extract");
  if (options.selection.every < 1)
    return InvalidArgumentError("frame selection 'every' must be >= 1, got " +
                                std::to_string(options.selection.every));
  if (options.shard && options.cache_dir.empty())
    return InvalidArgumentError("a sharded extraction needs a cache folder to write its part");
  // the frames, in sequence then frame order; a shard's slice of them
  std::vector<std::pair<int, int>> frames;
  const std::vector<SequenceSpec>& seqs = simulation.sequences();
  for (size_t q = 0; q < seqs.size(); ++q) {
    for (int f : SelectedFrames(seqs[q].frame_count, options.selection))
      frames.emplace_back(static_cast<int>(q), f);
  }
  const int64_t all_frames = static_cast<int64_t>(frames.size());
  int64_t slice_first = 0, slice_end = all_frames;
  if (options.shard) {
    // the partition of generate, over the selected frames
    const int count = options.shard->count;
    slice_first = all_frames * options.shard->index / count;
    slice_end = all_frames * (options.shard->index + 1) / count;
    frames.erase(frames.begin() + slice_end, frames.end());
    frames.erase(frames.begin(), frames.begin() + slice_first);
  }
  rep.frames = static_cast<int64_t>(frames.size());

  std::vector<FeatureSpec> specs(nf);
  std::vector<std::string> keys(nf), paths(nf);
  for (size_t s = 0; s < nf; ++s) {
    POSECAST_ASSIGN_OR_RETURN(specs[s], Canonical(features[s]));
    keys[s] = FeatureCacheKey(simulation.scenario(), simulation.seed(), options.selection,
                              specs[s].ToString());
    if (options.shard) {
      FeatureShardFile f;
      f.key = keys[s];
      f.file = fs::path(FeatureCachePath("", specs[s], keys[s])).filename().string();
      keys[s] += "|shard=" + std::to_string(options.shard->index) + "/" +
                 std::to_string(options.shard->count);
      f.part_key = keys[s];
      f.part_file = fs::path(FeatureCachePath("", specs[s], keys[s])).filename().string();
      f.frames = all_frames;
      f.first = slice_first;
      f.end = slice_end;
      rep.shard_files.push_back(f);
    }
    if (!options.cache_dir.empty())
      paths[s] = FeatureCachePath(options.cache_dir, specs[s], keys[s]);
  }
  rep.cache_files = paths;
  rep.from_cache.assign(nf, false);

  std::vector<TrainingSet> out(nf);
  const std::vector<int> todo = ReadCached(paths, keys, frames.size(), &out, &rep);
  if (todo.empty()) return out;

  std::vector<Pose15> poses;
  std::vector<FrameMetadata> meta;
  std::vector<std::vector<float>> rows_flat(nf);
  std::vector<int> dims(nf, 0);
  const size_t batch = 32;
  for (size_t b = 0; b < frames.size(); b += batch) {
    const size_t e = std::min(frames.size(), b + batch);
    std::vector<DepthImage> inputs;
    std::vector<std::string> names;
    for (size_t i = b; i < e; ++i) {
      const auto [q, f] = frames[i];
      POSECAST_ASSIGN_OR_RETURN(SimulatedFrame sf, simulation.RenderFrame(q, f));
      inputs.push_back(ToDepthImage(sf));
      names.push_back("sequence '" + seqs[q].name + "' frame " + std::to_string(f));
      poses.push_back(ToPose(sf.joints_camera));
      meta.push_back(SimulatedMeta(simulation, seqs[q], f, sf));
      ++rep.frames_rendered;
    }
    std::vector<std::vector<Eigen::VectorXf>> feats;
    POSECAST_RETURN_IF_ERROR(ExtractBatch(inputs, specs, todo, options.threads, names, &feats));
    for (int s : todo)
      for (const Eigen::VectorXf& v : feats[s]) {
        dims[s] = static_cast<int>(v.size());
        rows_flat[s].insert(rows_flat[s].end(), v.data(), v.data() + v.size());
      }
    if (options.progress) options.progress(static_cast<int64_t>(e), rep.frames);
  }
  for (int s : todo) {
    TrainingSet& set = out[s];
    set.features = Eigen::Map<const FeatureMatrix>(
        rows_flat[s].data(), static_cast<Eigen::Index>(frames.size()), dims[s]);
    set.poses = poses;
    set.meta = meta;
    if (!paths[s].empty()) POSECAST_RETURN_IF_ERROR(WriteFeatureCache(paths[s], keys[s], set));
  }
  return out;
}

StatusOr<TrainingSet> ExtractDatasetFeatures(const Dataset& dataset, const FeatureSpec& feature,
                                             const ExtractionOptions& options) {
  std::vector<DepthImage> inputs;
  std::vector<std::string> names;
  TrainingSet set;
  const std::vector<DatasetSequence>& seqs = dataset.sequences();
  for (size_t q = 0; q < seqs.size(); ++q) {
    const DatasetSequence& t = seqs[q];
    for (int i : SelectedFrames(static_cast<int>(t.frames.size()), options.selection)) {
      const int frame = t.frames[i];
      POSECAST_ASSIGN_OR_RETURN(DepthImage in, dataset.ReadFrame(static_cast<int>(q), frame));
      inputs.push_back(std::move(in));
      names.push_back(t.name + " frame " + std::to_string(frame));
      Pose15 p;
      for (int j = 0; j < kJointCount; ++j) {
        if (!t.camera_valid[i][j])
          return InvalidArgumentError(t.joints_csv + ": frame " + std::to_string(frame) +
                                      " joint '" + std::string(kJointNames[j]) +
                                      "' has no ground truth");
        p[j] = t.camera[i][j];
      }
      set.poses.push_back(p);
      FrameMetadata m;
      m.sequence = t.name;
      m.frame = frame;
      m.action = t.action;
      m.body = t.name.substr(0, t.name.find('_'));
      m.clip = t.name;
      set.meta.push_back(m);
    }
  }
  if (inputs.empty()) return InvalidArgumentError(dataset.root() + ": no frames selected");
  POSECAST_ASSIGN_OR_RETURN(FeatureSpec spec, Canonical(feature));
  std::vector<std::vector<Eigen::VectorXf>> feats;
  POSECAST_RETURN_IF_ERROR(ExtractBatch(inputs, {spec}, {0}, options.threads, names, &feats));
  set.features.resize(static_cast<Eigen::Index>(inputs.size()), feats[0][0].size());
  for (size_t i = 0; i < inputs.size(); ++i) set.features.row(i) = feats[0][i].transpose();
  return set;
}

}  // namespace posecast
