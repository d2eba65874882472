// Occluder geometry: boxes, rectangles, cylinders, walls, doorframes and the shipped furniture
// props as triangle meshes; where a moving scenario occluder is at time t; and a generator that
// places random boxes between a sensor and a person until a target fraction of the body is
// hidden.
//
// The shape builders below (cylinder, wall, doorframe, doorway, props) work in a local frame:
// metres, Z up, the origin at the centre of the footprint on the floor (z = 0 at the bottom).
// Their meshes are closed (every edge is shared by exactly two triangles) and outward-facing
// (counter-clockwise seen from outside), with empty vertex_part; TransformMesh places them.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "posecast/core/camera.h"
#include "posecast/core/rng.h"
#include "posecast/core/status.h"
#include "posecast/core/triangle_mesh.h"
#include "posecast/scenarios/scenario.h"

namespace posecast {

/// A box of `size_m` (x, y, z extents, metres) centred at `centre`, turned by `yaw_deg` about
/// world Z; 12 outward-facing triangles.
TriangleMesh MakeBoxMesh(const Eigen::Vector3d& centre, const Eigen::Vector3d& size_m,
                         double yaw_deg);

/// A two-sided rectangle of width x height metres centred at `centre` with unit normal `normal`:
/// width runs horizontally (normal x Z), height along the remaining axis (Z for a wall).
TriangleMesh MakeRectangleMesh(const Eigen::Vector3d& centre, double width_m, double height_m,
                               const Eigen::Vector3d& normal);

/// A capped cylinder of `radius_m` and `height_m` standing on z = 0 around the local Z axis: a
/// prism over the regular `segments`-gon inscribed in the circle (vertex k at angle 2 pi k /
/// segments from +x), so its volume is (segments / 2) sin(2 pi / segments) r^2 h, 1.1 % below
/// pi r^2 h at 24 segments. 2 segments + 2 vertices and 4 segments
/// triangles. radius_m > 0,
/// height_m > 0 and segments >= 3 are preconditions.
TriangleMesh MakeCylinderMesh(double radius_m, double height_m, int segments = 24);

/// A wall: a box `width_m` along local x, `thickness_m` along local y and `height_m` tall,
/// standing on z = 0 and centred on the origin; 8 vertices, 12 triangles. All three > 0
/// (precondition).
TriangleMesh MakeWallMesh(double width_m, double height_m, double thickness_m);

/// A wall of `total_width_m` (local x, centred) and `height_m` with a door opening cut out of it:
/// the opening is `opening_m` wide, centred on x = 0, and rises from the floor to
/// `opening_height_m`; the wall is `depth_m` thick along local y (centred). One closed prism of
/// the upside-down U outline: 16 vertices, 28 triangles, volume
/// (total_width_m height_m - opening_m opening_height_m) depth_m. Preconditions: all > 0,
/// opening_m < total_width_m, opening_height_m < height_m.
TriangleMesh MakeDoorwayMesh(double total_width_m, double opening_m, double height_m,
                             double opening_height_m, double depth_m);

/// A doorframe: two posts `post_width_m` wide either side of an opening `opening_m` wide
/// (centred on x = 0), `height_m` tall, joined by a lintel `lintel_m` deep at the top, so the
/// opening is `height_m - lintel_m` tall and the frame `opening_m + 2 post_width_m` wide; the
/// frame is `depth_m` along local y. MakeDoorwayMesh(opening_m + 2 post_width_m, opening_m,
/// height_m, height_m - lintel_m, depth_m). Preconditions: all > 0, lintel_m < height_m.
TriangleMesh MakeDoorframeMesh(double opening_m, double height_m, double post_width_m,
                               double depth_m, double lintel_m);

/// Applies `t` to every vertex (x' = t x). A transform that mirrors (negative determinant)
/// also reverses every triangle's winding, so an outward-facing mesh stays outward-facing.
/// vertex_part is unchanged.
void TransformMesh(TriangleMesh* mesh, const Eigen::Affine3d& t);

/// The shipped props as built (data/props/*.glb are these meshes, written by posecast_make_props),
/// each a union of boxes in the local frame above, its front towards -y:
/// a chair: 0.45 x 0.45 m seat 0.45 m high, four 4 cm legs, a backrest on the +y side, 0.90 m
/// tall overall (72 triangles);
TriangleMesh MakeChairMesh();
/// a table: a 1.2 x 0.8 m top (x by y) 4 cm thick at 0.75 m, four 6 cm legs (60 triangles);
TriangleMesh MakeTableMesh();
/// an open slatted crate: 0.6 m cube, four corner posts, three 12 cm slats per side with 12 cm
/// gaps, a bottom board, no lid (204 triangles);
TriangleMesh MakeCrateMesh();
/// a bookcase: 0.9 x 0.4 m (x by y), 1.8 m tall, two sides, a back panel on the +y side, a
/// bottom, three shelves and a top (96 triangles): tall enough to hide most of a person.
TriangleMesh MakeCabinetMesh();

/// The shipped furniture props' files, DataPath("props/chair.glb"), ("props/table.glb"),
/// ("props/crate.glb"), ("props/cabinet.glb"): glTF (Y up in the file; LoadTriangleMesh turns them
/// Z up), metres, standing on z = 0 with the footprint centred on the origin.
std::vector<std::string> ShippedPropFiles();

/// The rigid displacement of a scenario occluder at time `t` seconds from the start of the
/// sequence: the transform to apply (TransformMesh) to its mesh as built from `position`,
/// `yaw_deg`, `normal` and `scale`, which is its pose at t = 0. Identity for a static occluder
/// and at t = 0. Velocity: a translation by velocity_m_s t. Waypoints: position p(t) and yaw
/// y(t) interpolated linearly between the waypoints (clamped before the first and after the
/// last), D(t) = Translation(p(t)) RotZ(y(t) - y(0)) Translation(-p(0)).
Eigen::Affine3d OccluderMotionAt(const ScenarioOccluder& occluder, double t);

/// The position and yaw (degrees) of a waypoints path at time `t`, linear between waypoints and
/// clamped outside them; the yaw is 0 when the waypoints give none. `motion` has waypoints.
void OccluderWaypointPoseAt(const OccluderMotion& motion, double t, Eigen::Vector3d* position,
                            double* yaw_deg);

/// Options of the random occluder generator.
struct RandomOccluderOptions {
  int max_count = 3;                          ///< boxes at most
  double target_fraction = 0.3;               ///< fraction of the body's pixels to hide, (0, 1]
  double size_min_m = 0.2, size_max_m = 0.6;  ///< box width and height range, metres
  int tries_per_box = 8;  ///< candidates drawn per box; the closest to target wins
};

/// Measures the occluded fraction of the body for a candidate set of occluders.
using OcclusionMeter = std::function<StatusOr<double>(const std::vector<TriangleMesh>&)>;

/// Places up to max_count boxes standing on the floor between the sensor at `camera` and the
/// person around `body_centre` (world metres), each at 35-75 % of the way, until `meter`
/// reports at least target_fraction. Each box is the candidate (of tries_per_box drawn from
/// `rng`) whose fraction comes closest to the target. Returns the boxes; `reached` receives the
/// fraction measured with them.
StatusOr<std::vector<TriangleMesh>> GenerateRandomOccluders(const CameraPose& camera,
                                                            const Eigen::Vector3d& body_centre,
                                                            const RandomOccluderOptions& options,
                                                            const OcclusionMeter& meter, Rng& rng,
                                                            double* reached);

}  // namespace posecast
