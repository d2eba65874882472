#include "posecast/renderer/ray_caster.h"

#include "posecast/core/parallel.h"

#include <embree3/rtcore.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

namespace posecast {

struct RayCaster::Impl {
  RTCDevice device = nullptr;
  RTCScene top = nullptr;
  RTCScene movable_scene = nullptr;
  std::vector<unsigned> static_ids;
  bool has_static = false, has_movable = false;
  // world-to-local of each placement of the movable mesh, and its normal matrix
  std::vector<Eigen::Affine3f> to_local;
  std::vector<Eigen::Matrix3f> normal_to_world;
  std::string error;

  ~Impl() {
    if (movable_scene) rtcReleaseScene(movable_scene);
    if (top) rtcReleaseScene(top);
    if (device) rtcReleaseDevice(device);
  }
};

namespace {

void OnError(void* user, RTCError code, const char* text) {
  auto* error = static_cast<std::string*>(user);
  if (error->empty())
    *error = "Embree error " + std::to_string(static_cast<int>(code)) + ": " + (text ? text : "");
}

RTCGeometry MakeTriangles(RTCDevice device, const TriangleMesh& mesh) {
  RTCGeometry g = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_TRIANGLE);
  auto* v = static_cast<float*>(rtcSetNewGeometryBuffer(
      g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float),
      static_cast<size_t>(mesh.vertex_count()) + 1));  // one vertex of padding for SSE loads
  for (int i = 0; i < mesh.vertex_count(); ++i)
    for (int k = 0; k < 3; ++k) v[3 * i + k] = mesh.vertices(k, i);
  v[3 * mesh.vertex_count()] = v[3 * mesh.vertex_count() + 1] = v[3 * mesh.vertex_count() + 2] = 0;
  auto* idx = static_cast<uint32_t*>(
      rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 3 * sizeof(uint32_t),
                              static_cast<size_t>(mesh.triangle_count())));
  for (int t = 0; t < mesh.triangle_count(); ++t)
    for (int k = 0; k < 3; ++k) idx[3 * t + k] = mesh.triangles(k, t);
  rtcCommitGeometry(g);
  return g;
}

Status CheckMesh(const TriangleMesh& mesh, const std::string& what) {
  if (!mesh.vertices.allFinite()) return InvalidArgumentError(what + " has a non-finite vertex");
  for (int t = 0; t < mesh.triangle_count(); ++t)
    for (int k = 0; k < 3; ++k)
      if (mesh.triangles(k, t) >= static_cast<uint32_t>(mesh.vertex_count()))
        return InvalidArgumentError(what + ": triangle " + std::to_string(t) + " names vertex " +
                                    std::to_string(mesh.triangles(k, t)) + " of " +
                                    std::to_string(mesh.vertex_count()));
  return Status::Ok();
}

// scenes rebuilt often and small: a dynamic scene's low-quality build is the cheap one
RTCScene NewScene(RTCDevice device) {
  RTCScene scene = rtcNewScene(device);
  rtcSetSceneFlags(scene, RTC_SCENE_FLAG_DYNAMIC);
  rtcSetSceneBuildQuality(scene, RTC_BUILD_QUALITY_LOW);
  return scene;
}

void SetUpRay(const CastRay& r, RTCRay* ray) {
  ray->org_x = r.origin.x();
  ray->org_y = r.origin.y();
  ray->org_z = r.origin.z();
  ray->dir_x = r.direction.x();
  ray->dir_y = r.direction.y();
  ray->dir_z = r.direction.z();
  ray->tnear = r.tnear;
  ray->tfar = r.tfar;
  ray->time = 0.f;
  ray->mask = 0xFFFFFFFFu;
  ray->id = 0;
  ray->flags = 0;
}

}  // namespace

Eigen::Vector3d PixelDirection(const Camera& camera, double u, double v) {
  return (camera.pose.R.transpose() * camera.intrinsics.Unproject(u, v)).normalized();
}

RayCaster::RayCaster(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
RayCaster::~RayCaster() = default;

StatusOr<std::unique_ptr<RayCaster>> RayCaster::Create() {
  auto impl = std::make_unique<Impl>();
  // one thread: the caller parallelises over frames or not at all
  impl->device = rtcNewDevice("threads=1");
  if (!impl->device) return InternalError("Embree: cannot create a device for the ray caster");
  rtcSetDeviceErrorFunction(impl->device, &OnError, &impl->error);
  impl->top = NewScene(impl->device);
  impl->movable_scene = NewScene(impl->device);
  rtcCommitScene(impl->movable_scene);
  std::unique_ptr<RayCaster> caster(new RayCaster(std::move(impl)));
  POSECAST_RETURN_IF_ERROR(caster->Commit());
  return caster;
}

Status RayCaster::Commit() {
  rtcCommitScene(impl_->top);
  if (!impl_->error.empty()) {
    std::string e;
    e.swap(impl_->error);
    return InternalError(e);
  }
  return Status::Ok();
}

Status RayCaster::SetStatic(const std::vector<const TriangleMesh*>& meshes) {
  for (size_t i = 0; i < meshes.size(); ++i)
    POSECAST_RETURN_IF_ERROR(CheckMesh(*meshes[i], "static mesh " + std::to_string(i)));
  for (unsigned id : impl_->static_ids) rtcDetachGeometry(impl_->top, id);
  impl_->static_ids.clear();
  for (size_t i = 0; i < meshes.size(); ++i) {
    if (meshes[i]->triangle_count() == 0) {
      impl_->static_ids.push_back(RTC_INVALID_GEOMETRY_ID);
      continue;
    }
    RTCGeometry g = MakeTriangles(impl_->device, *meshes[i]);
    // geometry ids are the static indices: attached in order, after detaching, with ids given
    rtcAttachGeometryByID(impl_->top, g, static_cast<unsigned>(i));
    rtcReleaseGeometry(g);
    impl_->static_ids.push_back(static_cast<unsigned>(i));
  }
  impl_->static_ids.erase(
      std::remove(impl_->static_ids.begin(), impl_->static_ids.end(), RTC_INVALID_GEOMETRY_ID),
      impl_->static_ids.end());
  impl_->has_static = !impl_->static_ids.empty();
  return Commit();
}

Status RayCaster::SetMovable(const TriangleMesh& mesh) {
  POSECAST_RETURN_IF_ERROR(CheckMesh(mesh, "movable mesh"));
  rtcReleaseScene(impl_->movable_scene);
  impl_->movable_scene = NewScene(impl_->device);
  impl_->has_movable = mesh.triangle_count() > 0;
  if (impl_->has_movable) {
    RTCGeometry g = MakeTriangles(impl_->device, mesh);
    rtcAttachGeometry(impl_->movable_scene, g);
    rtcReleaseGeometry(g);
  }
  rtcCommitScene(impl_->movable_scene);
  POSECAST_RETURN_IF_ERROR(Place(Eigen::Affine3d::Identity()));
  return Commit();
}

Status RayCaster::Place(const Eigen::Affine3d& transform) {
  return Place(std::vector<Eigen::Affine3d>{transform});
}

Status RayCaster::Place(const std::vector<Eigen::Affine3d>& placements) {
  impl_->to_local.clear();
  impl_->normal_to_world.clear();
  for (const Eigen::Affine3d& t : placements) {
    if (!t.matrix().allFinite() || std::abs(t.linear().determinant()) < 1e-12)
      return InvalidArgumentError("a non-finite or singular placement of the movable mesh");
    // a ray hits t(mesh) where t^-1(ray) hits the mesh, at the same parameter
    impl_->to_local.push_back(t.inverse().cast<float>());
    impl_->normal_to_world.push_back(t.linear().inverse().transpose().cast<float>());
  }
  return Status::Ok();
}

void RayCaster::Occluded(const std::vector<CastRay>& rays, std::vector<uint8_t>* out,
                         int threads) const {
  out->assign(rays.size(), 0);
  ParallelFor(
      rays.size(), [&](size_t i0, size_t i1) { OccludedRange(rays, i0, i1, out); }, threads, 1024);
}

void RayCaster::OccludedRange(const std::vector<CastRay>& rays, size_t i0, size_t i1,
                              std::vector<uint8_t>* out) const {
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  for (size_t i = i0; i < i1; ++i) {
    RTCRay ray;
    if (impl_->has_static) {
      SetUpRay(rays[i], &ray);
      rtcOccluded1(impl_->top, &context, &ray);
      if (ray.tfar < 0) {  // Embree sets tfar to -inf on a hit
        (*out)[i] = 1;
        continue;
      }
    }
    if (!impl_->has_movable) continue;
    for (const Eigen::Affine3f& t : impl_->to_local) {
      CastRay local = rays[i];
      local.origin = t * rays[i].origin;
      local.direction = t.linear() * rays[i].direction;
      SetUpRay(local, &ray);
      rtcOccluded1(impl_->movable_scene, &context, &ray);
      if (ray.tfar < 0) {
        (*out)[i] = 1;
        break;
      }
    }
  }
}

void RayCaster::Intersect(const std::vector<CastRay>& rays, std::vector<CastHit>* out,
                          int threads) const {
  out->assign(rays.size(), CastHit{});
  ParallelFor(
      rays.size(), [&](size_t i0, size_t i1) { IntersectRange(rays, i0, i1, out); }, threads, 512);
}

void RayCaster::IntersectRange(const std::vector<CastRay>& rays, size_t i0, size_t i1,
                               std::vector<CastHit>* out) const {
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  for (size_t i = i0; i < i1; ++i) {
    CastHit& h = (*out)[i];
    RTCRayHit rh;
    if (impl_->has_static) {
      SetUpRay(rays[i], &rh.ray);
      rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
      rtcIntersect1(impl_->top, &context, &rh);
      if (rh.hit.geomID != RTC_INVALID_GEOMETRY_ID) {
        h.t = rh.ray.tfar;
        h.mesh = static_cast<int>(rh.hit.geomID);
        h.triangle = static_cast<int>(rh.hit.primID);
        h.normal = Eigen::Vector3f(rh.hit.Ng_x, rh.hit.Ng_y, rh.hit.Ng_z);
      }
    }
    if (!impl_->has_movable) continue;
    for (size_t k = 0; k < impl_->to_local.size(); ++k) {
      CastRay local = rays[i];
      local.origin = impl_->to_local[k] * rays[i].origin;
      local.direction = impl_->to_local[k].linear() * rays[i].direction;
      if (h.hit()) local.tfar = std::min(local.tfar, h.t);
      SetUpRay(local, &rh.ray);
      rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
      rtcIntersect1(impl_->movable_scene, &context, &rh);
      if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) continue;
      h.t = rh.ray.tfar;
      h.mesh = kMovableMesh;
      h.triangle = static_cast<int>(rh.hit.primID);
      h.normal = impl_->normal_to_world[k] * Eigen::Vector3f(rh.hit.Ng_x, rh.hit.Ng_y, rh.hit.Ng_z);
    }
  }
}

}  // namespace posecast
