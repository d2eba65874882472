// A triangle mesh in world coordinates: what the renderer consumes and bodies produce.
#pragma once

#include <cstdint>
#include <vector>

#include <Eigen/Core>

namespace posecast {

/// Vertices in metres in the posecast world frame (right-handed, Z up, floor at z = 0),
/// triangles as counter-clockwise vertex index triples seen from outside.
struct TriangleMesh {
  /// 3 x N vertex positions, metres.
  Eigen::Matrix3Xf vertices;
  /// 3 x M vertex indices.
  Eigen::Matrix<uint32_t, 3, Eigen::Dynamic> triangles;
  /// Optional per-vertex body part (BodyPart values), empty or of size N.
  std::vector<uint8_t> vertex_part;

  int vertex_count() const { return static_cast<int>(vertices.cols()); }
  int triangle_count() const { return static_cast<int>(triangles.cols()); }
};

}  // namespace posecast
