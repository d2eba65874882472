// A small Embree scene for arbitrary rays: static meshes in world coordinates plus one movable
// mesh placed by affine transforms (one or several copies), which cost nothing to move: the rays
// are taken into the mesh's frame instead (a ray meets t(mesh) where t^-1(ray) meets the mesh,
// at the same parameter), so no BVH is rebuilt. posecast's occlusion placement asks it which
// body rays a candidate occluder would block, and follows rays through the body for
// self-occlusion.
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "posecast/core/camera.h"
#include "posecast/core/status.h"
#include "posecast/core/triangle_mesh.h"

namespace posecast {

/// One ray: origin, direction (any length: t is in its units) and the open interval of t.
struct CastRay {
  Eigen::Vector3f origin = Eigen::Vector3f::Zero();
  Eigen::Vector3f direction = Eigen::Vector3f::UnitZ();
  float tnear = 0, tfar = 1e30f;
};

/// The unit world direction from `camera`'s centre through pixel (u, v) (pixel centres at
/// integers): a ray's parameter along it is the range.
Eigen::Vector3d PixelDirection(const Camera& camera, double u, double v);

/// The first hit of a ray.
struct CastHit {
  float t = -1;   ///< < 0: no hit
  int mesh = -1;  ///< static mesh index, or kMovableMesh
  int triangle = -1;
  Eigen::Vector3f normal = Eigen::Vector3f::Zero();  ///< geometric normal, world, not unit
  bool hit() const { return t >= 0; }
};

class RayCaster {
 public:
  static constexpr int kMovableMesh = 1 << 20;

  static StatusOr<std::unique_ptr<RayCaster>> Create();
  ~RayCaster();
  RayCaster(const RayCaster&) = delete;
  RayCaster& operator=(const RayCaster&) = delete;

  /// Replaces the static meshes (world coordinates); mesh i reports index i.
  Status SetStatic(const std::vector<const TriangleMesh*>& meshes);
  /// Replaces the movable mesh (its own coordinates); empty mesh = none. It stays where the
  /// last Place() put it (identity at first).
  Status SetMovable(const TriangleMesh& mesh);
  /// Moves the movable mesh: world = transform * local. Non-finite or singular transforms are
  /// errors.
  Status Place(const Eigen::Affine3d& transform);
  /// Places several copies of the movable mesh, one per transform.
  Status Place(const std::vector<Eigen::Affine3d>& placements);

  /// Whether each ray hits anything in (tnear, tfar): out[i] = 1 or 0. `threads` workers
  /// (0 = DefaultThreadCount()); each ray's answer is its own, whatever the schedule.
  void Occluded(const std::vector<CastRay>& rays, std::vector<uint8_t>* out, int threads = 1) const;
  /// The first hit of each ray in (tnear, tfar).
  void Intersect(const std::vector<CastRay>& rays, std::vector<CastHit>* out,
                 int threads = 1) const;

 private:
  struct Impl;
  explicit RayCaster(std::unique_ptr<Impl> impl);
  Status Commit();
  void OccludedRange(const std::vector<CastRay>& rays, size_t i0, size_t i1,
                     std::vector<uint8_t>* out) const;
  void IntersectRange(const std::vector<CastRay>& rays, size_t i0, size_t i1,
                      std::vector<CastHit>* out) const;
  std::unique_ptr<Impl> impl_;
};

}  // namespace posecast
