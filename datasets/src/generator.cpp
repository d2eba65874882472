#include "posecast/datasets/generator.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <future>
#include <map>
#include <optional>
#include <tuple>

#include "durable.h"
#include "posecast/core/atomic_file.h"
#include "posecast/core/data_paths.h"
#include "posecast/datasets/dataset_writer.h"
#include "posecast/datasets/itop_writer.h"
#include "posecast/renderer/preview.h"
#include "shard_manifest.h"
#include "write_pipeline.h"

namespace posecast {
namespace {

// fills `r` from `f`, reusing r's buffers
void ToRecord(const SimulatedFrame& f, FrameRecord* r) {
  r->width = f.depth.width;
  r->height = f.depth.height;
  r->depth_m.assign(f.depth.depth_m.begin(), f.depth.depth_m.end());
  r->labels.assign(f.depth.body_part.begin(), f.depth.body_part.end());
  r->camera = f.camera;
  r->joints_world = f.joints_world;
  r->joint_occlusion = f.joint_occlusion;
  r->joint_part_occluded = f.joint_part_occluded;
  r->occluded_fraction = f.occluded_fraction;
  r->occlusion_target = f.occlusion_target;
  r->occluder_kind = f.occluder_kind;
  r->occlusion_mask.assign(f.occlusion_mask.begin(), f.occlusion_mask.end());
  r->amodal_labels.assign(f.amodal_part.begin(), f.amodal_part.end());
  r->part_pixels = f.part_pixels;
  r->part_occluded = f.part_occluded;
  r->time_s = f.time_s;
}

std::map<std::string, std::string> NoiseRecord(const Scenario& scenario, const SensorPreset& p) {
  std::map<std::string, std::string> noise;
  noise["enabled"] = scenario.noise.enabled ? "true" : "false";
  for (const auto& [key, v] : scenario.noise.effects) noise[key] = v.value;
  auto b = [](bool x) { return std::string(x ? "true" : "false"); };
  auto d = [](double x) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.9g", x);
    return std::string(buf);
  };
  // the parameters in force after the preset and the scenario, for whoever reads the dataset
  noise["preset.axial"] = b(p.noise.axial);
  noise["preset.sigma_ref_m"] = d(p.noise.sigma_ref_m);
  noise["preset.reference_range_m"] = d(p.noise.reference_range_m);
  noise["preset.mixed_pixels"] = b(p.noise.mixed_pixels);
  noise["preset.subsamples"] = std::to_string(p.noise.subsamples);
  noise["preset.dropout"] = b(p.noise.dropout);
  noise["preset.dropout_amplitude"] = d(p.noise.dropout_amplitude);
  noise["preset.phase_wrapping"] = b(p.noise.phase_wrapping);
  noise["preset.unambiguous_range_m"] = d(p.UnambiguousRange());
  noise["preset.range_limits"] = b(p.noise.range_limits);
  noise["preset.min_range_m"] = d(p.min_range_m);
  noise["preset.max_range_m"] = d(p.max_range_m);
  noise["preset.quantisation"] = b(p.noise.quantisation);
  noise["preset.depth_step_m"] = d(p.depth_step_m);
  noise["preset.wiggling"] = b(p.noise.wiggling);
  noise["preset.wiggling_amplitude_m"] = d(p.noise.wiggling_amplitude_m);
  noise["preset.outliers"] = b(p.noise.outliers);
  noise["preset.outlier_probability"] = d(p.noise.outlier_probability);
  return noise;
}

std::string FrameName(int frame) {
  char buf[16];
  std::snprintf(buf, sizeof buf, "%06d", frame);
  return buf;
}

}  // namespace

bool OcclusionOutputsOn(const Scenario& scenario) {
  return scenario.outputs.occlusion_png.value_or(!scenario.occluders.empty() ||
                                                 scenario.random_occluders.has_value() ||
                                                 scenario.occlusion.has_value());
}

Status FrameSource::RenderInto(int sequence, int frame, SimulatedFrame* out) {
  POSECAST_ASSIGN_OR_RETURN(*out, Render(sequence, frame));
  return Status::Ok();
}

StatusOr<RgbImage> FramePreview(const SimulatedFrame& f) {
  const int w = f.depth.width, h = f.depth.height;
  // near and far of the colour map: the 2nd and 98th percentiles of the valid depths, so that
  // outliers do not flatten the person's relief
  std::vector<float> valid;
  for (size_t i = 0; i < f.depth.pixel_count(); ++i)
    if (f.depth.valid[i]) valid.push_back(f.depth.depth_m[i]);
  double lo = 0.5, hi = 5.0;
  if (valid.size() > 10) {
    std::sort(valid.begin(), valid.end());
    lo = valid[valid.size() / 50];
    hi = valid[valid.size() - 1 - valid.size() / 50];
    if (!(hi > lo + 0.05)) hi = lo + 0.05;
  }
  const int scale = std::max(1, 432 / std::max(1, h));
  POSECAST_ASSIGN_OR_RETURN(RgbImage depth, DepthPreview(w, h, f.depth.depth_m, lo, hi, scale));
  POSECAST_ASSIGN_OR_RETURN(RgbImage parts, BodyPartPreview(w, h, PreviewLabels(f.ideal), scale));
  std::vector<Eigen::Vector3d> joints(f.joints_world.begin(), f.joints_world.end());
  // an observer beside and above the sensor, looking at the person's hips
  const Eigen::Vector3d target = f.joints_world[static_cast<int>(Joint::kHipCentre)];
  const Eigen::Vector3d from_sensor = f.camera.pose.centre - target;
  const double azimuth = std::atan2(-from_sensor.x(), -from_sensor.y()) * 180.0 / M_PI;
  const Camera observer =
      OrbitObserver(target, 4.0, azimuth + 55.0, 20.0, depth.height * 4 / 3, depth.height);
  PointCloudViewOptions view;
  view.near_m = lo;
  view.far_m = hi;
  POSECAST_ASSIGN_OR_RETURN(
      RgbImage cloud, PointCloudView(w, h, f.depth.depth_m, f.camera, joints, observer, view));
  return Montage({depth, parts, cloud});
}

StatusOr<GenerateReport> Generate(Simulation& simulation, const GenerateOptions& options) {
  SimulationFrameSource source(simulation);
  return Generate(source, options);
}

namespace {

namespace fs = std::filesystem;

// The camera of sequence s's ITOP frames: the sensor's, or ITOP's when the scenario resamples.
ItopCamera ItopCameraOf(const FrameSource& source, int s) {
  const SensorPreset& preset = source.preset(s);
  ItopCamera c;
  c.sensor = preset.name;
  c.intrinsics = preset.intrinsics;
  if (source.scenario().outputs.itop_resample) {
    c.intrinsics = ItopIntrinsics();
    c.resampled_from = preset.name;
  }
  return c;
}

// what puts two sequences in one ITOP pair: the same camera and sensor
using ItopKey = std::tuple<int, int, double, double, double, double, std::string>;
ItopKey KeyOf(const ItopCamera& c) {
  const CameraIntrinsics& k = c.intrinsics;
  return {k.width, k.height, k.fx, k.fy, k.cx, k.cy, c.sensor};
}

// the run's ITOP pairs: one per camera (and sensor), opened on first use, closed at the end
class ItopPairs {
 public:
  ItopPairs(const FrameSource& source, std::string out_dir, bool fsync)
      : out_dir_(std::move(out_dir)), fsync_(fsync) {
    // every pair's name, from all the run's sequences, so that a shard names them as the run
    // does: the scenario's name, then the size when the run has several pairs, then the sensor
    // and a count when sizes repeat
    std::vector<ItopKey> keys;
    for (size_t s = 0; s < source.sequences().size(); ++s) {
      const ItopKey key = KeyOf(ItopCameraOf(source, static_cast<int>(s)));
      if (std::find(keys.begin(), keys.end(), key) == keys.end()) keys.push_back(key);
    }
    const std::string& name = source.scenario().name;
    std::map<std::string, int> uses;
    std::vector<std::string> suffixes(keys.size());
    for (int pass = 0; pass < 3; ++pass) {
      uses.clear();
      for (size_t i = 0; i < keys.size(); ++i) {
        const auto& [w, h, fx, fy, cx, cy, sensor] = keys[i];
        if (keys.size() == 1) break;
        std::string suffix = "_" + std::to_string(w) + "x" + std::to_string(h);
        if (pass >= 1) suffix += "_" + sensor;
        if (pass >= 2) suffix += "_" + std::to_string(uses[suffix]);
        suffixes[i] = suffix;
        ++uses[suffix];
      }
      bool unique = true;
      for (const auto& [suffix, n] : uses) unique = unique && n == 1;
      if (unique) break;
    }
    for (size_t i = 0; i < keys.size(); ++i) names_[keys[i]] = name + suffixes[i];
  }

  // the pair of sequence s's frames
  StatusOr<ItopWriter*> For(const FrameSource& source, int s) {
    const ItopCamera camera = ItopCameraOf(source, s);
    const ItopKey key = KeyOf(camera);
    auto it = writers_.find(key);
    if (it != writers_.end()) return it->second.get();
    std::error_code mk;
    fs::create_directories(fs::path(out_dir_) / "itop", mk);
    if (mk) return IoError(out_dir_ + "/itop: cannot create folder: " + mk.message());
    ItopWriterOptions options;
    options.fsync = fsync_;
    options.camera = camera;
    options.resample = !camera.resampled_from.empty();
    POSECAST_ASSIGN_OR_RETURN(
        std::unique_ptr<ItopWriter> wr,
        ItopWriter::Create((fs::path(out_dir_) / "itop").string(), names_.at(key),
                           camera.intrinsics.width, camera.intrinsics.height, options));
    ItopWriter* raw = wr.get();
    writers_.emplace(key, std::move(wr));
    return raw;
  }

  Status CloseAll() {
    for (auto& [size, w] : writers_) POSECAST_RETURN_IF_ERROR(w->Close());
    return Status::Ok();
  }
  // the pairs opened, for a shard's manifest
  std::vector<ShardManifest::ItopFile> Files() const {
    std::vector<ShardManifest::ItopFile> files;
    for (const auto& [key, w] : writers_) {
      std::string stem = fs::path(w->depth_path()).filename().string();
      stem.resize(stem.size() - std::string("_depth_map.h5").size());
      files.push_back({stem, std::get<0>(key), std::get<1>(key), w->frame_count()});
    }
    return files;
  }
  bool empty() const { return writers_.empty(); }

 private:
  std::string out_dir_;
  bool fsync_ = true;
  std::map<ItopKey, std::string> names_;
  std::map<ItopKey, std::unique_ptr<ItopWriter>> writers_;
};

// the scenario text's hash, and the seed when it is not the scenario's
std::string RunHash(const FrameSource& source) {
  const Scenario& scenario = source.scenario();
  return scenario.text_hash +
         (source.seed() == scenario.seed ? "" : "-seed" + std::to_string(source.seed()));
}

SequenceInfo InfoOf(const FrameSource& source, int s) {
  const Scenario& scenario = source.scenario();
  const SequenceSpec& spec = source.sequences()[s];
  const SensorPreset& preset = source.preset(s);
  SequenceInfo info;
  info.scenario_name = scenario.name;
  info.scenario_hash = RunHash(source);
  info.seed = source.seed();
  info.sequence_name = spec.name;
  info.sensor_preset = preset.name;
  info.action = spec.action;
  info.noise = NoiseRecord(scenario, preset);
  info.occlusion = scenario.occlusion;
  return info;
}

SequenceWriterOptions WriterOptionsOf(const Scenario& scenario, const GenerateOptions& options) {
  const ScenarioOutputs& outputs = scenario.outputs;
  SequenceWriterOptions wo;
  wo.occlusion_png = OcclusionOutputsOn(scenario);
  wo.depth_png = outputs.depth_png;
  wo.labels_png = outputs.labels_png;
  wo.cloud_pcd = outputs.cloud_pcd;
  wo.joints_csv = outputs.joints_csv;
  wo.camera_json = outputs.camera_json;
  wo.meta_json = outputs.meta_json;
  wo.force = options.force;
  wo.png = options.png;
  wo.fsync = options.fsync;
  return wo;
}

// writes the preview of frame f with `png` (the dataset's PNG settings: at libpng's level 6
// with adaptive filters a montage took longer to compress than to draw)
Status WritePreview(const SimulatedFrame& frame, const std::string& folder, int f,
                    PngEncoder* png) {
  POSECAST_ASSIGN_OR_RETURN(RgbImage preview, FramePreview(frame));
  std::error_code ec;
  fs::create_directories(fs::path(folder) / "previews", ec);
  const std::string path = (fs::path(folder) / "previews" / (FrameName(f) + ".png")).string();
  POSECAST_RETURN_IF_ERROR(
      png->EncodeRgb8(preview.width, preview.height, preview.rgb).WithContext(path));
  return png->WriteFile(path);
}

// What the writer does with the jobs of a run, in order, on one thread: open each sequence's
// ITOP pair, write frames into the folder and the pair, write previews, finish sequences.
class FrameSink {
 public:
  FrameSink(const FrameSource& source, const GenerateOptions& options, int64_t total)
      : source_(source),
        options_(options),
        itop_(source, options.out_dir, options.fsync),
        total_(total) {
    preview_every_ = options.preview_every > 0 ? options.preview_every
                                               : (source.scenario().outputs.previews ? 25 : 0);
    // Generate() has checked the options
    png_.emplace(std::move(PngEncoder::Create(options.png)).value());
  }

  Status Run(WriteJob& job) {
    switch (job.kind) {
      case WriteJob::Kind::kBegin: return Begin(job);
      case WriteJob::Kind::kFrame: return Frame(job);
      case WriteJob::Kind::kFinish: return FinishSequence();
    }
    return Status::Ok();
  }

  // after the last job, on the thread that ran them (or after it stopped)
  Status Close() {
    return Timed(&times_.finish_s, [&]() -> Status {
      POSECAST_RETURN_IF_ERROR(WaitForFinisher());
      POSECAST_RETURN_IF_ERROR(itop_.CloseAll());
      // the ITOP writers sync their folder; this syncs the entries of new sequence folders
      return options_.fsync ? FsyncPath(options_.out_dir) : Status::Ok();
    });
  }

  const GenerateTimes& times() const { return times_; }
  std::vector<ShardManifest::ItopFile> itop_files() const { return itop_.Files(); }
  const OcclusionSummary& occlusion() const { return occlusion_; }
  int64_t frames_written() const { return frames_written_; }
  int64_t previews() const { return previews_; }

 private:
  template <class F>
  static Status Timed(double* seconds, F&& f) {
    const auto t0 = std::chrono::steady_clock::now();
    Status status = f();
    *seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return status;
  }

  // The sequence's previews are written by now, so Finish() syncs them with its frames. With a
  // writer thread, Finish() (mostly the wait for the disk) runs on a thread of its own while the
  // next sequence is written; one at a time, and its error fails the run at the next finish or
  // at Close(). The files are the same either way: Finish() touches only its own folder.
  Status FinishSequence() {
    // every frame of the sequence, resumed ones included, is in its journal
    for (const FrameOcclusion& f : writer_->FrameOcclusions()) occlusion_.Add(f);
    if (options_.writer_threads == 0) {
      return Timed(&times_.finish_s, [&] { return writer_->Finish(); });
    }
    POSECAST_RETURN_IF_ERROR(Timed(&times_.finish_s, [&] { return WaitForFinisher(); }));
    finishing_ = std::move(writer_);
    finisher_ = std::async(std::launch::async, [w = finishing_.get()] { return w->Finish(); });
    return Status::Ok();
  }

  Status WaitForFinisher() {
    if (!finisher_.valid()) return Status::Ok();
    Status status = Status::Ok();
    try {
      status = finisher_.get();
    } catch (const std::exception& e) {
      status = InternalError(finishing_->folder() + ": finishing failed: " + e.what());
    }
    finishing_.reset();
    return status;
  }

  Status Begin(WriteJob& job) {
    writer_ = std::move(job.writer);
    itop_writer_ = nullptr;
    done_ += job.skipped;
    if (!source_.scenario().outputs.itop_h5) return Status::Ok();
    return Timed(&times_.itop_s, [&]() -> Status {
      POSECAST_ASSIGN_OR_RETURN(itop_writer_, itop_.For(source_, job.sequence));
      // the person of the ids: the sequence's body
      const SequenceSpec& spec = source_.sequences()[job.sequence];
      return itop_writer_->SetSubjectId(spec.body).WithContext("sequence " + spec.name +
                                                               ": its body's ITOP person number");
    });
  }

  Status Frame(WriteJob& job) {
    const SimulatedFrame& frame = *job.data;
    // the record's buffers are kept from frame to frame
    FrameRecord& r = record_;
    ToRecord(frame, &r);
    if (job.write_files) {
      // the preview before the frame: once progress.json counts the frame, a resumed run skips
      // it, so a kill between the two must not lose the preview
      if (preview_every_ > 0 && job.frame % preview_every_ == 0) {
        POSECAST_RETURN_IF_ERROR(Timed(&times_.preview_s, [&] {
          return WritePreview(frame, writer_->folder(), job.frame, &*png_);
        }));
        ++previews_;
      }
      POSECAST_RETURN_IF_ERROR(Timed(&times_.write_s, [&] { return writer_->WriteFrame(r); }));
      ++frames_written_;
    }
    if (itop_writer_) {
      POSECAST_RETURN_IF_ERROR(Timed(&times_.itop_s, [&] { return itop_writer_->Append(r); }));
    }
    ++done_;
    if (options_.progress) options_.progress(done_, total_);
    return Status::Ok();
  }

  const FrameSource& source_;
  const GenerateOptions& options_;
  ItopPairs itop_;
  int64_t total_ = 0, done_ = 0, frames_written_ = 0, previews_ = 0;
  int preview_every_ = 0;
  std::unique_ptr<SequenceWriter> writer_;
  // the sequence being finished, and its finisher (declared after it: destroyed, and so waited
  // for, first)
  std::unique_ptr<SequenceWriter> finishing_;
  std::future<Status> finisher_;
  std::optional<PngEncoder> png_;  // of the previews
  ItopWriter* itop_writer_ = nullptr;
  FrameRecord record_;
  GenerateTimes times_;
  OcclusionSummary occlusion_;
};

// A shard's part folder: a manifest left by an earlier run of the folder must be of the same
// shard of the same run (or --force); it is removed, as the part is incomplete until the end.
Status StartShard(const FrameSource& source, const std::vector<int>& frames,
                  const GenerateOptions& options) {
  const fs::path path = fs::path(options.out_dir) / kShardManifestFile;
  std::error_code ec;
  if (!fs::exists(path, ec)) return Status::Ok();
  StatusOr<ShardManifest> old = ShardManifest::Read(options.out_dir);
  const Shard& shard = *options.shard;
  if (!options.force) {
    if (!old.ok()) return old.status();
    std::vector<std::pair<std::string, int>> sequences;
    for (size_t s = 0; s < frames.size(); ++s)
      sequences.emplace_back(source.sequences()[s].name, frames[s]);
    if (old->shard.index != shard.index || old->shard.count != shard.count ||
        old->scenario_hash != RunHash(source) || old->sequences != sequences) {
      return InvalidArgumentError(
          path.string() + ": the folder holds shard " + std::to_string(old->shard.index) + "/" +
          std::to_string(old->shard.count) + " of scenario hash " + old->scenario_hash +
          ", this run is shard " + std::to_string(shard.index) + "/" + std::to_string(shard.count) +
          " of " + RunHash(source) +
          " (give each shard its own folder, or use --force to overwrite)");
    }
  }
  fs::remove(path, ec);
  if (ec) return IoError(path.string() + ": cannot remove (" + ec.message() + ")");
  return Status::Ok();
}

Status FinishShard(const FrameSource& source, const std::vector<int>& frames,
                   const GenerateOptions& options, const GenerateReport& report,
                   std::vector<ShardManifest::ItopFile> itop) {
  const Scenario& scenario = source.scenario();
  ShardManifest m;
  m.shard = *options.shard;
  m.scenario_name = scenario.name;
  m.scenario_hash = RunHash(source);
  m.seed = source.seed();
  m.posecast_version = PosecastVersion();
  for (size_t s = 0; s < frames.size(); ++s)
    m.sequences.emplace_back(source.sequences()[s].name, frames[s]);
  m.ranges = report.ranges;
  m.outputs = WriterOptionsOf(scenario, options);
  m.itop_h5 = scenario.outputs.itop_h5;
  m.occlusion_summary = OcclusionOutputsOn(scenario);
  m.itop = std::move(itop);
  return WriteAllDurably((fs::path(options.out_dir) / kShardManifestFile).string(), m.ToJson(),
                         options.fsync);
}

double Seconds(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

StatusOr<GenerateReport> Generate(FrameSource& source, const GenerateOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  if (options.out_dir.empty()) return InvalidArgumentError("'--out' must name a folder");
  if (options.writer_threads < 0 || options.writer_threads > 1) {
    return InvalidArgumentError("'writer_threads' must be 0 (serial) or 1, got " +
                                std::to_string(options.writer_threads));
  }
  if (options.queue_frames < 1) {
    return InvalidArgumentError("'queue_frames' must be at least 1, got " +
                                std::to_string(options.queue_frames));
  }
  POSECAST_RETURN_IF_ERROR(PngEncoder::Create(options.png).status());
  std::error_code ec;
  fs::create_directories(options.out_dir, ec);
  if (ec) return IoError(options.out_dir + ": cannot create folder: " + ec.message());
  // the run's own files (occlusion summary, a shard's manifest) an interrupted run was writing
  RemoveStaleTemporaries(options.out_dir);
  const Scenario& scenario = source.scenario();
  const std::vector<SequenceSpec>& sequences = source.sequences();

  std::vector<int> frames(sequences.size());
  for (size_t s = 0; s < sequences.size(); ++s) {
    frames[s] = sequences[s].frame_count;
    if (options.frames) frames[s] = std::min(frames[s], *options.frames);
  }
  // the whole run, or the shard's part of it
  GenerateReport report;
  if (options.shard) {
    report.ranges = ShardRanges(frames, *options.shard);
    POSECAST_RETURN_IF_ERROR(StartShard(source, frames, options));
  } else {
    for (size_t s = 0; s < sequences.size(); ++s)
      report.ranges.push_back({static_cast<int>(s), 0, frames[s]});
  }
  int64_t total = 0;
  for (const ShardRange& r : report.ranges) total += r.frames();
  report.sequences = static_cast<int>(report.ranges.size());
  int64_t done = 0;
  double occluded_sum = 0;
  GenerateTimes& times = report.times;
  FrameSink sink(source, options, total);
  // declared after the sink: destroyed (and its thread joined) first
  WritePipeline pipeline(options.writer_threads, options.queue_frames,
                         [&sink](WriteJob& job) { return sink.Run(job); });
  // renders sequence after sequence into the pipeline; the first error of either side ends it
  auto render_all = [&]() -> Status {
    for (const ShardRange& range : report.ranges) {
      const int seq = range.sequence;
      const std::string folder = (fs::path(options.out_dir) / sequences[seq].name).string();
      SequenceWriterOptions wo = WriterOptionsOf(scenario, options);
      wo.first_frame = range.first;
      POSECAST_ASSIGN_OR_RETURN(std::unique_ptr<SequenceWriter> writer,
                                SequenceWriter::Open(folder, InfoOf(source, seq), wo));
      const int resume_from = std::min(range.first + writer->frames_done(), range.end);
      report.frames_resumed += resume_from - range.first;
      // frames on disk are skipped unless the ITOP pair needs them again
      const int first = scenario.outputs.itop_h5 ? range.first : resume_from;
      done += first - range.first;
      WriteJob begin;
      begin.kind = WriteJob::Kind::kBegin;
      begin.sequence = seq;
      begin.writer = std::move(writer);
      begin.skipped = first - range.first;
      POSECAST_RETURN_IF_ERROR(pipeline.Submit(std::move(begin)));
      for (int f = first; f < range.end; ++f) {
        SimulatedFrame* slot = pipeline.Acquire(&times.wait_s);
        if (slot == nullptr) return pipeline.Finish();
        const auto t0 = std::chrono::steady_clock::now();
        const Status rendered = source.RenderInto(seq, f, slot);
        times.render_s += Seconds(t0);
        WriteJob job;
        job.sequence = seq;
        job.frame = f;
        job.write_files = f >= resume_from;
        job.data = slot;
        if (!rendered.ok()) return rendered;
        occluded_sum += slot->occluded_fraction;
        ++done;
        POSECAST_RETURN_IF_ERROR(pipeline.Submit(std::move(job)));
      }
      WriteJob finish;
      finish.kind = WriteJob::Kind::kFinish;
      finish.sequence = seq;
      POSECAST_RETURN_IF_ERROR(pipeline.Submit(std::move(finish)));
    }
    return Status::Ok();
  };
  const Status rendered = render_all();
  // the frames already rendered are written even when rendering failed, as serially
  const Status written = pipeline.Finish(&times.wait_s);
  POSECAST_RETURN_IF_ERROR(written);
  POSECAST_RETURN_IF_ERROR(rendered);
  POSECAST_RETURN_IF_ERROR(sink.Close());
  if (options.shard) {
    // last: the manifest that says the part is complete
    POSECAST_RETURN_IF_ERROR(FinishShard(source, frames, options, report, sink.itop_files()));
  } else if (OcclusionOutputsOn(scenario)) {
    report.occlusion_summary = (fs::path(options.out_dir) / kOcclusionSummaryFile).string();
    POSECAST_RETURN_IF_ERROR(
        WriteAllDurably(report.occlusion_summary, sink.occlusion().ToJson(), options.fsync));
  }
  report.frames_written = sink.frames_written();
  report.previews = sink.previews();
  const double render_s = times.render_s, wait_s = times.wait_s;
  times = sink.times();
  times.render_s = render_s;
  times.wait_s = wait_s;
  const int64_t rendered_frames =
      done - report.frames_resumed + (scenario.outputs.itop_h5 ? report.frames_resumed : 0);
  report.mean_occluded_fraction = rendered_frames > 0 ? occluded_sum / rendered_frames : 0;
  times.total_s = Seconds(start);
  return report;
}

}  // namespace posecast
