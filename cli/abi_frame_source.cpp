#include "abi_frame_source.h"

#include <cstring>

namespace posecast::cli {

AbiFrameSource::~AbiFrameSource() {
  if (instance_) plugin_->api().destroy(instance_);
}

Status AbiFrameSource::Check(posecast_status status, const char* what) const {
  if (status == POSECAST_OK) return Status::Ok();
  const char* message = instance_ ? plugin_->api().last_error(instance_) : nullptr;
  return Status(StatusCode::kInternal, std::string("plug-in ") + what + ": " +
                                           plugin_->api().status_name(status) + ": " +
                                           (message ? message : ""));
}

StatusOr<std::unique_ptr<AbiFrameSource>> AbiFrameSource::Create(
    std::unique_ptr<LoadedPlugin> plugin, Scenario scenario, const std::string& scenario_path,
    std::optional<uint64_t> seed) {
  std::unique_ptr<AbiFrameSource> source(new AbiFrameSource());
  source->plugin_ = std::move(plugin);
  source->scenario_ = std::move(scenario);
  if (POSECAST_ABI_MINOR_OF(source->plugin_->api().abi_version) < 5)
    return InvalidArgumentError(std::string(source->plugin_->path()) +
                                ": posecast generate needs a plug-in of ABI 1.5 or newer (it "
                                "reports each sequence's sensor and the occlusion ground truth)");
  std::vector<posecast_kv> config;
  const std::string seed_text = seed ? std::to_string(*seed) : "";
  if (!scenario_path.empty()) config.push_back({"scenario", scenario_path.c_str()});
  if (seed) config.push_back({"seed", seed_text.c_str()});
  char error[1024] = {0};
  const posecast_status status = source->plugin_->api().create(
      config.data(), static_cast<uint32_t>(config.size()), &source->instance_, error, sizeof error);
  if (status != POSECAST_OK)
    return InvalidArgumentError(std::string(error[0] ? error : "the plug-in refused the scenario"));
  POSECAST_RETURN_IF_ERROR(source->ReadSequences());
  return source;
}

Status AbiFrameSource::ReadSequences() {
  const posecast_plugin& api = plugin_->api();
  for (const ScenarioSensor& s : scenario_.sensors) {
    POSECAST_ASSIGN_OR_RETURN(SensorPreset preset, ResolveSensorPreset(scenario_, s));
    presets_.push_back(std::move(preset));
  }
  for (int q = 0;; ++q) {
    POSECAST_RETURN_IF_ERROR(Check(api.set_sequence(instance_, q), "set_sequence"));
    posecast_instance_info info;
    std::memset(&info, 0, sizeof info);
    info.struct_size = sizeof info;
    POSECAST_RETURN_IF_ERROR(Check(api.get_info(instance_, &info), "get_info"));
    if (info.sensor_index < 0 || info.sensor_index >= static_cast<int>(presets_.size()) ||
        info.body_index < 0 || info.body_index >= static_cast<int>(scenario_.bodies.size()) ||
        info.clip_index < 0 || info.clip_index >= static_cast<int>(scenario_.clips.size()))
      return InternalError("plug-in get_info: sequence " + std::to_string(q) +
                           " names a body, clip or sensor the scenario does not have");
    const SensorPreset& preset = presets_[info.sensor_index];
    if (std::string(info.sensor_preset ? info.sensor_preset : "") != preset.name ||
        info.width != preset.intrinsics.width || info.height != preset.intrinsics.height)
      return InternalError(
          "plug-in get_info: sequence " + std::to_string(q) + " has preset '" +
          (info.sensor_preset ? info.sensor_preset : "") + "' at " + std::to_string(info.width) +
          " x " + std::to_string(info.height) + ", the scenario resolves '" + preset.name +
          "' at " + std::to_string(preset.intrinsics.width) + " x " +
          std::to_string(preset.intrinsics.height) + " (a plug-in of another posecast build?)");
    SequenceSpec spec;
    spec.name = info.sequence_name ? info.sequence_name : "";
    spec.action = info.action ? info.action : "";
    spec.body = info.body_index;
    spec.clip = info.clip_index;
    spec.sensor = info.sensor_index;
    spec.fps = info.fps;
    spec.frame_count = info.frame_count;
    sequences_.push_back(std::move(spec));
    seed_ = info.seed;
    if (q + 1 >= info.sequence_count) break;
  }
  sequence_ = static_cast<int>(sequences_.size()) - 1;
  return Status::Ok();
}

StatusOr<SimulatedFrame> AbiFrameSource::Render(int sequence, int frame) {
  SimulatedFrame out;
  POSECAST_RETURN_IF_ERROR(RenderInto(sequence, frame, &out));
  return out;
}

Status AbiFrameSource::RenderInto(int sequence, int frame, SimulatedFrame* result) {
  SimulatedFrame& out = *result;
  const posecast_plugin& api = plugin_->api();
  if (sequence != sequence_) {
    POSECAST_RETURN_IF_ERROR(Check(api.set_sequence(instance_, sequence), "set_sequence"));
    sequence_ = sequence;
  }
  POSECAST_RETURN_IF_ERROR(Check(api.set_frame(instance_, frame), "set_frame"));
  posecast_instance_info info;
  std::memset(&info, 0, sizeof info);
  info.struct_size = sizeof info;
  POSECAST_RETURN_IF_ERROR(Check(api.get_info(instance_, &info), "get_info"));
  const size_t n = static_cast<size_t>(info.width) * info.height;
  // the plug-in writes into the frame's own buffers
  DepthFrame& d = out.depth;
  GeometryFrame& g = out.ideal;
  for (auto* v : {&d.depth_m, &d.range_m, &d.amplitude, &g.depth_m}) v->resize(n);
  for (auto* v : {&d.valid, &d.body_part, &d.hit_kind, &g.hit_kind, &g.body_part,
                  &out.occlusion_mask, &out.amodal_part})
    v->resize(n);

  posecast_frame f;
  std::memset(&f, 0, sizeof f);
  f.struct_size = sizeof f;
  f.pixel_capacity = n;
  f.depth_m = d.depth_m.data();
  f.range_m = d.range_m.data();
  f.amplitude = d.amplitude.data();
  f.valid = d.valid.data();
  f.body_part = d.body_part.data();
  f.hit_kind = d.hit_kind.data();
  f.ideal_depth_m = g.depth_m.data();
  f.ideal_hit_kind = g.hit_kind.data();
  f.ideal_body_part = g.body_part.data();
  f.occlusion_mask = out.occlusion_mask.data();  // ABI 1.5
  f.amodal_part = out.amodal_part.data();
  POSECAST_RETURN_IF_ERROR(Check(api.render(instance_, &f), "render"));

  out.sequence = f.sequence;
  out.frame = f.frame;
  out.time_s = f.time_s;
  CameraIntrinsics& k = out.camera.intrinsics;
  k.width = info.width;
  k.height = info.height;
  k.fx = info.fx;
  k.fy = info.fy;
  k.cx = info.cx;
  k.cy = info.cy;
  k.skew = info.skew;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) out.camera.pose.R(r, c) = f.camera_pose.R[3 * r + c];
    out.camera.pose.centre[r] = f.camera_pose.centre[r];
  }
  d.width = f.width;
  d.height = f.height;
  // the ideal geometry the generator uses (previews): depth, what was hit, body parts
  g.width = f.width;
  g.height = f.height;
  for (int j = 0; j < kJointCount; ++j) {
    out.joints_world[j] = Eigen::Vector3d(f.joints_world_m + 3 * j);
    out.joints_camera[j] = Eigen::Vector3d(f.joints_camera_m + 3 * j);
    out.joints_pixel[j] = Eigen::Vector2d(f.joints_pixel + 2 * j);
    out.joint_visible[j] = f.joint_visible[j] != 0;
  }
  out.occluded_fraction = f.occluded_fraction;
  // ABI 1.5: the occlusion ground truth
  for (int j = 0; j < kJointCount; ++j) {
    out.joint_occlusion[j] = f.joint_occlusion[j];
    out.joint_part_occluded[j] = f.joint_part_occluded[j];
  }
  out.occlusion_target = f.occlusion_target;
  out.occluder_kind = f.occluder_kind ? f.occluder_kind : "";
  for (int p = 0; p < kBodyPartCount; ++p) {
    out.part_pixels[p] = f.part_pixels[p];
    out.part_occluded[p] = f.part_occluded[p];
  }
  return Status::Ok();
}

}  // namespace posecast::cli
