#include "posecast/scenarios/occluders.h"

#include <cmath>

namespace posecast {

TriangleMesh MakeBoxMesh(const Eigen::Vector3d& centre, const Eigen::Vector3d& size_m,
                         double yaw_deg) {
  const Eigen::Matrix3d r =
      Eigen::AngleAxisd(yaw_deg * M_PI / 180.0, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  TriangleMesh m;
  m.vertices.resize(3, 8);
  for (int i = 0; i < 8; ++i) {
    const Eigen::Vector3d corner((i & 1) ? 0.5 : -0.5, (i & 2) ? 0.5 : -0.5, (i & 4) ? 0.5 : -0.5);
    m.vertices.col(i) = (centre + r * corner.cwiseProduct(size_m)).cast<float>();
  }
  // two counter-clockwise triangles per face, seen from outside
  static const uint32_t kFaces[12][3] = {{0, 2, 3}, {0, 3, 1}, {4, 5, 7}, {4, 7, 6},
                                         {0, 1, 5}, {0, 5, 4}, {2, 6, 7}, {2, 7, 3},
                                         {0, 4, 6}, {0, 6, 2}, {1, 3, 7}, {1, 7, 5}};
  m.triangles.resize(3, 12);
  for (int t = 0; t < 12; ++t)
    for (int k = 0; k < 3; ++k) m.triangles(k, t) = kFaces[t][k];
  return m;
}

TriangleMesh MakeRectangleMesh(const Eigen::Vector3d& centre, double width_m, double height_m,
                               const Eigen::Vector3d& normal) {
  const Eigen::Vector3d n = normal.normalized();
  Eigen::Vector3d u = n.cross(Eigen::Vector3d::UnitZ());
  if (u.norm() < 1e-6) u = Eigen::Vector3d::UnitX();
  u.normalize();
  const Eigen::Vector3d v = n.cross(u).normalized();
  TriangleMesh m;
  m.vertices.resize(3, 4);
  m.vertices.col(0) = (centre - 0.5 * width_m * u - 0.5 * height_m * v).cast<float>();
  m.vertices.col(1) = (centre + 0.5 * width_m * u - 0.5 * height_m * v).cast<float>();
  m.vertices.col(2) = (centre + 0.5 * width_m * u + 0.5 * height_m * v).cast<float>();
  m.vertices.col(3) = (centre - 0.5 * width_m * u + 0.5 * height_m * v).cast<float>();
  // both sides, so it hides from either direction
  m.triangles.resize(3, 4);
  m.triangles << 0, 0, 0, 0,  //
      1, 2, 2, 3,             //
      2, 3, 1, 2;
  return m;
}

StatusOr<std::vector<TriangleMesh>> GenerateRandomOccluders(const CameraPose& camera,
                                                            const Eigen::Vector3d& body_centre,
                                                            const RandomOccluderOptions& options,
                                                            const OcclusionMeter& meter, Rng& rng,
                                                            double* reached) {
  if (!(options.target_fraction > 0 && options.target_fraction <= 1))
    return InvalidArgumentError("'target_fraction' must be in (0, 1], got " +
                                std::to_string(options.target_fraction));
  if (!(options.size_min_m > 0 && options.size_max_m >= options.size_min_m))
    return InvalidArgumentError("occluder sizes must satisfy 0 < min <= max");
  const Eigen::Vector3d eye = camera.centre;
  Eigen::Vector3d to_body = body_centre - eye;
  to_body.z() = 0;
  const double distance = to_body.norm();
  if (distance < 0.5) return InvalidArgumentError("the sensor stands within 0.5 m of the body");
  const Eigen::Vector3d ahead = to_body / distance;
  const Eigen::Vector3d side(-ahead.y(), ahead.x(), 0);
  const double yaw_deg = std::atan2(ahead.y(), ahead.x()) * 180.0 / M_PI;

  std::vector<TriangleMesh> chosen;
  double fraction = 0;
  for (int box = 0; box < options.max_count && fraction < options.target_fraction; ++box) {
    double best_gap = INFINITY, best_fraction = fraction;
    TriangleMesh best;
    for (int attempt = 0; attempt < options.tries_per_box; ++attempt) {
      // a box standing on the floor, across the line of sight, some way towards the person
      const double along = rng.Uniform(0.35, 0.75) * distance;
      const double width = rng.Uniform(options.size_min_m, options.size_max_m);
      const double height = rng.Uniform(options.size_min_m, 2.5 * options.size_max_m);
      const double depth = rng.Uniform(0.05, 0.3);
      const double lateral = rng.Uniform(-0.4, 0.4);
      Eigen::Vector3d centre = eye + along * ahead + lateral * side;
      centre.z() = 0.5 * height;
      std::vector<TriangleMesh> candidate = chosen;
      candidate.push_back(MakeBoxMesh(centre, {depth, width, height}, yaw_deg));
      POSECAST_ASSIGN_OR_RETURN(const double f, meter(candidate));
      const double gap = std::abs(f - options.target_fraction);
      // prefer progress towards the target; among candidates, the one that lands closest
      if (f > fraction && gap < best_gap) {
        best_gap = gap;
        best_fraction = f;
        best = candidate.back();
      }
    }
    if (best_gap == INFINITY) continue;  // nothing drawn hid anything more
    chosen.push_back(std::move(best));
    fraction = best_fraction;
  }
  if (reached) *reached = fraction;
  return chosen;
}

}  // namespace posecast
