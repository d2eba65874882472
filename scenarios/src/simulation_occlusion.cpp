// The Simulation's controlled occlusion (occlusion.h) and the occlusion ground truth of every
// frame: the mask, the amodal parts, the parts' and joints' occlusion and the occluded fraction.
#include <algorithm>
#include <cmath>

#include "posecast/bodies/static_mesh.h"
#include "posecast/scenarios/occluders.h"
#include "posecast/scenarios/occlusion.h"
#include "simulation_impl.h"

namespace posecast {
namespace {

// how far behind the surface a pixel sees another body surface must begin to count as hidden
constexpr float kSelfGapM = 0.01f;
// the second person's clips are sampled at this rate and interpolated at any time
constexpr double kPersonClipFps = 60.0;

}  // namespace

Status Simulation::Impl::LoadOcclusion() {
  if (!scenario.occlusion) return Status::Ok();
  const ScenarioOcclusion& block = *scenario.occlusion;
  const std::string where = scenario.source + ":" + std::to_string(block.line) + ": occlusion";
  const auto has = [&](OccluderKind k) {
    return std::find(block.kinds.begin(), block.kinds.end(), k) != block.kinds.end();
  };
  std::vector<TriangleMesh> furniture;
  if (has(OccluderKind::kFurniture)) {
    const std::vector<std::string> files =
        block.furniture.empty() ? ShippedPropFiles() : block.furniture;
    for (const std::string& file : files) {
      auto mesh = LoadTriangleMesh(file);
      if (!mesh.ok()) return mesh.status().WithContext(where + ": furniture");
      if (mesh->triangle_count() == 0)
        return InvalidArgumentError(where + ": furniture '" + file + "' has no triangles");
      if (!mesh->vertices.allFinite())
        return InvalidArgumentError(where + ": furniture '" + file +
                                    "' has a non-finite vertex coordinate");
      furniture.push_back(std::move(mesh).value());
    }
  }
  if (has(OccluderKind::kPerson)) {
    person_body = 0;
    for (size_t b = 0; b < scenario.bodies.size(); ++b)
      if (scenario.bodies[b].name == block.person_body) person_body = static_cast<int>(b);
    // the block's clip, or (retargeted when first needed) another clip of the scenario than
    // the sequence's own
    if (!block.person_clip.empty()) POSECAST_RETURN_IF_ERROR(PersonClip(-1).status());
  }
  POSECAST_ASSIGN_OR_RETURN(placer,
                            OcclusionPlacer::Create(block, std::move(furniture), options.threads));
  return Status::Ok();
}

void Simulation::Impl::MoveOccluders(int sequence, double t) {
  frame_occluders = occluders[sequence];
  if (!moving_occluders) return;
  // the scenario's occluders come first in a sequence's list, one mesh each
  for (size_t i = 0; i < scenario.occluders.size() && i < frame_occluders.size(); ++i)
    if (scenario.occluders[i].moving())
      TransformMesh(&frame_occluders[i], OccluderMotionAt(scenario.occluders[i], t));
}

StatusOr<const RetargetedClip*> Simulation::Impl::PersonClip(int sequence) {
  const ScenarioOcclusion& block = *scenario.occlusion;
  // -1: the block's clip; else the clip after the sequence's own (itself when it is the only one)
  const int key = block.person_clip.empty() && sequence >= 0
                      ? (sequences[sequence].clip + 1) % static_cast<int>(scenario.clips.size())
                      : -1;
  auto it = person_clips.find(key);
  if (it != person_clips.end()) return &it->second;
  const std::string file = key < 0 ? block.person_clip : scenario.clips[key].file;
  RetargetOptions ro;
  // one rate whichever sequence asks first, so a frame does not depend on the order of rendering
  ro.fps = kPersonClipFps;
  auto rc = RetargetFile(bodies[person_body], file, ro);
  const std::string where = scenario.source + ":" + std::to_string(block.line) + ": occlusion";
  if (!rc.ok()) return rc.status().WithContext(where + ": the second person's clip");
  if (rc->frame_count() == 0)
    return InvalidArgumentError(where + ": the second person's clip '" + file + "' has no frames");
  return &person_clips.emplace(key, std::move(rc).value()).first->second;
}

Status Simulation::Impl::PosePerson(int sequence, double t) {
  POSECAST_ASSIGN_OR_RETURN(const RetargetedClip* person_clip, PersonClip(sequence));
  const RetargetedClip& clip = *person_clip;
  const double duration = clip.frame_count() / clip.fps;
  // each sequence's second person starts at its own point of its clip, and loops
  Rng rng =
      Rng::Stream(seed + scenario.occlusion->seed_offset, static_cast<uint64_t>(sequence), 0x9E450);
  const double x = std::fmod(t + rng.Uniform() * duration, duration) * clip.fps;
  const int i = std::clamp(static_cast<int>(std::floor(x)), 0, clip.frame_count() - 1);
  const int j = std::min(i + 1, clip.frame_count() - 1);
  const SkeletonPose pose = InterpolatePose(clip.poses[i], clip.poses[j], x - i);
  const Body& body = bodies[person_body];
  skinners[person_body]->Skin(pose, &person_mesh, options.threads);
  person_mesh.vertex_part.clear();
  // its own frame: the ground point under the hips at the origin, facing +x
  const JointPositions15 joints = body.GroundTruth(pose);
  const Eigen::Vector3d left = joints[static_cast<int>(Joint::kLeftHip)];
  const Eigen::Vector3d right = joints[static_cast<int>(Joint::kRightHip)];
  Eigen::Vector3d ground = 0.5 * (left + right);
  ground.z() = 0;
  Eigen::Vector3d r = right - left;
  r.z() = 0;
  const Eigen::Vector3d facing =
      r.norm() > 1e-6 ? Eigen::Vector3d::UnitZ().cross(r.normalized()) : Eigen::Vector3d::UnitX();
  const Eigen::Matrix3f turn =
      Eigen::AngleAxisd(-std::atan2(facing.y(), facing.x()), Eigen::Vector3d::UnitZ())
          .toRotationMatrix()
          .cast<float>();
  const Eigen::Vector3f g = ground.cast<float>();
  for (int v = 0; v < person_mesh.vertex_count(); ++v)
    person_mesh.vertices.col(v) = turn * (person_mesh.vertices.col(v) - g);
  return Status::Ok();
}

Status Simulation::Impl::PlaceOcclusion(int sequence, int noise_index, double truth_s,
                                        const Camera& camera, SimulatedFrame* out) {
  const ScenarioOcclusion& block = *scenario.occlusion;
  const SequenceSpec& spec = sequences[sequence];
  // per frame, or one draw for the whole sequence (its occluder then moves smoothly with the
  // control alone)
  Rng rng = Rng::Stream(seed + block.seed_offset, static_cast<uint64_t>(sequence),
                        block.per_frame ? static_cast<uint64_t>(noise_index) + 1 : 0);
  const double target = DrawOcclusionTarget(block.target, rng);
  const size_t first = rng.UniformInt(block.kinds.size());
  std::vector<OccluderShape> shapes;
  for (size_t k = 0; k < block.kinds.size(); ++k)
    shapes.push_back(placer->DrawShape(block.kinds[(first + k) % block.kinds.size()], rng));
  out->occlusion_target = target;
  const std::vector<TriangleMesh> fixed = frame_occluders;  // MoveOccluders()' list
  OcclusionView view;
  view.camera = &camera;
  view.amodal = &amodal;
  view.fixed = &fixed;
  view.body = &amodal_body;
  bool posed = false;
  std::optional<PlacedOccluder> best;
  // the drawn kind first; the others only when it cannot reach the target
  for (const OccluderShape& shape : shapes) {
    if (shape.kind == OccluderKind::kPerson && !posed) {
      POSECAST_RETURN_IF_ERROR(PosePerson(sequence, truth_s));
      posed = true;
    }
    view.person = posed ? &person_mesh : nullptr;
    auto placed = placer->Place(view, target, shape);
    if (!placed.ok())
      return placed.status().WithContext(scenario.source + ":" + std::to_string(block.line) +
                                         ": occlusion of sequence '" + spec.name + "' frame " +
                                         std::to_string(noise_index));
    if (!placed->has_value()) break;  // nothing to place
    if (!best || std::abs((*placed)->predicted - target) < std::abs(best->predicted - target))
      best = std::move(placed).value();
    if (std::abs(best->predicted - target) <= block.tolerance / 2) break;
  }
  if (best) {
    out->occluder_kind = OccluderKindName(best->kind);
    frame_occluders.push_back(std::move(best->mesh));
  }
  POSECAST_RETURN_IF_ERROR(renderer->SetOccluders(frame_occluders));
  loaded_sequence = -1;
  return Status::Ok();
}

void Simulation::Impl::MarkSelfOccluding(const TriangleMesh& body, const GeometryFrame& alone,
                                         SimulatedFrame* out) {
  if (!self_caster) {
    auto caster = RayCaster::Create();
    if (!caster.ok()) return;  // no mask values 2 then; everything else stands
    self_caster = std::move(caster).value();
  }
  if (!self_caster->SetStatic({&body}).ok()) return;
  const Camera& cam = out->camera;
  // every body pixel's ray, continued behind the surface it sees
  std::vector<size_t> pixels;
  std::vector<CastRay> rays;
  for (size_t i = 0; i < out->occlusion_mask.size(); ++i) {
    if (out->occlusion_mask[i] == kMaskNone ||
        alone.hit_kind[i] != static_cast<uint8_t>(HitKind::kBody))
      continue;
    CastRay r;
    r.origin = cam.pose.centre.cast<float>();
    r.direction = PixelDirection(cam, static_cast<double>(i % alone.width),
                                 static_cast<double>(i / alone.width))
                      .cast<float>();
    r.tnear = alone.range_m[i] + 1e-3f;
    pixels.push_back(i);
    rays.push_back(r);
  }
  std::vector<float> exit_t(rays.size(), -1.f);
  std::vector<CastHit> hits;
  // layers: out of the surface's limb, then into whatever lies behind it
  for (int layer = 0; layer < 6 && !rays.empty(); ++layer) {
    self_caster->Intersect(rays, &hits, options.threads);
    size_t kept = 0;
    for (size_t k = 0; k < rays.size(); ++k) {
      const CastHit& h = hits[k];
      if (!h.hit()) continue;
      const auto tri = body.triangles.col(h.triangle);
      const Eigen::Vector3f n = (body.vertices.col(tri[1]) - body.vertices.col(tri[0]))
                                    .cross(body.vertices.col(tri[2]) - body.vertices.col(tri[0]));
      if (n.dot(rays[k].direction) > 0) {  // leaving the body
        exit_t[k] = h.t;
      } else if (exit_t[k] >= 0 && h.t - exit_t[k] > kSelfGapM) {
        // a surface of the body behind the one the pixel sees
        uint8_t& m = out->occlusion_mask[pixels[k]];
        if (m == kMaskVisible) m = kMaskSelfOccluding;
        continue;
      }
      rays[kept] = rays[k];
      rays[kept].tnear = h.t + 1e-4f;
      pixels[kept] = pixels[k];
      exit_t[kept] = exit_t[k];
      ++kept;
    }
    rays.resize(kept);
    pixels.resize(kept);
    exit_t.resize(kept);
  }
}

void Simulation::Impl::OcclusionTruth(const GeometryFrame* amodal_frame,
                                      SimulatedFrame* out) const {
  const GeometryFrame& ideal = out->ideal;
  const GeometryFrame& alone = amodal_frame ? *amodal_frame : ideal;
  const size_t n = ideal.pixel_count();
  const auto body = static_cast<uint8_t>(HitKind::kBody);
  const auto occluder = static_cast<uint8_t>(HitKind::kOccluder);
  out->occlusion_mask.assign(n, kMaskNone);
  out->amodal_part.assign(n, 0);
  out->part_pixels.fill(0);
  std::array<int32_t, kBodyPartCount> hidden{};
  int64_t visible_count = 0, hidden_count = 0;
  for (size_t i = 0; i < n; ++i) {
    const bool seen = ideal.hit_kind[i] == body;
    const bool there = alone.pixel_count() == n && alone.hit_kind[i] == body;
    if (seen) {
      out->occlusion_mask[i] = kMaskVisible;
      out->amodal_part[i] = there ? alone.body_part[i] : ideal.body_part[i];
      ++visible_count;
    } else if (there && ideal.hit_kind[i] == occluder) {
      out->occlusion_mask[i] =
          static_cast<uint8_t>(std::min<int>(kMaskOccluderBase + ideal.occluder_id[i], 255));
      out->amodal_part[i] = alone.body_part[i];
      ++hidden_count;
      ++hidden[out->amodal_part[i] % kBodyPartCount];
    } else {
      continue;
    }
    ++out->part_pixels[out->amodal_part[i] % kBodyPartCount];
  }
  for (int p = 0; p < kBodyPartCount; ++p)
    out->part_occluded[p] =
        out->part_pixels[p] ? static_cast<float>(hidden[p]) / out->part_pixels[p] : 0.f;
  out->occluded_fraction =
      hidden_count ? static_cast<double>(hidden_count) / (hidden_count + visible_count) : 0.0;

  const CameraIntrinsics& K = out->camera.intrinsics;
  for (int j = 0; j < kJointCount; ++j) {
    const Eigen::Vector3d& pc = out->joints_camera[j];
    out->joint_part_occluded[j] =
        out->part_occluded[static_cast<int>(JointBodyPart(static_cast<Joint>(j)))];
    JointOcclusion o = JointOcclusion::kOutOfView;
    if (pc.z() > 0) {
      const int u = static_cast<int>(std::lround(out->joints_pixel[j].x()));
      const int v = static_cast<int>(std::lround(out->joints_pixel[j].y()));
      if (u >= 0 && v >= 0 && u < K.width && v < K.height) {
        const size_t i = static_cast<size_t>(v) * K.width + u;
        const uint8_t m = out->occlusion_mask[i];
        if (m != kMaskNone) {
          // the body's own surface at the pixel, occluders aside
          const float surface = m == kMaskVisible ? ideal.depth_m[i] : alone.depth_m[i];
          if (pc.z() - surface > kVisibleSurfaceDepthM)
            o = JointOcclusion::kSelf;
          else
            o = m >= kMaskOccluderBase ? JointOcclusion::kOccluder : JointOcclusion::kVisible;
        } else if (ideal.hit_kind[i] == occluder && ideal.depth_m[i] < pc.z()) {
          o = JointOcclusion::kOccluder;
        }
      }
    }
    out->joint_occlusion[j] = static_cast<uint8_t>(o);
    out->joint_visible[j] = o == JointOcclusion::kVisible;
  }
}

}  // namespace posecast
