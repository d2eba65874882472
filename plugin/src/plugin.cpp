// The plug-in's entry points (posecast/plugin/posecast_plugin.h): argument checks, a
// catch-everything guard, and copies between posecast's C++ types and the ABI's plain buffers.
#include "posecast/plugin/posecast_plugin.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "config.h"
#include "instance.h"
#include "posecast/core/data_paths.h"
#include "posecast/estimators/model_file.h"
#include "posecast/estimators/pose_model.h"
#include "posecast/scenarios/simulation.h"
#include "posecast/viewpoint/viewpoint_loop.h"

using posecast::CameraPose;
using posecast::SimulatedFrame;
using posecast::Simulation;
using posecast::Status;
using posecast::StatusCode;
using posecast::StatusOr;
using posecast::plugin::CheckRotation;
using posecast::plugin::Failure;
using posecast::plugin::FromAbiPose;
using posecast::plugin::Guard;
using posecast::plugin::SizeMessage;
using posecast::plugin::SizeOk;
using posecast::plugin::ToAbiPose;

namespace {

void WriteMessage(char* buffer, size_t size, const std::string& message) {
  if (buffer == nullptr || size == 0) return;
  const size_t n = std::min(size - 1, message.size());
  std::memcpy(buffer, message.data(), n);
  buffer[n] = '\0';
}

const char* StatusName(posecast_status status) {
  switch (status) {
    case POSECAST_OK: return "ok";
    case POSECAST_ERROR_INVALID_ARGUMENT: return "invalid argument";
    case POSECAST_ERROR_NOT_FOUND: return "not found";
    case POSECAST_ERROR_IO: return "i/o error";
    case POSECAST_ERROR_UNSUPPORTED: return "unsupported";
    case POSECAST_ERROR_INTERNAL: return "internal error";
    case POSECAST_ERROR_BUFFER_TOO_SMALL: return "buffer too small";
  }
  return "unknown status";
}

uint32_t ConfigKeyCount() {
  try {
    return static_cast<uint32_t>(posecast::plugin::ConfigKeys().size());
  } catch (...) {
    return 0;
  }
}

posecast_status ConfigKey(uint32_t index, posecast_config_key* out) {
  try {
    if (out == nullptr || !SizeOk(out)) return POSECAST_ERROR_INVALID_ARGUMENT;
    const auto& keys = posecast::plugin::ConfigKeys();
    if (index >= keys.size()) return POSECAST_ERROR_INVALID_ARGUMENT;
    const auto& k = keys[index];
    out->name = k.name.c_str();
    out->type = k.type.c_str();
    out->default_value = k.default_value.c_str();
    out->unit = k.unit.c_str();
    out->help = k.help.c_str();
    return POSECAST_OK;
  } catch (...) {
    return POSECAST_ERROR_INTERNAL;
  }
}

Failure CreateImpl(const posecast_kv* config, uint32_t count, posecast_instance** out) {
  if (out == nullptr) return Failure::Invalid("'out' is NULL");
  if (count > 0 && config == nullptr) return Failure::Invalid("'config' is NULL, count > 0");
  std::vector<std::pair<std::string, std::string>> pairs;
  for (uint32_t i = 0; i < count; ++i) {
    if (config[i].key == nullptr)
      return Failure::Invalid("config[" + std::to_string(i) + "].key is NULL");
    if (config[i].value == nullptr)
      return Failure::Invalid("config key '" + std::string(config[i].key) + "': value is NULL");
    pairs.emplace_back(config[i].key, config[i].value);
  }
  StatusOr<posecast::plugin::Configuration> c = posecast::plugin::ParseConfiguration(pairs);
  if (!c.ok()) return Failure::Of(c.status());
  StatusOr<std::unique_ptr<Simulation>> simulation = Simulation::Create(c->scenario, c->options);
  if (!simulation.ok()) return Failure::Of(simulation.status());
  const int sequences = static_cast<int>((*simulation)->sequences().size());
  if (c->sequence >= sequences)
    return Failure::Invalid("config key 'sequence': " + std::to_string(c->sequence) +
                            " is out of range, the scenario has " + std::to_string(sequences) +
                            " sequences");
  auto instance = std::make_unique<posecast_instance>();
  instance->simulation = std::move(*simulation);
  instance->sequence = c->sequence;
  instance->threads = c->options.threads;
  *out = instance.release();
  return {};
}

posecast_status Create(const posecast_kv* config, uint32_t count, posecast_instance** out,
                       char* error, size_t error_size) {
  Failure f;
  try {
    if (out != nullptr) *out = nullptr;
    f = CreateImpl(config, count, out);
  } catch (const std::bad_alloc&) {
    f = {POSECAST_ERROR_INTERNAL,
         "out of memory: an allocation failed (lower the sensor size or the threads)"};
  } catch (const std::exception& e) {
    f = {POSECAST_ERROR_INTERNAL, std::string("unexpected exception: ") + e.what()};
  } catch (...) {
    f = {POSECAST_ERROR_INTERNAL, "unexpected exception"};
  }
  try {
    WriteMessage(error, error_size, f.code == POSECAST_OK ? "" : "create: " + f.message);
  } catch (...) {
    WriteMessage(error, error_size, "create: failed");
  }
  return f.code;
}

void Destroy(posecast_instance* instance) {
  try {
    delete instance;
  } catch (...) {
  }
}

posecast_status GetInfo(posecast_instance* instance, posecast_instance_info* out) {
  return Guard(instance, "get_info", [&]() -> Failure {
    if (out == nullptr) return Failure::Invalid("'out' is NULL");
    if (!SizeOk(out)) return Failure::Invalid(SizeMessage("posecast_instance_info", out));
    const Simulation& sim = *instance->simulation;
    const posecast::SequenceSpec& spec = sim.sequences()[instance->sequence];
    const posecast::CameraIntrinsics& k = sim.preset(instance->sequence).intrinsics;
    instance->sequence_name = spec.name;
    instance->action = spec.action;
    out->width = k.width;
    out->height = k.height;
    out->sequence_count = static_cast<int32_t>(sim.sequences().size());
    out->sequence = instance->sequence;
    out->frame_count = spec.frame_count;
    out->fps = spec.fps;
    out->fx = k.fx;
    out->fy = k.fy;
    out->cx = k.cx;
    out->cy = k.cy;
    out->skew = k.skew;
    out->seed = sim.seed();
    out->sequence_name = instance->sequence_name.c_str();
    out->action = instance->action.c_str();
    // ABI 1.2
    if (POSECAST_HAS_FIELD(out, posecast_instance_info, sensor_preset)) {
      instance->sensor_preset = sim.preset(instance->sequence).name;
      out->body_index = spec.body;
      out->clip_index = spec.clip;
      out->sensor_index = spec.sensor;
      out->sensor_preset = instance->sensor_preset.c_str();
    }
    return {};
  });
}

posecast_status SetSequence(posecast_instance* instance, int32_t sequence) {
  return Guard(instance, "set_sequence", [&]() -> Failure {
    const int count = static_cast<int>(instance->simulation->sequences().size());
    if (sequence < 0 || sequence >= count)
      return Failure::Invalid("sequence " + std::to_string(sequence) + " is out of range [0, " +
                              std::to_string(count) + ")");
    instance->sequence = sequence;
    instance->rendered_pose.reset();
    instance->history.clear();  // ABI 1.4: another person, another motion
    instance->frame = 0;
    instance->time_s = 0;
    instance->on_frame = true;
    return {};
  });
}

posecast_status SetFrame(posecast_instance* instance, int32_t frame) {
  return Guard(instance, "set_frame", [&]() -> Failure {
    const posecast::SequenceSpec& spec = instance->simulation->sequences()[instance->sequence];
    if (frame < 0 || frame >= spec.frame_count)
      return Failure::Invalid("frame " + std::to_string(frame) + " is out of range [0, " +
                              std::to_string(spec.frame_count) + ") of sequence '" + spec.name +
                              "'");
    instance->frame = frame;
    instance->rendered_pose.reset();
    instance->time_s = frame / spec.fps;
    instance->on_frame = true;
    return {};
  });
}

posecast_status SetTime(posecast_instance* instance, double time_s) {
  return Guard(instance, "set_time", [&]() -> Failure {
    const posecast::SequenceSpec& spec = instance->simulation->sequences()[instance->sequence];
    const double index = std::floor(time_s * spec.fps + 0.5);
    if (!std::isfinite(time_s) || time_s < 0 || index > INT32_MAX)
      return Failure::Invalid("time_s must be finite and in [0, " +
                              std::to_string(INT32_MAX / spec.fps) + "] s, got " +
                              std::to_string(time_s));
    instance->time_s = time_s;
    instance->rendered_pose.reset();
    instance->frame = static_cast<int>(index);
    instance->on_frame = false;
    return {};
  });
}

posecast_status SetSensorPose(posecast_instance* instance, const posecast_pose* pose) {
  return Guard(instance, "set_sensor_pose", [&]() -> Failure {
    if (pose == nullptr) {
      instance->pose.reset();
      instance->rendered_pose.reset();
      return {};
    }
    if (!SizeOk(pose)) return Failure::Invalid(SizeMessage("posecast_pose", pose));
    if (auto why = CheckRotation(*pose)) return Failure::Invalid(*why);
    instance->pose = FromAbiPose(*pose);
    instance->rendered_pose.reset();
    return {};
  });
}

// copies a buffer into the host's; a buffer the frame lacks reads as zeros
template <typename T>
void CopyOut(const std::vector<T>& from, size_t pixels, T* to) {
  if (to == nullptr) return;
  const size_t n = std::min(from.size(), pixels);
  if (n > 0) std::memcpy(to, from.data(), n * sizeof(T));
  std::fill(to + n, to + pixels, T(0));
}

// the ABI's numbers are posecast's
static_assert(POSECAST_BODY_PART_COUNT == posecast::kBodyPartCount);
static_assert(POSECAST_MASK_NONE == posecast::kMaskNone &&
              POSECAST_MASK_VISIBLE == posecast::kMaskVisible &&
              POSECAST_MASK_SELF_OCCLUDING == posecast::kMaskSelfOccluding &&
              POSECAST_MASK_OCCLUDER_BASE == posecast::kMaskOccluderBase);
static_assert(POSECAST_JOINT_VISIBLE == static_cast<int>(posecast::JointOcclusion::kVisible) &&
              POSECAST_JOINT_OCCLUDER == static_cast<int>(posecast::JointOcclusion::kOccluder) &&
              POSECAST_JOINT_SELF == static_cast<int>(posecast::JointOcclusion::kSelf) &&
              POSECAST_JOINT_OUT_OF_VIEW == static_cast<int>(posecast::JointOcclusion::kOutOfView));

// ABI 1.5's fields, each only when the host's struct holds it
void FillOcclusion(const SimulatedFrame& f, size_t pixels, posecast_frame* out) {
  if (POSECAST_HAS_FIELD(out, posecast_frame, occlusion_mask))
    CopyOut(f.occlusion_mask, pixels, out->occlusion_mask);
  if (POSECAST_HAS_FIELD(out, posecast_frame, joint_occlusion))
    std::memcpy(out->joint_occlusion, f.joint_occlusion.data(), sizeof out->joint_occlusion);
  if (POSECAST_HAS_FIELD(out, posecast_frame, joint_part_occluded))
    std::memcpy(out->joint_part_occluded, f.joint_part_occluded.data(),
                sizeof out->joint_part_occluded);
  if (POSECAST_HAS_FIELD(out, posecast_frame, occlusion_target))
    out->occlusion_target = f.occlusion_target;
  if (POSECAST_HAS_FIELD(out, posecast_frame, amodal_part))
    CopyOut(f.amodal_part, pixels, out->amodal_part);
  if (POSECAST_HAS_FIELD(out, posecast_frame, occluder_kind))
    out->occluder_kind = f.occluder_kind.c_str();  // the instance's frame: lives to the next render
  if (POSECAST_HAS_FIELD(out, posecast_frame, part_pixels))
    std::memcpy(out->part_pixels, f.part_pixels.data(), sizeof out->part_pixels);
  if (POSECAST_HAS_FIELD(out, posecast_frame, part_occluded))
    std::memcpy(out->part_occluded, f.part_occluded.data(), sizeof out->part_occluded);
}

// ABI 1.5's host buffers, NULL when the host's struct does not reach them
uint8_t* OcclusionMaskBuffer(const posecast_frame* frame) {
  return POSECAST_HAS_FIELD(frame, posecast_frame, occlusion_mask) ? frame->occlusion_mask
                                                                   : nullptr;
}
uint8_t* AmodalPartBuffer(const posecast_frame* frame) {
  return POSECAST_HAS_FIELD(frame, posecast_frame, amodal_part) ? frame->amodal_part : nullptr;
}

void Fill(const SimulatedFrame& f, posecast_frame* out) {
  const size_t pixels = f.depth.pixel_count();
  CopyOut(f.depth.depth_m, pixels, out->depth_m);
  CopyOut(f.depth.range_m, pixels, out->range_m);
  CopyOut(f.depth.amplitude, pixels, out->amplitude);
  CopyOut(f.depth.valid, pixels, out->valid);
  CopyOut(f.depth.body_part, pixels, out->body_part);
  CopyOut(f.depth.hit_kind, pixels, out->hit_kind);
  CopyOut(f.ideal.depth_m, pixels, out->ideal_depth_m);
  CopyOut(f.ideal.hit_kind, pixels, out->ideal_hit_kind);
  CopyOut(f.ideal.body_part, pixels, out->ideal_body_part);
  out->width = f.depth.width;
  out->height = f.depth.height;
  out->sequence = f.sequence;
  out->frame = f.frame;
  out->time_s = f.time_s;
  ToAbiPose(f.camera.pose, &out->camera_pose);
  for (int j = 0; j < POSECAST_JOINT_COUNT; ++j) {
    for (int a = 0; a < 3; ++a) {
      out->joints_world_m[3 * j + a] = f.joints_world[j][a];
      out->joints_camera_m[3 * j + a] = f.joints_camera[j][a];
    }
    out->joints_pixel[2 * j] = f.joints_pixel[j][0];
    out->joints_pixel[2 * j + 1] = f.joints_pixel[j][1];
    out->joint_visible[j] = f.joint_visible[j] ? 1 : 0;
  }
  out->occluded_fraction = f.occluded_fraction;
  FillOcclusion(f, pixels, out);
}

posecast_status Render(posecast_instance* instance, posecast_frame* frame) {
  return Guard(instance, "render", [&]() -> Failure {
    if (frame == nullptr) return Failure::Invalid("'frame' is NULL");
    if (!SizeOk(frame)) return Failure::Invalid(SizeMessage("posecast_frame", frame));
    Simulation& sim = *instance->simulation;
    const posecast::CameraIntrinsics& k = sim.preset(instance->sequence).intrinsics;
    const uint64_t pixels = static_cast<uint64_t>(k.width) * k.height;
    if (frame->pixel_capacity < pixels &&
        (frame->depth_m || frame->range_m || frame->amplitude || frame->valid || frame->body_part ||
         frame->hit_kind || frame->ideal_depth_m || frame->ideal_hit_kind ||
         frame->ideal_body_part || OcclusionMaskBuffer(frame) || AmodalPartBuffer(frame)))
      return {POSECAST_ERROR_BUFFER_TOO_SMALL,
              "pixel_capacity " + std::to_string(frame->pixel_capacity) + " is less than " +
                  std::to_string(k.width) + " x " + std::to_string(k.height) + " = " +
                  std::to_string(pixels) + " pixels"};
    // the instance's frame buffers are reused: a host's frame loop allocates nothing
    SimulatedFrame& rendered = instance->rendered;
    const posecast::Status s =
        instance->on_frame && !instance->pose
            ? sim.RenderFrameInto(instance->sequence, instance->frame, &rendered)
            : sim.RenderAtInto(instance->sequence, instance->time_s,
                               instance->pose ? &*instance->pose : nullptr, instance->frame,
                               &rendered);
    if (!s.ok()) return Failure::Of(s);
    if (static_cast<uint64_t>(rendered.depth.pixel_count()) != pixels ||
        rendered.ideal.pixel_count() != rendered.depth.pixel_count())
      return {POSECAST_ERROR_INTERNAL, "the rendered frame's size differs from the sensor's"};
    Fill(rendered, frame);
    instance->rendered_pose = rendered.camera.pose;
    return {};
  });
}

// ---- ABI 1.1 ----

posecast_status LoadModelEntry(posecast_instance* instance, const char* path) {
  return Guard(instance, "load_model", [&]() -> Failure {
    // the viewpoint model goes too: its errors were measured with its own pose model
    posecast::plugin::ClearModels(instance);
    if (path == nullptr) return Failure::Invalid("'path' is NULL");
    if (*path == '\0') return Failure::Invalid("'path' is empty, expected a model file");
    StatusOr<posecast::PoseModel> model = posecast::LoadModel(path);
    if (!model.ok()) return Failure::Of(model.status());
    return posecast::plugin::InstallModel(instance, std::move(*model), path);
  });
}

posecast_status Estimate(posecast_instance* instance, const float* depth_m, uint64_t pixel_count,
                         const posecast_pose* camera_pose, double* joints_world_m) {
  return Guard(instance, "estimate", [&]() -> Failure {
    if (!instance->model)
      return Failure::Invalid("no model is loaded; call load_model() with a model file first");
    if (depth_m == nullptr) return Failure::Invalid("'depth_m' is NULL");
    if (joints_world_m == nullptr) return Failure::Invalid("'joints_world_m' is NULL");
    const posecast::CameraIntrinsics& k =
        instance->simulation->preset(instance->sequence).intrinsics;
    const uint64_t pixels = static_cast<uint64_t>(k.width) * k.height;
    if (pixel_count < pixels)
      return {POSECAST_ERROR_BUFFER_TOO_SMALL,
              "pixel_count " + std::to_string(pixel_count) + " is less than the sensor's " +
                  std::to_string(k.width) + " x " + std::to_string(k.height) + " = " +
                  std::to_string(pixels) + " pixels"};
    posecast::DepthImage input;
    input.width = k.width;
    input.height = k.height;
    input.camera.intrinsics = k;
    if (camera_pose != nullptr) {
      if (!SizeOk(camera_pose)) return Failure::Invalid(SizeMessage("posecast_pose", camera_pose));
      if (auto why = CheckRotation(*camera_pose)) return Failure::Invalid("camera_pose: " + *why);
      input.camera.pose = FromAbiPose(*camera_pose);
    } else if (instance->rendered_pose) {
      input.camera.pose = *instance->rendered_pose;
    } else {
      return Failure::Invalid(
          "'camera_pose' is NULL and no frame was rendered at the current time and pose; call "
          "render() first or pass the pose");
    }
    input.depth_m.assign(depth_m, depth_m + pixels);
    // a non-finite reading is no reading, as 0 is
    for (float& d : input.depth_m)
      if (!std::isfinite(d)) d = 0.f;
    Eigen::VectorXd votes;
    StatusOr<posecast::Pose15> pose =
        posecast::EstimateWorldPose(*instance->model, *instance->extractor, input, &votes);
    if (!pose.ok()) return Failure::Of(pose.status().WithContext(instance->model_path));
    // ABI 1.4: with a viewpoint model, the joints sit where the view's point cloud is, as the
    // viewpoint model's training and posecast viewpoint evaluate place them
    if (instance->view_model)
      *pose = posecast::AnchorEstimate(*pose, input, instance->view_model->anchor_offset);
    instance->action_votes = std::move(votes);
    for (int j = 0; j < POSECAST_JOINT_COUNT; ++j)
      for (int a = 0; a < 3; ++a) joints_world_m[3 * j + a] = (*pose)[j][a];
    return {};
  });
}

// ---- ABI 1.3 ----

uint32_t ModelActionCount(const posecast_instance* instance) {
  return instance ? static_cast<uint32_t>(instance->model_actions.size()) : 0;
}

const char* ModelActionName(const posecast_instance* instance, uint32_t index) {
  if (instance == nullptr || index >= instance->model_actions.size()) return nullptr;
  return instance->model_actions[index].c_str();
}

posecast_status LastActionVotes(posecast_instance* instance, double* votes, uint32_t capacity) {
  return Guard(instance, "last_action_votes", [&]() -> Failure {
    if (!instance->model)
      return Failure::Invalid("no model is loaded; call load_model() with a model file first");
    const size_t n = instance->model_actions.size();
    if (n == 0)
      return Failure::Invalid(instance->model_path +
                              ": the model classifies no actions (only VISH:amm, "
                              "VISH:amm+kinematic, VISH:nn-amm and VISH:nnd-amm models do)");
    if (instance->action_votes.size() != static_cast<Eigen::Index>(n))
      return Failure::Invalid("no estimate() since the model was loaded");
    if (votes == nullptr) return Failure::Invalid("'votes' is NULL");
    if (capacity < n)
      return {POSECAST_ERROR_BUFFER_TOO_SMALL, "capacity " + std::to_string(capacity) +
                                                   " is less than the model's " +
                                                   std::to_string(n) + " actions"};
    for (size_t a = 0; a < n; ++a) votes[a] = instance->action_votes(static_cast<Eigen::Index>(a));
    return {};
  });
}

const char* LastError(const posecast_instance* instance) {
  if (instance == nullptr) return "instance is NULL";
  return instance->error.c_str();
}

const posecast_plugin kPlugin = {
    sizeof(posecast_plugin),
    POSECAST_PLUGIN_ABI_VERSION,
    "posecast",
    POSECAST_VERSION,
    POSECAST_CAP_DEPTH | POSECAST_CAP_LABELS | POSECAST_CAP_GROUND_TRUTH |
        POSECAST_CAP_SENSOR_POSE | POSECAST_CAP_TRAJECTORY | POSECAST_CAP_IDEAL |
        POSECAST_CAP_ESTIMATE | POSECAST_CAP_VIEWPOINT,
    StatusName,
    ConfigKeyCount,
    ConfigKey,
    Create,
    Destroy,
    GetInfo,
    SetSequence,
    SetFrame,
    SetTime,
    SetSensorPose,
    Render,
    LastError,
    LoadModelEntry,
    Estimate,
    ModelActionCount,
    ModelActionName,
    LastActionVotes,
    posecast::plugin::LoadViewModelEntry,
    posecast::plugin::SuggestViewpoint,
};

}  // namespace

extern "C" POSECAST_PLUGIN_EXPORT const posecast_plugin* posecast_plugin_query(
    uint32_t host_abi_version) {
  if (POSECAST_ABI_MAJOR_OF(host_abi_version) != POSECAST_PLUGIN_ABI_MAJOR) return nullptr;
  return &kPlugin;
}
