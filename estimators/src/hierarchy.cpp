#include "posecast/estimators/hierarchy.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <sstream>

namespace posecast {

std::string CuboidSplit::ToString() const {
  return std::to_string(rows) + "x" + std::to_string(cols);
}

CuboidSplit CuboidSplit::FromCount(int n) {
  int cols = 1;
  for (int c = 1; c * c <= n; ++c) {
    if (n % c == 0) cols = c;
  }
  return CuboidSplit{n / cols, cols};
}

int HierarchyParams::NodeCount() const {
  long long total = 1, level = 1;
  for (const CuboidSplit& s : splits) {
    level *= s.count();
    total += level;
    if (total > (1 << 30)) return 1 << 30;
  }
  return static_cast<int>(total);
}

int HierarchyParams::LeafCount() const {
  long long leaves = 1;
  for (const CuboidSplit& s : splits) {
    leaves *= s.count();
    if (leaves > (1 << 30)) return 1 << 30;
  }
  return static_cast<int>(leaves);
}

Status HierarchyParams::Validate() const {
  for (size_t i = 0; i < splits.size(); ++i) {
    if (splits[i].rows < 1 || splits[i].cols < 1) {
      return InvalidArgumentError("hierarchy: 'splits' level " + std::to_string(i + 1) +
                                  " must have rows, cols >= 1, got " + splits[i].ToString());
    }
  }
  if (NodeCount() > 100000) {
    return InvalidArgumentError("hierarchy: 'splits' " + ToString() +
                                " gives more than 100000 nodes");
  }
  return Status::Ok();
}

std::string HierarchyParams::ToString() const {
  std::string s;
  for (size_t i = 0; i < splits.size(); ++i) s += (i ? "/" : "") + splits[i].ToString();
  return s.empty() ? "none" : s;
}

StatusOr<HierarchyParams> HierarchyParams::Parse(const std::string& text) {
  HierarchyParams p;
  p.splits.clear();
  if (text == "none" || text.empty()) return p;
  if (text.back() == '/') {
    return InvalidArgumentError("hierarchy: 'splits' '" + text + "' ends with '/'");
  }
  std::stringstream ss(text);
  std::string level;
  while (std::getline(ss, level, '/')) {
    const auto bad = [&] {
      return InvalidArgumentError("hierarchy: 'splits' level '" + level +
                                  "' is not ROWSxCOLS or a count, e.g. '3x2' or '6'");
    };
    char* end = nullptr;
    const long a = std::strtol(level.c_str(), &end, 10);
    if (end == level.c_str()) return bad();
    if (*end == '\0') {
      if (a < 1 || a > 100000) return bad();
      p.splits.push_back(CuboidSplit::FromCount(static_cast<int>(a)));
      continue;
    }
    if (*end != 'x') return bad();
    const char* start = end + 1;
    const long b = std::strtol(start, &end, 10);
    if (end == start || *end != '\0' || a < 1 || b < 1 || a > 100000 || b > 100000) return bad();
    p.splits.push_back(CuboidSplit{static_cast<int>(a), static_cast<int>(b)});
  }
  POSECAST_RETURN_IF_ERROR(p.Validate());
  return p;
}

Eigen::Matrix3f BodyAxes(const CameraPose& pose) {
  const Eigen::Vector3f v = Eigen::Vector3f::UnitZ();
  Eigen::Vector3f l = pose.R.row(0).transpose().cast<float>();
  l.z() = 0;
  if (l.norm() < 1e-6f) {
    l = Eigen::Vector3f::UnitX();
  } else {
    l.normalize();
  }
  Eigen::Matrix3f axes;
  axes.row(0) = l.transpose();
  axes.row(1) = v.transpose();
  axes.row(2) = l.cross(v).transpose();  // right-handed: det = +1
  return axes;
}

namespace {

// cell of t in [lo, hi) split into n, the last cell closed
int Cell(float t, float lo, float hi, int n) {
  if (!(hi > lo)) return 0;
  const int c = static_cast<int>(std::floor((t - lo) / (hi - lo) * n));
  return std::clamp(c, 0, n - 1);
}

}  // namespace

StatusOr<Hierarchy> BuildHierarchy(const PointCloud& cloud, const CameraPose& pose,
                                   const HierarchyParams& params) {
  POSECAST_RETURN_IF_ERROR(params.Validate());
  Hierarchy tree;
  tree.axes = BodyAxes(pose);
  const Eigen::Matrix3Xf body = tree.axes * cloud.points;

  HierarchyNode root;
  root.lo = root.hi = Eigen::Vector3f::Zero();
  if (!cloud.empty()) {
    root.lo = body.rowwise().minCoeff();
    root.hi = body.rowwise().maxCoeff();
  }
  root.points.resize(cloud.size());
  for (int i = 0; i < cloud.size(); ++i) root.points[i] = i;
  tree.nodes.reserve(params.NodeCount());
  tree.nodes.push_back(std::move(root));

  size_t level_begin = 0;
  for (int level = 1; level <= params.height(); ++level) {
    const CuboidSplit& s = params.splits[level - 1];
    const size_t level_end = tree.nodes.size();
    for (size_t p = level_begin; p < level_end; ++p) {
      const Eigen::Vector3f plo = tree.nodes[p].lo, phi = tree.nodes[p].hi;
      const size_t first_child = tree.nodes.size();
      for (int r = 0; r < s.rows; ++r) {
        for (int c = 0; c < s.cols; ++c) {
          HierarchyNode child;
          child.level = level;
          child.parent = static_cast<int>(p);
          // row 0 is the top: v from phi.y() downwards
          const float dv = (phi.y() - plo.y()) / s.rows;
          const float dl = (phi.x() - plo.x()) / s.cols;
          child.lo = Eigen::Vector3f(plo.x() + c * dl, phi.y() - (r + 1) * dv, plo.z());
          child.hi = Eigen::Vector3f(plo.x() + (c + 1) * dl, phi.y() - r * dv, phi.z());
          tree.nodes.push_back(std::move(child));
        }
      }
      for (int i : tree.nodes[p].points) {
        const int c = Cell(body(0, i), plo.x(), phi.x(), s.cols);
        // rows count from the top; a point on a face goes to the upper cell
        const int from_bottom = Cell(body(1, i), plo.y(), phi.y(), s.rows);
        const int r = s.rows - 1 - from_bottom;
        tree.nodes[first_child + r * s.cols + c].points.push_back(i);
      }
    }
    level_begin = level_end;
  }
  return tree;
}

PointCloud OccludeNode(const PointCloud& cloud, int node, Hierarchy* tree) {
  POSECAST_CHECK(tree != nullptr && node >= 0 && node < static_cast<int>(tree->nodes.size()));
  // new index of every point, -1 = removed
  std::vector<int> renumber(cloud.size(), 0);
  for (int i : tree->nodes[node].points) renumber[i] = -1;
  std::vector<int> kept;
  kept.reserve(cloud.size());
  for (int i = 0; i < cloud.size(); ++i) {
    if (renumber[i] < 0) continue;
    renumber[i] = static_cast<int>(kept.size());
    kept.push_back(i);
  }
  // ascending old indices map to ascending new ones, so every node stays sorted
  for (HierarchyNode& n : tree->nodes) {
    size_t m = 0;
    for (int i : n.points)
      if (renumber[i] >= 0) n.points[m++] = renumber[i];
    n.points.resize(m);
  }
  return SelectPoints(cloud, kept);
}

}  // namespace posecast
