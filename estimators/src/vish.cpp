#include "posecast/estimators/vish.h"

#include <algorithm>
#include <vector>

#include "posecast/core/parallel.h"
#include "posecast/estimators/shape_feature.h"

namespace posecast {

int VishParams::NodeDimension() const { return kVfhBins + ShapeFeatureLength(shape_w); }

int VishParams::Dimension() const { return hierarchy.NodeCount() * NodeDimension(); }

Status VishParams::Validate() const {
  POSECAST_RETURN_IF_ERROR(hierarchy.Validate());
  POSECAST_RETURN_IF_ERROR(vfh.normals.Validate());
  if (frame_normals && (normals_window_px < 1 || normals_window_px > 50)) {
    return InvalidArgumentError("vish: 'normals_window' must be in [1, 50] pixels, got " +
                                std::to_string(normals_window_px));
  }
  if (occlude_leaf < -1 || occlude_leaf >= hierarchy.LeafCount()) {
    return InvalidArgumentError("vish: 'occlude_leaf' must be -1 (none) or a leaf in [0, " +
                                std::to_string(hierarchy.LeafCount() - 1) + "] of splits " +
                                hierarchy.ToString() + ", got " + std::to_string(occlude_leaf));
  }
  if (shape_w < 0 || shape_w > 1000) {
    return InvalidArgumentError("vish: 'shape_w' must be in [0, 1000], got " +
                                std::to_string(shape_w));
  }
  return Status::Ok();
}

StatusOr<Eigen::VectorXf> ComputeVish(const PointCloud& whole, const Camera& camera,
                                      const VishParams& params, int threads) {
  POSECAST_RETURN_IF_ERROR(params.Validate());
  POSECAST_ASSIGN_OR_RETURN(Hierarchy tree, BuildHierarchy(whole, camera.pose, params.hierarchy));
  // Sec. 4.4.1: the cuboids are fitted to the whole cloud, then one leaf's points go
  PointCloud occluded;
  if (params.occlude_leaf >= 0) {
    const int first_leaf = params.hierarchy.NodeCount() - params.hierarchy.LeafCount();
    occluded = OccludeNode(whole, first_leaf + params.occlude_leaf, &tree);
  }
  const PointCloud& cloud = params.occlude_leaf >= 0 ? occluded : whole;
  const int node_dim = params.NodeDimension();
  Eigen::VectorXf f =
      Eigen::VectorXf::Zero(static_cast<Eigen::Index>(tree.nodes.size()) * node_dim);
  const Eigen::Vector3f viewpoint = camera.pose.centre.cast<float>();
  Eigen::Matrix3Xf frame_normals;
  if (params.frame_normals) {
    POSECAST_ASSIGN_OR_RETURN(frame_normals,
                              EstimateNormalsImageWindow(cloud, viewpoint, params.vfh.normals,
                                                         params.normals_window_px, threads));
  }
  // one node at a time on any thread, each writing its own segment of f; the first failing
  // node in node order decides the error
  std::vector<Status> failed(tree.nodes.size(), Status::Ok());
  const auto node = [&](size_t n) -> Status {
    const std::vector<int>& idx = tree.nodes[n].points;
    if (idx.empty()) return Status::Ok();  // Sec. 4.4.1: an empty node's features are zeros
    Eigen::Matrix3Xf points(3, static_cast<Eigen::Index>(idx.size()));
    for (size_t j = 0; j < idx.size(); ++j) points.col(j) = cloud.points.col(idx[j]);
    Eigen::VectorXf vfh;
    if (params.frame_normals) {
      Eigen::Matrix3Xf node_normals(3, static_cast<Eigen::Index>(idx.size()));
      for (size_t j = 0; j < idx.size(); ++j) node_normals.col(j) = frame_normals.col(idx[j]);
      POSECAST_ASSIGN_OR_RETURN(vfh,
                                ComputeVfhWithNormals(points, node_normals, viewpoint, params.vfh));
    } else {
      POSECAST_ASSIGN_OR_RETURN(vfh, ComputeVfh(points, viewpoint, params.vfh));
    }
    POSECAST_ASSIGN_OR_RETURN(
        Eigen::VectorXf shape,
        ComputeShapeFeature(points, camera, params.shape_w, params.shape_relative));
    f.segment(n * node_dim, kVfhBins) = vfh;
    f.segment(n * node_dim + kVfhBins, shape.size()) = shape;
    return Status::Ok();
  };
  // the nodes dealt to lanes largest first, each to the least loaded lane (the root holds
  // every point, its children half each): a fixed schedule of the nodes' sizes alone
  const int lanes = std::max(1, std::min(threads > 0 ? threads : DefaultThreadCount(),
                                         static_cast<int>(tree.nodes.size())));
  std::vector<size_t> by_size(tree.nodes.size());
  for (size_t n = 0; n < by_size.size(); ++n) by_size[n] = n;
  std::stable_sort(by_size.begin(), by_size.end(), [&](size_t a, size_t b) {
    return tree.nodes[a].points.size() > tree.nodes[b].points.size();
  });
  std::vector<std::vector<size_t>> lane_nodes(lanes);
  std::vector<size_t> load(lanes, 0);
  for (size_t n : by_size) {
    const size_t l = std::min_element(load.begin(), load.end()) - load.begin();
    lane_nodes[l].push_back(n);
    load[l] += tree.nodes[n].points.size() + 1;
  }
  ParallelFor(
      lanes,
      [&](size_t begin, size_t end) {
        for (size_t l = begin; l < end; ++l)
          for (size_t n : lane_nodes[l]) failed[n] = node(n);
      },
      lanes);
  for (const Status& s : failed) POSECAST_RETURN_IF_ERROR(s);
  return f;
}

}  // namespace posecast
