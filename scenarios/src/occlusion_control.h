// Private to the scenarios module: the placement of controlled occluders (occlusion.h). One
// OcclusionPlacer per Simulation; Place() is a pure function of its arguments.
#pragma once

#include <memory>
#include <optional>
#include <vector>

#include "posecast/core/camera.h"
#include "posecast/core/rng.h"
#include "posecast/core/status.h"
#include "posecast/core/triangle_mesh.h"
#include "posecast/renderer/ray_caster.h"
#include "posecast/renderer/renderer.h"
#include "posecast/scenarios/scenario.h"

namespace posecast {

/// What a placement sees of one frame.
struct OcclusionView {
  const Camera* camera = nullptr;
  /// The body alone at the frame's truth instant through the pixel centres (no occluders).
  const GeometryFrame* amodal = nullptr;
  /// The occluders already in the scene (world): the sequence's static and moving ones.
  const std::vector<TriangleMesh>* fixed = nullptr;
  /// The second person's posed mesh in its own frame (feet at z = 0 under the hips, facing +x),
  /// for OccluderKind::kPerson; nullptr when the block has no person.
  const TriangleMesh* person = nullptr;
  /// The body's mesh at the truth instant (world): occluders keep clear of all of it, seen or
  /// not; nullptr = clear of the seen pixels only.
  const TriangleMesh* body = nullptr;
};

/// The shape of an occluder, drawn once per frame or per sequence: everything but the control.
struct OccluderShape {
  OccluderKind kind = OccluderKind::kBox;
  double along = 0.5;        ///< share of the way from the sensor to the parts
  int side = 1;              ///< +1 / -1: the lateral side a sliding occluder comes from
  bool rise = false;         ///< the control is the height (floor-standing kinds)
  bool floating = false;     ///< box, cylinder: span the parts' heights, not the floor up
  double width_factor = 1;   ///< box, cylinder, wall: lateral size against the parts' spread
  double depth_m = 0.4;      ///< box: extent along the line of sight; wall: its thickness
  double height_factor = 1;  ///< sliding kinds: height against the parts' top on its plane
  int furniture = 0;         ///< index into the furniture meshes
  double scale = 1;          ///< furniture
  double yaw_deg = 0;        ///< furniture and person: turn about Z against the lateral axis
  double door_shift = 0;     ///< doorframe: the opening's lateral shift, metres at the body
};

/// A placed occluder.
struct PlacedOccluder {
  TriangleMesh mesh;  ///< world
  OccluderKind kind = OccluderKind::kBox;
  double predicted = 0;  ///< the occluded fraction the placement measured with it
};

class OcclusionPlacer {
 public:
  /// `furniture`: the meshes furniture draws from (metres, standing on z = 0, centred);
  /// `threads`: workers tracing the candidates' rays (0 = DefaultThreadCount()).
  static StatusOr<std::unique_ptr<OcclusionPlacer>> Create(const ScenarioOcclusion& block,
                                                           std::vector<TriangleMesh> furniture,
                                                           int threads);

  /// Draws a shape of `kind` from `rng`.
  OccluderShape DrawShape(OccluderKind kind, Rng& rng) const;

  /// Places an occluder of `shape` so that the occluded fraction of the view's body comes
  /// within the block's tolerance of `target`; when it cannot (the target is out of the kind's
  /// reach), the occluder closest to it. Nothing (nullopt) for a target the fixed occluders
  /// already meet or for a view without body pixels.
  StatusOr<std::optional<PlacedOccluder>> Place(const OcclusionView& view, double target,
                                                const OccluderShape& shape);

 private:
  OcclusionPlacer() = default;
  ScenarioOcclusion block_;
  std::vector<TriangleMesh> furniture_;
  std::unique_ptr<RayCaster> caster_;
  int threads_ = 1;
  bool legs_only_ = false;  ///< every aimed-at part is in the legs group
};

}  // namespace posecast
