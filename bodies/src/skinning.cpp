#include "posecast/bodies/skinning.h"

#include "posecast/core/parallel.h"
#include "posecast/core/status.h"

namespace posecast {

LinearBlendSkinner::LinearBlendSkinner(const SkinnedMesh& mesh)
    : skeleton_(mesh.skeleton),
      inverse_bind_(mesh.inverse_bind),
      bind_vertices_(mesh.bind_vertices),
      joint_indices_(mesh.joint_indices),
      joint_weights_(mesh.joint_weights),
      triangles_(mesh.triangles) {
  POSECAST_CHECK(static_cast<int>(inverse_bind_.size()) == skeleton_.joint_count());
  POSECAST_CHECK(joint_indices_.cols() == bind_vertices_.cols());
  POSECAST_CHECK(joint_weights_.cols() == bind_vertices_.cols());
  POSECAST_CHECK(joint_indices_.size() == 0 || joint_indices_.maxCoeff() < skeleton_.joint_count());
}

std::vector<Eigen::Matrix<float, 3, 4>, Eigen::aligned_allocator<Eigen::Matrix<float, 3, 4>>>
LinearBlendSkinner::SkinMatrices(const SkeletonPose& pose) const {
  const std::vector<Eigen::Affine3d> global = skeleton_.GlobalTransforms(pose);
  std::vector<Eigen::Matrix<float, 3, 4>, Eigen::aligned_allocator<Eigen::Matrix<float, 3, 4>>>
      skin(global.size());
  for (size_t j = 0; j < global.size(); ++j)
    skin[j] = (global[j] * inverse_bind_[j]).matrix().topRows<3>().cast<float>();
  return skin;
}

void LinearBlendSkinner::Skin(const SkeletonPose& pose, TriangleMesh* out, int threads) const {
  POSECAST_CHECK(out != nullptr);
  const auto skin = SkinMatrices(pose);
  const Eigen::Index n = bind_vertices_.cols();
  out->vertices.resize(3, n);
  const bool same_triangles =
      out->triangles.cols() == triangles_.cols() &&
      (triangles_.cols() == 0 ||
       (out->triangles.col(0) == triangles_.col(0) &&
        out->triangles.col(triangles_.cols() - 1) == triangles_.col(triangles_.cols() - 1)));
  if (!same_triangles) out->triangles = triangles_;

  const Eigen::Matrix<float, 3, 4>* s = skin.data();
  const float* v = bind_vertices_.data();
  const float* w = joint_weights_.data();
  const uint16_t* j = joint_indices_.data();
  float* o = out->vertices.data();
  auto run = [&](size_t begin, size_t end) {
    for (size_t i = begin; i < end; ++i) {
      const float* wi = w + 4 * i;
      const uint16_t* ji = j + 4 * i;
      // blend the four 3x4 matrices (12 floats: three SIMD packets each), then apply once
      const Eigen::Matrix<float, 3, 4> m =
          wi[0] * s[ji[0]] + wi[1] * s[ji[1]] + wi[2] * s[ji[2]] + wi[3] * s[ji[3]];
      Eigen::Map<Eigen::Vector3f>(o + 3 * i) =
          m.leftCols<3>() * Eigen::Map<const Eigen::Vector3f>(v + 3 * i) + m.col(3);
    }
  };
  if (n <= kParallelThreshold) threads = 1;
  ParallelFor(static_cast<size_t>(n), run, threads, kParallelThreshold / 2);
}

Eigen::Matrix3Xf LinearBlendSkinner::VertexNormals(const TriangleMesh& posed) const {
  Eigen::Matrix3Xf normals = Eigen::Matrix3Xf::Zero(3, posed.vertices.cols());
  for (Eigen::Index t = 0; t < posed.triangles.cols(); ++t) {
    const Eigen::Vector3f a = posed.vertices.col(posed.triangles(0, t));
    const Eigen::Vector3f b = posed.vertices.col(posed.triangles(1, t));
    const Eigen::Vector3f c = posed.vertices.col(posed.triangles(2, t));
    // the cross product's length is twice the area: area weighting for free
    const Eigen::Vector3f n = (b - a).cross(c - a);
    for (int k = 0; k < 3; ++k) normals.col(posed.triangles(k, t)) += n;
  }
  for (Eigen::Index i = 0; i < normals.cols(); ++i) {
    const float len = normals.col(i).norm();
    if (len > 0) normals.col(i) /= len;
  }
  return normals;
}

Eigen::Matrix3Xd SkinReference(const SkinnedMesh& mesh, const SkeletonPose& pose) {
  const std::vector<Eigen::Affine3d> global = mesh.skeleton.GlobalTransforms(pose);
  Eigen::Matrix3Xd out(3, mesh.vertex_count());
  for (int i = 0; i < mesh.vertex_count(); ++i) {
    const Eigen::Vector3d v = mesh.bind_vertices.col(i).cast<double>();
    Eigen::Vector3d p = Eigen::Vector3d::Zero();
    for (int k = 0; k < 4; ++k) {
      const double w = mesh.joint_weights(k, i);
      if (w == 0) continue;
      const int j = mesh.joint_indices(k, i);
      p += w * ((global[j] * mesh.inverse_bind[j]) * v);
    }
    out.col(i) = p;
  }
  return out;
}

}  // namespace posecast
