// Analytic scenes shared by the renderer tests: meshes built in the camera frame and moved to
// the world, so expected depths are simple.
#pragma once

#include <array>
#include <cmath>
#include <map>
#include <utility>
#include <vector>

#include "posecast/core/camera.h"
#include "posecast/core/joints.h"
#include "posecast/core/triangle_mesh.h"

namespace posecast::testing {

/// A parallelogram origin, origin + ex, origin + ex + ey, origin + ey (world metres), two
/// triangles, every vertex labelled `part`.
inline TriangleMesh Quad(const Eigen::Vector3d& origin, const Eigen::Vector3d& ex,
                         const Eigen::Vector3d& ey, uint8_t part = 0) {
  TriangleMesh m;
  m.vertices.resize(3, 4);
  m.vertices.col(0) = origin.cast<float>();
  m.vertices.col(1) = (origin + ex).cast<float>();
  m.vertices.col(2) = (origin + ex + ey).cast<float>();
  m.vertices.col(3) = (origin + ey).cast<float>();
  m.triangles.resize(3, 2);
  m.triangles.col(0) << 0, 1, 2;
  m.triangles.col(1) << 0, 2, 3;
  m.vertex_part.assign(4, part);
  return m;
}
inline TriangleMesh Quad(const Eigen::Vector3d& origin, const Eigen::Vector3d& ex,
                         const Eigen::Vector3d& ey, BodyPart part) {
  return Quad(origin, ex, ey, static_cast<uint8_t>(part));
}

/// One mesh of several: vertices, triangles (re-indexed) and parts concatenated in order.
inline TriangleMesh Merge(const std::vector<TriangleMesh>& parts) {
  TriangleMesh m;
  int nv = 0, nt = 0;
  for (const auto& p : parts) nv += p.vertex_count(), nt += p.triangle_count();
  m.vertices.resize(3, nv);
  m.triangles.resize(3, nt);
  int v = 0, t = 0;
  for (const auto& p : parts) {
    m.vertices.middleCols(v, p.vertex_count()) = p.vertices;
    for (int i = 0; i < p.triangle_count(); ++i) {
      m.triangles.col(t++) = p.triangles.col(i).array() + static_cast<uint32_t>(v);
    }
    m.vertex_part.insert(m.vertex_part.end(), p.vertex_part.begin(), p.vertex_part.end());
    v += p.vertex_count();
  }
  return m;
}

/// A camera at (0, 0, 1.2) looking along world +X (camera z), image up = world Z.
inline CameraPose TestPose() { return CameraPose::LookAt({0, 0, 1.2}, {5, 0, 1.2}); }

/// A mesh from camera-frame vertices and triangles, moved to the world frame.
inline TriangleMesh MeshInCamera(const CameraPose& pose, const std::vector<Eigen::Vector3d>& v,
                                 const std::vector<std::array<uint32_t, 3>>& t) {
  TriangleMesh m;
  m.vertices.resize(3, v.size());
  for (size_t i = 0; i < v.size(); ++i) m.vertices.col(i) = pose.CameraToWorld(v[i]).cast<float>();
  m.triangles.resize(3, t.size());
  for (size_t i = 0; i < t.size(); ++i)
    for (int k = 0; k < 3; ++k) m.triangles(k, i) = t[i][k];
  return m;
}

/// The rectangle [x0, x1] x [y0, y1] at camera depth z, facing the camera, split into n x n
/// cells (2 triangles each).
inline TriangleMesh CameraRect(const CameraPose& pose, double x0, double x1, double y0, double y1,
                               double z, int n = 1) {
  std::vector<Eigen::Vector3d> v;
  std::vector<std::array<uint32_t, 3>> t;
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) v.emplace_back(x0 + (x1 - x0) * i / n, y0 + (y1 - y0) * j / n, z);
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const uint32_t a = j * (n + 1) + i, b = a + 1, c = a + n + 1, d = c + 1;
      t.push_back({a, c, b});
      t.push_back({b, c, d});
    }
  return MeshInCamera(pose, v, t);
}

/// A large plane through the camera-frame point (0, 0, z), rotated by `tilt_rad` about the
/// camera's y axis (0 = facing the camera).
inline TriangleMesh TiltedPlane(const CameraPose& pose, double z, double tilt_rad,
                                double half = 20.0) {
  const Eigen::Vector3d c(0, 0, z);
  const Eigen::Vector3d ex(std::cos(tilt_rad), 0, std::sin(tilt_rad)), ey(0, 1, 0);
  std::vector<Eigen::Vector3d> v = {c - half * ex - half * ey, c + half * ex - half * ey,
                                    c - half * ex + half * ey, c + half * ex + half * ey};
  return MeshInCamera(pose, v, {{0, 2, 1}, {1, 2, 3}});
}

/// An icosphere of `radius` around camera-frame `centre`, `levels` subdivisions.
inline TriangleMesh IcoSphere(const CameraPose& pose, const Eigen::Vector3d& centre, double radius,
                              int levels) {
  const double g = (1 + std::sqrt(5.0)) / 2;
  std::vector<Eigen::Vector3d> v = {{-1, g, 0}, {1, g, 0}, {-1, -g, 0}, {1, -g, 0},
                                    {0, -1, g}, {0, 1, g}, {0, -1, -g}, {0, 1, -g},
                                    {g, 0, -1}, {g, 0, 1}, {-g, 0, -1}, {-g, 0, 1}};
  for (auto& p : v) p.normalize();
  std::vector<std::array<uint32_t, 3>> t = {
      {0, 11, 5},  {0, 5, 1},  {0, 1, 7},  {0, 7, 10}, {0, 10, 11}, {1, 5, 9}, {5, 11, 4},
      {11, 10, 2}, {10, 7, 6}, {7, 1, 8},  {3, 9, 4},  {3, 4, 2},   {3, 2, 6}, {3, 6, 8},
      {3, 8, 9},   {4, 9, 5},  {2, 4, 11}, {6, 2, 10}, {8, 6, 7},   {9, 8, 1}};
  for (int l = 0; l < levels; ++l) {
    std::map<std::pair<uint32_t, uint32_t>, uint32_t> mid;
    auto midpoint = [&](uint32_t a, uint32_t b) {
      auto key = std::minmax(a, b);
      auto it = mid.find(key);
      if (it != mid.end()) return it->second;
      v.push_back((v[a] + v[b]).normalized());
      return mid[key] = static_cast<uint32_t>(v.size() - 1);
    };
    std::vector<std::array<uint32_t, 3>> next;
    for (const auto& f : t) {
      const uint32_t a = midpoint(f[0], f[1]), b = midpoint(f[1], f[2]), c = midpoint(f[2], f[0]);
      next.push_back({f[0], a, c});
      next.push_back({f[1], b, a});
      next.push_back({f[2], c, b});
      next.push_back({a, b, c});
    }
    t = std::move(next);
  }
  for (auto& p : v) p = centre + radius * p;
  return MeshInCamera(pose, v, t);
}

}  // namespace posecast::testing
