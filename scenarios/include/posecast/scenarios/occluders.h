// Occluder geometry: boxes and rectangles as triangle meshes, and a generator that places random
// boxes between a sensor and a person until a target fraction of the body is hidden.
#pragma once

#include <cstdint>
#include <functional>
#include <vector>

#include <Eigen/Core>

#include "posecast/core/camera.h"
#include "posecast/core/rng.h"
#include "posecast/core/status.h"
#include "posecast/core/triangle_mesh.h"

namespace posecast {

/// A box of `size_m` (x, y, z extents, metres) centred at `centre`, turned by `yaw_deg` about
/// world Z; 12 outward-facing triangles.
TriangleMesh MakeBoxMesh(const Eigen::Vector3d& centre, const Eigen::Vector3d& size_m,
                         double yaw_deg);

/// A two-sided rectangle of width x height metres centred at `centre` with unit normal `normal`:
/// width runs horizontally (normal x Z), height along the remaining axis (Z for a wall).
TriangleMesh MakeRectangleMesh(const Eigen::Vector3d& centre, double width_m, double height_m,
                               const Eigen::Vector3d& normal);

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
