#include "posecast/scenarios/occluders.h"

#include <algorithm>
#include <array>
#include <cmath>

#include "posecast/core/data_paths.h"

namespace posecast {
namespace {

// `part` added to `mesh`, its indices offset past mesh's vertices
void Append(TriangleMesh* mesh, const TriangleMesh& part) {
  const Eigen::Index v0 = mesh->vertices.cols(), t0 = mesh->triangles.cols();
  mesh->vertices.conservativeResize(3, v0 + part.vertices.cols());
  mesh->vertices.rightCols(part.vertices.cols()) = part.vertices;
  mesh->triangles.conservativeResize(3, t0 + part.triangles.cols());
  mesh->triangles.rightCols(part.triangles.cols()) =
      (part.triangles.array() + static_cast<uint32_t>(v0)).matrix();
}

// an axis-aligned box from its extents in the local frame
TriangleMesh Box(double x0, double x1, double y0, double y1, double z0, double z1) {
  return MakeBoxMesh({0.5 * (x0 + x1), 0.5 * (y0 + y1), 0.5 * (z0 + z1)},
                     {x1 - x0, y1 - y0, z1 - z0}, 0);
}

// a prism: an outline in the (x, z) plane, counter-clockwise seen from -y, with a triangulation
// of it (counter-clockwise triples of outline indices), spanning y in [-depth / 2, depth / 2]
TriangleMesh Extrude(const std::vector<Eigen::Vector2d>& outline,
                     const std::vector<std::array<uint32_t, 3>>& cap, double depth_m) {
  const auto n = static_cast<uint32_t>(outline.size());
  TriangleMesh m;
  m.vertices.resize(3, 2 * n);
  for (uint32_t k = 0; k < n; ++k) {
    // front (y < 0) vertices first, then the back ones
    m.vertices.col(k) =
        Eigen::Vector3d(outline[k].x(), -0.5 * depth_m, outline[k].y()).cast<float>();
    m.vertices.col(n + k) =
        Eigen::Vector3d(outline[k].x(), 0.5 * depth_m, outline[k].y()).cast<float>();
  }
  m.triangles.resize(3, static_cast<Eigen::Index>(2 * cap.size() + 2 * n));
  Eigen::Index t = 0;
  auto add = [&](uint32_t a, uint32_t b, uint32_t c) { m.triangles.col(t++) << a, b, c; };
  // counter-clockwise in (x, z) faces -y, so the front cap keeps the order, the back reverses it
  for (const auto& c : cap) {
    add(c[0], c[1], c[2]);
    add(n + c[0], n + c[2], n + c[1]);
  }
  // the outside lies to the right of each counter-clockwise outline edge
  for (uint32_t k = 0; k < n; ++k) {
    const uint32_t k1 = (k + 1) % n;
    add(k, n + k1, k1);
    add(k, n + k, n + k1);
  }
  return m;
}

double Lerp(double a, double b, double s) { return a + s * (b - a); }

}  // namespace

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

TriangleMesh MakeCylinderMesh(double radius_m, double height_m, int segments) {
  POSECAST_CHECK(radius_m > 0 && height_m > 0 && segments >= 3);
  const auto n = static_cast<uint32_t>(segments);
  TriangleMesh m;
  // bottom ring 0..n-1, top ring n..2n-1, bottom centre 2n, top centre 2n+1
  m.vertices.resize(3, 2 * n + 2);
  for (uint32_t k = 0; k < n; ++k) {
    const double a = 2 * M_PI * k / n;
    const double x = radius_m * std::cos(a), y = radius_m * std::sin(a);
    m.vertices.col(k) = Eigen::Vector3d(x, y, 0).cast<float>();
    m.vertices.col(n + k) = Eigen::Vector3d(x, y, height_m).cast<float>();
  }
  m.vertices.col(2 * n) = Eigen::Vector3f(0, 0, 0);
  m.vertices.col(2 * n + 1) = Eigen::Vector3f(0, 0, static_cast<float>(height_m));
  m.triangles.resize(3, 4 * n);
  for (uint32_t k = 0; k < n; ++k) {
    const uint32_t k1 = (k + 1) % n;
    m.triangles.col(4 * k) << k, k1, n + k1;  // side, outward
    m.triangles.col(4 * k + 1) << k, n + k1, n + k;
    m.triangles.col(4 * k + 2) << 2 * n, k1, k;              // bottom, facing -z
    m.triangles.col(4 * k + 3) << 2 * n + 1, n + k, n + k1;  // top, facing +z
  }
  return m;
}

TriangleMesh MakeWallMesh(double width_m, double height_m, double thickness_m) {
  POSECAST_CHECK(width_m > 0 && height_m > 0 && thickness_m > 0);
  return MakeBoxMesh({0, 0, 0.5 * height_m}, {width_m, thickness_m, height_m}, 0);
}

TriangleMesh MakeDoorwayMesh(double total_width_m, double opening_m, double height_m,
                             double opening_height_m, double depth_m) {
  POSECAST_CHECK(total_width_m > 0 && opening_m > 0 && height_m > 0 && opening_height_m > 0 &&
                 depth_m > 0);
  POSECAST_CHECK(opening_m < total_width_m && opening_height_m < height_m);
  const double w = 0.5 * total_width_m, o = 0.5 * opening_m;
  // the upside-down U, counter-clockwise from the outer bottom-left corner
  const std::vector<Eigen::Vector2d> outline = {
      {-w, 0}, {-o, 0}, {-o, opening_height_m}, {o, opening_height_m},
      {o, 0},  {w, 0},  {w, height_m},          {-w, height_m}};
  // the left post, the part above the opening and the right post, two triangles each
  const std::vector<std::array<uint32_t, 3>> cap = {{0, 1, 2}, {0, 2, 7}, {7, 2, 3},
                                                    {7, 3, 6}, {6, 3, 4}, {6, 4, 5}};
  return Extrude(outline, cap, depth_m);
}

TriangleMesh MakeDoorframeMesh(double opening_m, double height_m, double post_width_m,
                               double depth_m, double lintel_m) {
  POSECAST_CHECK(post_width_m > 0 && lintel_m > 0 && lintel_m < height_m);
  return MakeDoorwayMesh(opening_m + 2 * post_width_m, opening_m, height_m, height_m - lintel_m,
                         depth_m);
}

void TransformMesh(TriangleMesh* mesh, const Eigen::Affine3d& t) {
  POSECAST_CHECK(mesh != nullptr);
  const Eigen::Affine3f tf = t.cast<float>();
  for (Eigen::Index v = 0; v < mesh->vertices.cols(); ++v)
    mesh->vertices.col(v) = tf * Eigen::Vector3f(mesh->vertices.col(v));
  // a mirror turns counter-clockwise into clockwise: swap two corners back
  if (t.linear().determinant() < 0) mesh->triangles.row(1).swap(mesh->triangles.row(2));
}

TriangleMesh MakeChairMesh() {
  const double seat = 0.45, half = 0.225, leg = 0.04, top = 0.90;
  TriangleMesh m;
  Append(&m, Box(-half, half, -half, half, seat - 0.04, seat));
  // front legs under the seat, back legs running up into the backrest's posts
  for (const double x : {-half, half - leg}) {
    Append(&m, Box(x, x + leg, -half, -half + leg, 0, seat - 0.04));
    Append(&m, Box(x, x + leg, half - leg, half, 0, top));
  }
  Append(&m, Box(-half + leg, half - leg, half - 0.03, half - 0.01, 0.60, top - 0.02));
  return m;
}

TriangleMesh MakeTableMesh() {
  const double hx = 0.6, hy = 0.4, top = 0.75, board = 0.04, leg = 0.06, inset = 0.04;
  TriangleMesh m;
  Append(&m, Box(-hx, hx, -hy, hy, top - board, top));
  for (const double x : {-hx + inset, hx - inset - leg})
    for (const double y : {-hy + inset, hy - inset - leg})
      Append(&m, Box(x, x + leg, y, y + leg, 0, top - board));
  return m;
}

TriangleMesh MakeCrateMesh() {
  const double h = 0.3, size = 0.6, post = 0.05, slat = 0.12, pitch = 0.24, board = 0.02;
  TriangleMesh m;
  for (const double x : {-h, h - post})
    for (const double y : {-h, h - post}) Append(&m, Box(x, x + post, y, y + post, 0, size));
  const double in = h - post;  // the slats run between the posts, flush with their outer faces
  for (int k = 0; k < 3; ++k) {
    const double z0 = k * pitch, z1 = z0 + slat;
    Append(&m, Box(-in, in, -h, -h + board, z0, z1));  // front
    Append(&m, Box(-in, in, h - board, h, z0, z1));    // back
    Append(&m, Box(-h, -h + board, -in, in, z0, z1));  // left
    Append(&m, Box(h - board, h, -in, in, z0, z1));    // right
  }
  Append(&m, Box(-in, in, -in, in, 0, board));  // the bottom board
  return m;
}

TriangleMesh MakeCabinetMesh() {
  const double hx = 0.45, hy = 0.2, top = 1.8, side = 0.02, back = 0.01, board = 0.02;
  TriangleMesh m;
  Append(&m, Box(-hx, -hx + side, -hy, hy, 0, top));  // left side
  Append(&m, Box(hx - side, hx, -hy, hy, 0, top));    // right side
  const double in = hx - side;
  Append(&m, Box(-in, in, hy - back, hy, 0, top));  // the back, flush with the sides
  // the bottom, three shelves and the top, between the sides and in front of the back
  for (const double z : {0.0, 0.44, 0.88, 1.32, top - board})
    Append(&m, Box(-in, in, -hy, hy - back, z, z + board));
  return m;
}

std::vector<std::string> ShippedPropFiles() {
  return {DataPath("props/chair.glb"), DataPath("props/table.glb"), DataPath("props/crate.glb"),
          DataPath("props/cabinet.glb")};
}

void OccluderWaypointPoseAt(const OccluderMotion& motion, double t, Eigen::Vector3d* position,
                            double* yaw_deg) {
  const std::vector<OccluderWaypoint>& w = motion.waypoints;
  POSECAST_CHECK(!w.empty() && position != nullptr && yaw_deg != nullptr);
  if (t <= w.front().time_s || w.size() == 1) {
    *position = w.front().position;
    *yaw_deg = w.front().yaw_deg;
    return;
  }
  if (t >= w.back().time_s) {
    *position = w.back().position;
    *yaw_deg = w.back().yaw_deg;
    return;
  }
  // the segment [w[i - 1], w[i]] that holds t
  const auto it =
      std::upper_bound(w.begin(), w.end(), t,
                       [](double time, const OccluderWaypoint& p) { return time < p.time_s; });
  const OccluderWaypoint& b = *it;
  const OccluderWaypoint& a = *(it - 1);
  const double s = (t - a.time_s) / (b.time_s - a.time_s);
  *position = a.position + s * (b.position - a.position);
  *yaw_deg = Lerp(a.yaw_deg, b.yaw_deg, s);
}

Eigen::Affine3d OccluderMotionAt(const ScenarioOccluder& occluder, double t) {
  const OccluderMotion& m = occluder.motion;
  switch (m.kind) {
    case OccluderMotion::Kind::kStatic: return Eigen::Affine3d::Identity();
    case OccluderMotion::Kind::kVelocity:
      return Eigen::Affine3d(Eigen::Translation3d(t * m.velocity_m_s));
    case OccluderMotion::Kind::kWaypoints: {
      Eigen::Vector3d p0, p;
      double yaw0 = 0, yaw = 0;
      OccluderWaypointPoseAt(m, 0, &p0, &yaw0);
      OccluderWaypointPoseAt(m, t, &p, &yaw);
      return Eigen::Translation3d(p) *
             Eigen::AngleAxisd((yaw - yaw0) * M_PI / 180, Eigen::Vector3d::UnitZ()) *
             Eigen::Translation3d(-p0);
    }
  }
  return Eigen::Affine3d::Identity();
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
