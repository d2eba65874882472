// Hierarchical structuring of the dissertation's Sec. 2.2.2, Eq. (2.5)-(2.6): the cloud's
// smallest bounding cuboid is split level by level into equal cuboids, and the points of each
// cuboid form one element of W.
//
// Body frame of the cuboids: the root cuboid is aligned with three world-frame axes,
//   vertical v = world +Z;
//   lateral  l = the camera's image x axis (row 0 of R, "image right") projected onto the floor
//                plane and normalised; world +X when the camera looks straight down or up;
//   depth    d = l x v (horizontal, pointing towards the camera; (l, v, d) is right-handed).
// "Smallest" means smallest among the cuboids aligned with (l, v, d); it is not re-oriented to
// the points. The seed does not name the axes; these give the "three rows by two columns" of
// the occlusion examples of Fig. 4.14 as seen from the sensor.
//
// Splitting (S_n of Eq. 2.5): level i splits every cuboid of level i - 1 into rows along v and
// columns along l (never along d), rows x cols = n_i. The cuboids are split, not re-fitted to
// their points. A point on a shared face belongs to the upper / right cell ([lo, hi) intervals,
// the last one closed).
//
// Node order (Eq. 2.6, breadth first): node 0 is the root; then level 1, then level 2, ...;
// within a level, children are grouped by parent (in the parent's order), and within a parent
// row by row from the TOP (largest Z) down, each row from image-left to image-right (increasing
// l). With the default 3 x 2 split, nodes 1..6 are top-left, top-right, middle-left,
// middle-right, bottom-left, bottom-right as seen from the camera.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "posecast/core/camera.h"
#include "posecast/core/status.h"
#include "posecast/estimators/point_cloud.h"

namespace posecast {

/// One split S_n of Eq. (2.5): rows along the vertical axis times columns along the lateral one.
struct CuboidSplit {
  int rows = 3;
  int cols = 2;
  int count() const { return rows * cols; }
  /// "3x2".
  std::string ToString() const;
  /// A split of n cuboids: cols = the largest divisor of n not above sqrt(n), rows = n / cols
  /// (a standing body is taller than wide): 6 -> 3x2, 4 -> 2x2, 8 -> 4x2, 9 -> 3x3, 3 -> 3x1.
  static CuboidSplit FromCount(int n);
};

/// Tree height h = splits.size() and the split of each level i = 1..h. The default is the
/// seed's Sec. 2.3 set-up: h = 1, n_1 = 6 as 3 rows x 2 columns.
struct HierarchyParams {
  std::vector<CuboidSplit> splits = {CuboidSplit{3, 2}};

  int height() const { return static_cast<int>(splits.size()); }
  /// |W| = 1 + n_1 + n_1 n_2 + ... + n_1 ... n_h.
  int NodeCount() const;
  /// N_c of Sec. 4.4.1, the nodes of the last level: n_1 ... n_h (1 when h = 0, the root).
  /// They are the last LeafCount() nodes of the breadth-first order.
  int LeafCount() const;
  /// Checks every split has rows, cols >= 1 and the tree at most 100000 nodes.
  Status Validate() const;
  /// "3x2" or "3x2/2x2" (levels separated by '/').
  std::string ToString() const;
  /// Parses ToString()'s form; a level may also be a plain count n ("6"), see FromCount.
  static StatusOr<HierarchyParams> Parse(const std::string& text);
};

/// One node M^i_j and its points P_H(M^i_j).
struct HierarchyNode {
  int level = 0;            ///< i, 0 = root
  int parent = -1;          ///< index of the parent node in Hierarchy::nodes, -1 for the root
  Eigen::Vector3f lo, hi;   ///< the cuboid in body coordinates (l, v, d), metres
  std::vector<int> points;  ///< column indices into the cloud, ascending
};

/// The tree in breadth-first order (see the file comment).
struct Hierarchy {
  /// Rows are the body axes l, v, d in world coordinates: body = axes * world.
  Eigen::Matrix3f axes = Eigen::Matrix3f::Identity();
  std::vector<HierarchyNode> nodes;
};

/// The body axes (rows l, v, d in world coordinates) for a camera, as in the file comment.
Eigen::Matrix3f BodyAxes(const CameraPose& pose);

/// Builds the tree of Eq. (2.5)-(2.6) over the cloud. An empty cloud gives a tree of
/// NodeCount() empty nodes with zero-size cuboids.
StatusOr<Hierarchy> BuildHierarchy(const PointCloud& cloud, const CameraPose& pose,
                                   const HierarchyParams& params);

/// The occlusion step of Sec. 4.4.1: the points of node `node` of `tree` (built over `cloud`)
/// are removed from the cloud and from every node that holds them (the node itself, its
/// ancestors and its descendants), so P_H(node) = empty. The cuboids (lo, hi) and the axes stay
/// those of the whole cloud. Returns the cloud without those points, in their original order
/// with their pixel indices and labels (SelectPoints); the nodes' indices are renumbered into
/// it. `node` must lie in [0, tree->nodes.size()) (checked precondition).
PointCloud OccludeNode(const PointCloud& cloud, int node, Hierarchy* tree);

}  // namespace posecast
