#include "posecast/datasets/generator.h"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <map>

#include "posecast/core/data_paths.h"
#include "posecast/datasets/dataset_writer.h"
#include "posecast/datasets/itop_writer.h"
#include "posecast/renderer/preview.h"

namespace posecast {
namespace {

FrameRecord ToRecord(const SimulatedFrame& f) {
  FrameRecord r;
  r.width = f.depth.width;
  r.height = f.depth.height;
  r.depth_m = f.depth.depth_m;
  r.labels = f.depth.body_part;
  r.camera = f.camera;
  r.joints_world = f.joints_world;
  r.joint_visible = f.joint_visible;
  r.occluded_fraction = f.occluded_fraction;
  r.time_s = f.time_s;
  return r;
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

// the run's ITOP pairs: one per sensor resolution, opened on first use, closed at the end
class ItopPairs {
 public:
  ItopPairs(const FrameSource& source, std::string out_dir) : out_dir_(std::move(out_dir)) {
    name_ = source.scenario().name;
    std::map<std::pair<int, int>, int> resolutions;
    for (size_t s = 0; s < source.sequences().size(); ++s) {
      const CameraIntrinsics& k = source.preset(static_cast<int>(s)).intrinsics;
      resolutions[{k.width, k.height}] = 1;
    }
    resolutions_ = static_cast<int>(resolutions.size());
  }

  StatusOr<ItopWriter*> For(int w, int h) {
    auto it = writers_.find({w, h});
    if (it != writers_.end()) return it->second.get();
    std::error_code mk;
    fs::create_directories(fs::path(out_dir_) / "itop", mk);
    if (mk) return IoError(out_dir_ + "/itop: cannot create folder: " + mk.message());
    std::string name = name_;
    if (resolutions_ > 1) name += "_" + std::to_string(w) + "x" + std::to_string(h);
    POSECAST_ASSIGN_OR_RETURN(
        std::unique_ptr<ItopWriter> wr,
        ItopWriter::Create((fs::path(out_dir_) / "itop").string(), name, w, h));
    ItopWriter* raw = wr.get();
    writers_.emplace(std::make_pair(w, h), std::move(wr));
    return raw;
  }

  Status CloseAll() {
    for (auto& [size, w] : writers_) POSECAST_RETURN_IF_ERROR(w->Close());
    return Status::Ok();
  }
  bool empty() const { return writers_.empty(); }

 private:
  std::string out_dir_, name_;
  int resolutions_ = 0;
  std::map<std::pair<int, int>, std::unique_ptr<ItopWriter>> writers_;
};

SequenceInfo InfoOf(const FrameSource& source, int s) {
  const Scenario& scenario = source.scenario();
  const SequenceSpec& spec = source.sequences()[s];
  const SensorPreset& preset = source.preset(s);
  SequenceInfo info;
  info.scenario_name = scenario.name;
  info.scenario_hash =
      scenario.text_hash +
      (source.seed() == scenario.seed ? "" : "-seed" + std::to_string(source.seed()));
  info.seed = source.seed();
  info.sequence_name = spec.name;
  info.sensor_preset = preset.name;
  info.action = spec.action;
  info.noise = NoiseRecord(scenario, preset);
  return info;
}

SequenceWriterOptions WriterOptionsOf(const ScenarioOutputs& outputs, bool force) {
  SequenceWriterOptions wo;
  wo.depth_png = outputs.depth_png;
  wo.labels_png = outputs.labels_png;
  wo.cloud_pcd = outputs.cloud_pcd;
  wo.joints_csv = outputs.joints_csv;
  wo.camera_json = outputs.camera_json;
  wo.meta_json = outputs.meta_json;
  wo.force = force;
  return wo;
}

Status WritePreview(const SimulatedFrame& frame, const std::string& folder, int f) {
  POSECAST_ASSIGN_OR_RETURN(RgbImage preview, FramePreview(frame));
  std::error_code ec;
  fs::create_directories(fs::path(folder) / "previews", ec);
  return WritePngRgb8((fs::path(folder) / "previews" / (FrameName(f) + ".png")).string(), preview);
}

}  // namespace

StatusOr<GenerateReport> Generate(FrameSource& source, const GenerateOptions& options) {
  if (options.out_dir.empty()) return InvalidArgumentError("'--out' must name a folder");
  std::error_code ec;
  fs::create_directories(options.out_dir, ec);
  if (ec) return IoError(options.out_dir + ": cannot create folder: " + ec.message());
  const Scenario& scenario = source.scenario();
  const std::vector<SequenceSpec>& sequences = source.sequences();

  std::vector<int> frames(sequences.size());
  int64_t total = 0;
  for (size_t s = 0; s < sequences.size(); ++s) {
    frames[s] = sequences[s].frame_count;
    if (options.frames) frames[s] = std::min(frames[s], *options.frames);
    total += frames[s];
  }
  const int preview_every =
      options.preview_every > 0 ? options.preview_every : (scenario.outputs.previews ? 25 : 0);
  ItopPairs itop(source, options.out_dir);

  GenerateReport report;
  report.sequences = static_cast<int>(sequences.size());
  int64_t done = 0;
  double occluded_sum = 0;
  for (size_t s = 0; s < sequences.size(); ++s) {
    const SensorPreset& preset = source.preset(static_cast<int>(s));
    const std::string folder = (fs::path(options.out_dir) / sequences[s].name).string();
    POSECAST_ASSIGN_OR_RETURN(
        std::unique_ptr<SequenceWriter> writer,
        SequenceWriter::Open(folder, InfoOf(source, static_cast<int>(s)),
                             WriterOptionsOf(scenario.outputs, options.force)));
    ItopWriter* itop_writer = nullptr;
    if (scenario.outputs.itop_h5) {
      POSECAST_ASSIGN_OR_RETURN(itop_writer,
                                itop.For(preset.intrinsics.width, preset.intrinsics.height));
    }
    const int resume_from = std::min(writer->frames_done(), frames[s]);
    report.frames_resumed += resume_from;
    // frames on disk are skipped unless the ITOP pair needs them again
    const int first = itop_writer ? 0 : resume_from;
    done += first;
    for (int f = first; f < frames[s]; ++f) {
      POSECAST_ASSIGN_OR_RETURN(SimulatedFrame frame, source.Render(static_cast<int>(s), f));
      const FrameRecord record = ToRecord(frame);
      if (f >= resume_from) {
        POSECAST_RETURN_IF_ERROR(writer->WriteFrame(record));
        ++report.frames_written;
        if (preview_every > 0 && f % preview_every == 0) {
          POSECAST_RETURN_IF_ERROR(WritePreview(frame, folder, f));
          ++report.previews;
        }
      }
      if (itop_writer) POSECAST_RETURN_IF_ERROR(itop_writer->Append(record));
      occluded_sum += frame.occluded_fraction;
      ++done;
      if (options.progress) options.progress(done, total);
    }
    POSECAST_RETURN_IF_ERROR(writer->Finish());
  }
  POSECAST_RETURN_IF_ERROR(itop.CloseAll());
  const int64_t rendered =
      done - report.frames_resumed + (itop.empty() ? 0 : report.frames_resumed);
  report.mean_occluded_fraction = rendered > 0 ? occluded_sum / rendered : 0;
  return report;
}

}  // namespace posecast
