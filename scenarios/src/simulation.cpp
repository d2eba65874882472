#include "posecast/scenarios/simulation.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <map>

#include "posecast/bodies/retarget.h"
#include "posecast/bodies/skinning.h"
#include "posecast/bodies/static_mesh.h"
#include "posecast/core/math.h"
#include "posecast/core/parallel.h"
#include "posecast/core/rng.h"
#include "posecast/renderer/tof_noise.h"
#include "posecast/scenarios/occluders.h"
#include "posecast/scenarios/occlusion.h"
#include "simulation_impl.h"

namespace posecast {
namespace {

std::string Stem(const std::string& path) { return std::filesystem::path(path).stem().string(); }

}  // namespace

SkeletonPose InterpolatePose(const SkeletonPose& a, const SkeletonPose& b, double t) {
  SkeletonPose out = a;
  for (size_t j = 0; j < a.rotation.size(); ++j) {
    out.rotation[j] = SlerpShortest(a.rotation[j], b.rotation[j], t);
    out.translation[j] = (1 - t) * a.translation[j] + t * b.translation[j];
  }
  return out;
}

namespace {

size_t CountBody(const GeometryFrame& g) {
  return static_cast<size_t>(
      std::count(g.hit_kind.begin(), g.hit_kind.end(), static_cast<uint8_t>(HitKind::kBody)));
}

}  // namespace

Status Simulation::Impl::Load() {
  for (const ScenarioBody& b : scenario.bodies) {
    auto body = LoadBody(b.file);
    if (!body.ok())
      return body.status().WithContext(scenario.source + ":" + std::to_string(b.line) + ": body '" +
                                       b.name + "'");
    bodies.push_back(std::move(body).value());
    skinners.push_back(std::make_unique<LinearBlendSkinner>(bodies.back().mesh));
  }
  noise = scenario.noise.enabled;
  POSECAST_ASSIGN_OR_RETURN(const int k, ScenarioMotionBlurSubframes(scenario));
  for (const ScenarioSensor& s : scenario.sensors) {
    POSECAST_ASSIGN_OR_RETURN(SensorPreset preset, ResolveSensorPreset(scenario, s));
    POSECAST_ASSIGN_OR_RETURN(ToFSensorModel model, ToFSensorModel::Create(preset));
    presets.push_back(preset);
    models.push_back(std::move(model));
    subframes.push_back(noise ? k : 1);
  }
  // sequences: every clip on each body it names, seen by every sensor
  for (size_t c = 0; c < scenario.clips.size(); ++c) {
    const ScenarioClip& clip = scenario.clips[c];
    for (size_t b = 0; b < bodies.size(); ++b) {
      if (!clip.body.empty() && clip.body != scenario.bodies[b].name) continue;
      for (size_t s = 0; s < scenario.sensors.size(); ++s) {
        SequenceSpec spec;
        spec.body = static_cast<int>(b);
        spec.clip = static_cast<int>(c);
        spec.sensor = static_cast<int>(s);
        spec.action = clip.action;
        spec.fps = ScenarioFps(scenario, presets[s]);
        spec.name =
            scenario.bodies[b].name + "_" + Stem(clip.file) + "_" + scenario.sensors[s].name;
        // the fps is part of the key: sensors of different rates retarget separately
        const auto key =
            std::make_pair(static_cast<int>(b), static_cast<int>(c) * 64 + static_cast<int>(s));
        RetargetOptions ro;
        ro.fps = spec.fps;
        ro.start_s = clip.start_s;
        ro.end_s = clip.end_s ? *clip.end_s : -1;
        auto rc = RetargetFile(bodies[b], clip.file, ro);
        if (!rc.ok())
          return rc.status().WithContext(scenario.source + ":" + std::to_string(clip.line) +
                                         ": clip");
        auto [it, inserted] = clips.emplace(key, std::move(rc).value());
        spec.frame_count = it->second.frame_count();
        if (scenario.frames)
          spec.frame_count =
              static_cast<int>(std::min<int64_t>(spec.frame_count, *scenario.frames));
        sequences.push_back(spec);
        sequence_clip.push_back(&it->second);
      }
    }
  }
  for (size_t i = 0; i < sequences.size(); ++i)
    for (size_t j = 0; j < i; ++j)
      if (sequences[i].name == sequences[j].name)
        return InvalidArgumentError(scenario.source + ": two sequences are both named '" +
                                    sequences[i].name +
                                    "' (clips with the same file name on one body)");
  POSECAST_ASSIGN_OR_RETURN(renderer, CreateRenderer(options.backend));
  POSECAST_ASSIGN_OR_RETURN(body_only, CreateRenderer(options.backend));
  occluders.resize(sequences.size());
  for (size_t s = 0; s < sequences.size(); ++s)
    POSECAST_RETURN_IF_ERROR(MakeOccluders(static_cast<int>(s)));
  for (const ScenarioOccluder& o : scenario.occluders) moving_occluders |= o.moving();
  return LoadOcclusion();
}

void Simulation::Impl::PoseAt(int sequence, double t, SkeletonPose* pose,
                              JointPositions15* joints) const {
  const RetargetedClip& clip = *sequence_clip[sequence];
  const double x = std::clamp(t * clip.fps, 0.0, static_cast<double>(clip.frame_count() - 1));
  const int i = static_cast<int>(std::floor(x));
  const double a = x - i;
  if (a < 1e-9 || i + 1 >= clip.frame_count()) {
    *pose = clip.poses[i];
    if (joints) *joints = clip.joints[i];
    return;
  }
  *pose = InterpolatePose(clip.poses[i], clip.poses[i + 1], a);
  if (joints) *joints = bodies[sequences[sequence].body].GroundTruth(*pose);
}

CameraPose Simulation::Impl::SensorPose(int sequence, double t) const {
  const SequenceSpec& spec = sequences[sequence];
  const ScenarioSensor& sensor = scenario.sensors[spec.sensor];
  CameraPose pose = sensor.trajectory.PoseAt(t);
  if (!sensor.follow) return pose;
  SkeletonPose body_pose;
  JointPositions15 joints;
  PoseAt(sequence, t, &body_pose, &joints);
  Eigen::Vector3d ground = 0.5 * (joints[static_cast<int>(Joint::kLeftHip)] +
                                  joints[static_cast<int>(Joint::kRightHip)]);
  ground.z() = 0;
  pose.centre += ground;
  return pose;
}

Status Simulation::Impl::MakeOccluders(int sequence) {
  std::vector<TriangleMesh>& out = occluders[sequence];
  for (const ScenarioOccluder& o : scenario.occluders) {
    switch (o.type) {
      case OccluderType::kBox: out.push_back(MakeBoxMesh(o.position, o.size_m, o.yaw_deg)); break;
      case OccluderType::kPlane:
        out.push_back(MakeRectangleMesh(o.position, o.size_m.x(), o.size_m.y(), o.normal));
        break;
      case OccluderType::kMesh: {
        auto mesh = LoadTriangleMesh(o.file);
        if (!mesh.ok())
          return mesh.status().WithContext(scenario.source + ":" + std::to_string(o.line));
        const Eigen::Matrix3f r =
            Eigen::AngleAxisf(static_cast<float>(o.yaw_deg * M_PI / 180), Eigen::Vector3f::UnitZ())
                .toRotationMatrix();
        for (Eigen::Index v = 0; v < mesh->vertices.cols(); ++v)
          mesh->vertices.col(v) =
              r * (mesh->vertices.col(v) * static_cast<float>(o.scale)) + o.position.cast<float>();
        out.push_back(std::move(mesh).value());
        break;
      }
    }
  }
  if (!scenario.random_occluders) return Status::Ok();
  const ScenarioRandomOccluders& r = *scenario.random_occluders;
  // placed against the sensor's view of frame 0
  const SequenceSpec& spec = sequences[sequence];
  const CameraPose pose = SensorPose(sequence, 0.0);
  SkeletonPose body_pose;
  JointPositions15 joints;
  PoseAt(sequence, 0.0, &body_pose, &joints);
  TriangleMesh body;
  skinners[spec.body]->Skin(body_pose, &body, options.threads);
  body.vertex_part = bodies[spec.body].vertex_part;
  POSECAST_RETURN_IF_ERROR(renderer->SetBody(body));
  POSECAST_RETURN_IF_ERROR(body_only->SetBody(body));
  POSECAST_RETURN_IF_ERROR(body_only->SetOccluders({}));
  const Camera camera{presets[spec.sensor].intrinsics, pose};
  RenderOptions ro;
  ro.threads = options.threads;
  POSECAST_ASSIGN_OR_RETURN(GeometryFrame alone, body_only->Render(camera, ro));
  const size_t visible_alone = CountBody(alone);
  const std::vector<TriangleMesh> fixed = out;
  OcclusionMeter meter = [&](const std::vector<TriangleMesh>& extra) -> StatusOr<double> {
    std::vector<TriangleMesh> all = fixed;
    all.insert(all.end(), extra.begin(), extra.end());
    POSECAST_RETURN_IF_ERROR(renderer->SetOccluders(all));
    POSECAST_ASSIGN_OR_RETURN(GeometryFrame g, renderer->Render(camera, ro));
    return visible_alone ? 1.0 - static_cast<double>(CountBody(g)) / visible_alone : 0.0;
  };
  RandomOccluderOptions go;
  go.max_count = r.count;
  go.target_fraction = r.target_fraction;
  go.size_min_m = r.size_min_m;
  go.size_max_m = r.size_max_m;
  Rng rng = Rng::Stream(seed + r.seed_offset, static_cast<uint64_t>(sequence), 0x0CC1);
  double reached = 0;
  auto boxes = GenerateRandomOccluders(pose, joints[static_cast<int>(Joint::kHipCentre)], go, meter,
                                       rng, &reached);
  if (!boxes.ok())
    return boxes.status().WithContext(scenario.source + ":" + std::to_string(r.line) +
                                      ": random_occluders of sequence '" + spec.name + "'");
  out.insert(out.end(), boxes->begin(), boxes->end());
  loaded_sequence = -1;  // the renderer holds a candidate set now
  return Status::Ok();
}

Status Simulation::Impl::UseSequence(int sequence) {
  if (loaded_sequence == sequence) return Status::Ok();
  POSECAST_RETURN_IF_ERROR(renderer->SetOccluders(occluders[sequence]));
  POSECAST_RETURN_IF_ERROR(body_only->SetOccluders({}));
  loaded_sequence = sequence;
  return Status::Ok();
}

Status Simulation::Impl::RenderGeometry(int sequence, double t, const CameraPose& pose,
                                        int subsamples, std::vector<GeometryFrame>* out) {
  const SequenceSpec& spec = sequences[sequence];
  SkeletonPose body_pose;
  PoseAt(sequence, t, &body_pose, nullptr);
  TriangleMesh body;
  skinners[spec.body]->Skin(body_pose, &body, options.threads);
  body.vertex_part = bodies[spec.body].vertex_part;
  POSECAST_RETURN_IF_ERROR(renderer->SetBody(body));
  RenderOptions ro;
  ro.threads = options.threads;
  ro.subsamples = subsamples;
  const Camera camera{presets[spec.sensor].intrinsics, pose};
  if (subsamples == 1) {
    out->resize(1);
    return renderer->RenderInto(camera, ro, &(*out)[0]);
  }
  return renderer->RenderSubsamplesInto(camera, ro, out);
}

Simulation::Simulation(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
Simulation::~Simulation() = default;

namespace {

// the memory the kernel could give this process now (MemAvailable), 0 when unknown
uint64_t AvailableMemoryBytes() {
  std::FILE* f = std::fopen("/proc/meminfo", "r");
  if (f == nullptr) return 0;
  char line[256];
  unsigned long long kib = 0;
  while (std::fgets(line, sizeof line, f))
    if (std::sscanf(line, "MemAvailable: %llu kB", &kib) == 1) break;
  std::fclose(f);
  return static_cast<uint64_t>(kib) * 1024;
}

std::string Gigabytes(uint64_t bytes) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.1f GB", static_cast<double>(bytes) / 1e9);
  return buf;
}

}  // namespace

Status CheckFrameMemory(const Scenario& scenario, const std::vector<SensorPreset>& presets,
                        const std::vector<int>& subframes, int threads, uint64_t available) {
  if (available == 0) return Status::Ok();
  // rough, on the high side: the ray caster's geometry frame, the ToF model's phasor and noise
  // buffers and the frame record take about 64 bytes a pixel; motion blur keeps one geometry
  // frame per sub-frame; and each render thread plus the writer's queue holds a frame
  const uint64_t in_flight = static_cast<uint64_t>(std::max(threads, 1)) + 2;
  for (size_t s = 0; s < presets.size(); ++s) {
    const uint64_t pixels = static_cast<uint64_t>(presets[s].intrinsics.width) *
                            static_cast<uint64_t>(presets[s].intrinsics.height);
    const uint64_t k = static_cast<uint64_t>(std::max(s < subframes.size() ? subframes[s] : 1, 1));
    const uint64_t need = pixels * kFrameBytesPerPixel * k * in_flight;
    if (need <= available) continue;
    return InvalidArgumentError(
        scenario.source + ": sensor '" + scenario.sensors[s].name + "' (" +
        std::to_string(presets[s].intrinsics.width) + " x " +
        std::to_string(presets[s].intrinsics.height) + " pixels) needs about " + Gigabytes(need) +
        " of frame buffers (" + std::to_string(kFrameBytesPerPixel) + " bytes a pixel x " +
        std::to_string(k) + " sub-frames x " + std::to_string(in_flight) +
        " frames in flight), more than the " + Gigabytes(available) +
        " this machine has available (MemAvailable); use a smaller sensor or fewer threads");
  }
  return Status::Ok();
}

StatusOr<std::unique_ptr<Simulation>> Simulation::Create(const Scenario& scenario,
                                                         const SimulationOptions& options) {
  auto impl = std::make_unique<Impl>();
  impl->scenario = scenario;
  impl->options = options;
  impl->seed = options.seed ? *options.seed : scenario.seed;
  POSECAST_RETURN_IF_ERROR(impl->Load());
  const int threads = options.threads > 0 ? options.threads : DefaultThreadCount();
  POSECAST_RETURN_IF_ERROR(
      CheckFrameMemory(scenario, impl->presets, impl->subframes, threads, AvailableMemoryBytes()));
  return std::unique_ptr<Simulation>(new Simulation(std::move(impl)));
}

const Scenario& Simulation::scenario() const { return impl_->scenario; }
uint64_t Simulation::seed() const { return impl_->seed; }
const std::vector<SequenceSpec>& Simulation::sequences() const { return impl_->sequences; }
const SensorPreset& Simulation::preset(int sequence) const {
  return impl_->presets[impl_->sequences.at(sequence).sensor];
}
const std::vector<TriangleMesh>& Simulation::occluders(int sequence) const {
  return impl_->occluders.at(sequence);
}

StatusOr<JointPositions15> Simulation::JointsAt(int sequence, double time_s) const {
  if (sequence < 0 || sequence >= static_cast<int>(impl_->sequences.size()))
    return InvalidArgumentError("'sequence' must be in [0, " +
                                std::to_string(impl_->sequences.size()) + "), got " +
                                std::to_string(sequence));
  SkeletonPose pose;
  JointPositions15 joints;
  impl_->PoseAt(sequence, time_s, &pose, &joints);
  return joints;
}

StatusOr<TriangleMesh> Simulation::PosedBody(int sequence, double time_s) const {
  if (sequence < 0 || sequence >= static_cast<int>(impl_->sequences.size()))
    return InvalidArgumentError("'sequence' must be in [0, " +
                                std::to_string(impl_->sequences.size()) + "), got " +
                                std::to_string(sequence));
  SkeletonPose pose;
  impl_->PoseAt(sequence, time_s, &pose, nullptr);
  const SequenceSpec& spec = impl_->sequences[sequence];
  TriangleMesh body;
  impl_->skinners[spec.body]->Skin(pose, &body, impl_->options.threads);
  body.vertex_part = impl_->bodies[spec.body].vertex_part;
  return body;
}

StatusOr<SimulatedFrame> Simulation::RenderFrame(int sequence, int frame) {
  SimulatedFrame out;
  POSECAST_RETURN_IF_ERROR(RenderFrameInto(sequence, frame, &out));
  return out;
}

StatusOr<SimulatedFrame> Simulation::RenderAt(int sequence, double time_s, const CameraPose* pose,
                                              int noise_index) {
  SimulatedFrame out;
  POSECAST_RETURN_IF_ERROR(RenderAtInto(sequence, time_s, pose, noise_index, &out));
  return out;
}

Status Simulation::RenderFrameInto(int sequence, int frame, SimulatedFrame* out) {
  if (sequence < 0 || sequence >= static_cast<int>(impl_->sequences.size()))
    return InvalidArgumentError("'sequence' must be in [0, " +
                                std::to_string(impl_->sequences.size()) + "), got " +
                                std::to_string(sequence));
  const SequenceSpec& spec = impl_->sequences[sequence];
  if (frame < 0 || frame >= spec.frame_count)
    return InvalidArgumentError("'frame' of sequence '" + spec.name + "' must be in [0, " +
                                std::to_string(spec.frame_count) + "), got " +
                                std::to_string(frame));
  return RenderAtInto(sequence, frame / spec.fps, nullptr, frame, out);
}

void Simulation::Impl::SkinInto(int sequence, double t, TriangleMesh* body, int threads) const {
  const SequenceSpec& spec = sequences[sequence];
  SkeletonPose body_pose;
  PoseAt(sequence, t, &body_pose, nullptr);
  skinners[spec.body]->Skin(body_pose, body, threads);
  body->vertex_part = bodies[spec.body].vertex_part;
}

Status Simulation::Impl::RenderExposure(int sequence, double t, const CameraPose* pose,
                                        int noise_index, SimulatedFrame* out) {
  const SequenceSpec& spec = sequences[sequence];
  const SensorPreset& preset = presets[spec.sensor];
  const ToFSensorModel& model = models[spec.sensor];
  const int k = subframes[spec.sensor];
  // the body (and, on a trajectory, the sensor) at K instants inside the exposure, the truth at
  // its middle; K = 1: the exposure is the instant t
  const double exposure_s = k > 1 ? preset.IntegrationTime() : 0.0;
  const std::vector<double> offsets = k > 1 ? model.SubframeTimes(k) : std::vector<double>{0.0};
  instant_bodies.resize(k);
  request.bodies.clear();
  request.cameras.clear();
  // one instant per thread: skinning one body gains nothing from a second thread
  ParallelFor(
      static_cast<size_t>(k),
      [&](size_t i0, size_t i1) {
        for (size_t i = i0; i < i1; ++i)
          SkinInto(sequence, t + offsets[i], &instant_bodies[i], k > 1 ? 1 : options.threads);
      },
      options.threads, 1);
  for (int i = 0; i < k; ++i) {
    request.bodies.push_back(&instant_bodies[i]);
    request.cameras.push_back(
        {preset.intrinsics, pose ? *pose : SensorPose(sequence, t + offsets[i])});
  }
  out->truth_time_s = t + exposure_s / 2;
  request.centre_body = nullptr;  // odd K: instant K / 2 is the middle
  if (k % 2 == 0) {
    SkinInto(sequence, out->truth_time_s, &centre_body, options.threads);
    request.centre_body = &centre_body;
  }
  request.centre_camera = {preset.intrinsics,
                           pose ? *pose : SensorPose(sequence, out->truth_time_s)};
  request.subsamples = preset.noise.mixed_pixels ? std::max(1, preset.noise.subsamples) : 1;
  request.adaptive = preset.noise.adaptive;
  request.edge_threshold_m = preset.noise.edge_threshold_m;
  request.threads = options.threads;
  POSECAST_RETURN_IF_ERROR(renderer->RenderExposure(request, &exposure));
  // the noise stream of this sequence: independent of other sequences and of scheduling
  const uint64_t noise_seed =
      Rng::Stream(seed, static_cast<uint64_t>(sequence) + 1, 0x70F).NextU64();
  POSECAST_RETURN_IF_ERROR(model.ApplyExposure(
      exposure, noise_seed, static_cast<uint64_t>(noise_index), &out->depth, options.threads));
  out->camera = request.centre_camera;
  out->ideal = exposure.centre;
  return Status::Ok();
}

Status Simulation::RenderAtInto(int sequence, double time_s, const CameraPose* pose,
                                int noise_index, SimulatedFrame* out_ptr) {
  POSECAST_CHECK(out_ptr != nullptr);
  SimulatedFrame& out = *out_ptr;
  Impl& m = *impl_;
  if (sequence < 0 || sequence >= static_cast<int>(m.sequences.size()))
    return InvalidArgumentError("'sequence' must be in [0, " + std::to_string(m.sequences.size()) +
                                "), got " + std::to_string(sequence));
  if (!std::isfinite(time_s) || time_s < 0)
    return InvalidArgumentError("'time_s' must be a finite time >= 0, got " +
                                std::to_string(time_s));
  if (noise_index < 0) return InvalidArgumentError("'noise_index' must be >= 0");
  const SequenceSpec& spec = m.sequences[sequence];
  const SensorPreset& preset = m.presets[spec.sensor];
  if (!m.scenario.occlusion && !m.moving_occluders)
    POSECAST_RETURN_IF_ERROR(m.UseSequence(sequence));

  out.sequence = sequence;
  out.frame = noise_index;
  out.time_s = time_s;
  out.truth_time_s = time_s;
  out.occluded_fraction = 0;
  out.occlusion_target = std::nan("");
  out.occluder_kind.clear();
  // with occluders: the body alone at the truth instant, and the frame's placed occluder
  const bool occluding = !m.occluders[sequence].empty() || m.scenario.occlusion.has_value();
  if (occluding) {
    const int k = m.noise ? m.subframes[spec.sensor] : 1;
    const double truth_s = time_s + (k > 1 ? preset.IntegrationTime() / 2 : 0.0);
    const Camera camera{preset.intrinsics, pose ? *pose : m.SensorPose(sequence, truth_s)};
    m.SkinInto(sequence, truth_s, &m.amodal_body, m.options.threads);
    POSECAST_RETURN_IF_ERROR(m.body_only->SetBody(m.amodal_body));
    RenderOptions ro;
    ro.threads = m.options.threads;
    POSECAST_RETURN_IF_ERROR(m.body_only->RenderInto(camera, ro, &m.amodal));
    // moving occluders where they are at the truth instant, then the frame's placed one
    if (m.scenario.occlusion || m.moving_occluders) m.MoveOccluders(sequence, truth_s);
    if (m.scenario.occlusion)
      POSECAST_RETURN_IF_ERROR(m.PlaceOcclusion(sequence, noise_index, truth_s, camera, &out));
    else if (m.moving_occluders)
      POSECAST_RETURN_IF_ERROR(m.renderer->SetOccluders(m.frame_occluders));
  }
  if (!m.noise) {
    out.camera = {preset.intrinsics, pose ? *pose : m.SensorPose(sequence, time_s)};
    POSECAST_RETURN_IF_ERROR(m.RenderGeometry(sequence, time_s, out.camera.pose, 1, &m.samples));
    out.ideal = m.samples[0];
    out.depth = IdealDepthFrame(out.ideal);
  } else {
    POSECAST_RETURN_IF_ERROR(m.RenderExposure(sequence, time_s, pose, noise_index, &out));
  }

  // ground truth at the truth instant
  SkeletonPose body_pose;
  m.PoseAt(sequence, out.truth_time_s, &body_pose, &out.joints_world);
  const CameraIntrinsics& K = preset.intrinsics;
  for (int j = 0; j < kJointCount; ++j) {
    const Eigen::Vector3d pc = out.camera.pose.WorldToCamera(out.joints_world[j]);
    out.joints_camera[j] = pc;
    out.joints_pixel[j] = pc.z() <= 0 ? Eigen::Vector2d::Constant(std::nan("")) : K.Project(pc);
  }
  // the mask, the joints' occlusion and the occluded fraction
  m.OcclusionTruth(occluding ? &m.amodal : nullptr, &out);
  // self-occlusion needs the body's mesh: with occluders, or when the masks are asked for
  if (occluding || m.scenario.outputs.occlusion_png.value_or(false)) {
    if (!occluding) m.SkinInto(sequence, out.truth_time_s, &m.amodal_body, m.options.threads);
    m.MarkSelfOccluding(m.amodal_body, occluding ? m.amodal : out.ideal, &out);
  }
  return Status::Ok();
}

DepthImage ToDepthImage(const SimulatedFrame& frame) {
  DepthImage in;
  in.width = frame.depth.width;
  in.height = frame.depth.height;
  in.depth_m = frame.depth.depth_m;
  for (size_t i = 0; i < in.depth_m.size() && i < frame.depth.valid.size(); ++i)
    if (!frame.depth.valid[i]) in.depth_m[i] = 0.f;
  in.labels = frame.depth.body_part;
  in.camera = frame.camera;
  return in;
}

}  // namespace posecast
