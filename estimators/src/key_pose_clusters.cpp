#include "posecast/estimators/key_pose_clusters.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <mutex>
#include <numeric>
#include <string>
#include <utility>

#include "posecast/core/parallel.h"

namespace posecast {
namespace {

// below this many remaining points a Prim step runs on the calling thread
constexpr size_t kMinChunk = 512;

// the nearest remaining point to the tree: smallest distance, then lowest index
struct Nearest {
  double distance = std::numeric_limits<double>::infinity();
  size_t position = std::numeric_limits<size_t>::max();

  void Offer(double d, size_t p) {
    if (d < distance || (d == distance && p < position)) distance = d, position = p;
  }
};

// a union-find over cluster ids whose roots are the latest cluster ids (scipy's labelling)
class ClusterUnionFind {
 public:
  explicit ClusterUnionFind(int n) : parent_(2 * n - 1), size_(2 * n - 1, 1), next_(n) {
    std::iota(parent_.begin(), parent_.end(), 0);
  }

  int Find(int x) {
    int root = x;
    while (parent_[root] != root) root = parent_[root];
    while (parent_[x] != root) x = std::exchange(parent_[x], root);
    return root;
  }

  // merges two roots into the next cluster id and returns its size
  int Merge(int a, int b) {
    parent_[a] = parent_[b] = next_;
    size_[next_] = size_[a] + size_[b];
    return size_[next_++];
  }

 private:
  std::vector<int> parent_, size_;
  int next_;
};

// whether the linkage is a well-formed dendrogram; the message says what is wrong
Status CheckLinkage(const Linkage& l) {
  const int n = l.points;
  if (n < 1) return InvalidArgumentError("linkage: no points");
  if (l.merges.size() != static_cast<size_t>(n - 1)) {
    return InvalidArgumentError("linkage: expected " + std::to_string(n - 1) + " merges for " +
                                std::to_string(n) + " points, got " +
                                std::to_string(l.merges.size()));
  }
  std::vector<int> size(2 * n - 1, 1);
  std::vector<char> used(2 * n - 1, 0);
  for (int i = 0; i < n - 1; ++i) {
    const Linkage::Merge& m = l.merges[i];
    const std::string where = "linkage: merge " + std::to_string(i) + ": ";
    if (m.a < 0 || m.b < 0 || m.a >= n + i || m.b >= n + i || m.a == m.b) {
      return InvalidArgumentError(where + "clusters must be two distinct ids in [0, " +
                                  std::to_string(n + i) + "), got " + std::to_string(m.a) +
                                  " and " + std::to_string(m.b));
    }
    if (used[m.a] || used[m.b]) return InvalidArgumentError(where + "a cluster merged twice");
    if (!std::isfinite(m.distance) || m.distance < 0) {
      return InvalidArgumentError(where + "distance must be finite and >= 0");
    }
    used[m.a] = used[m.b] = 1;
    size[n + i] = size[m.a] + size[m.b];
    if (m.size != size[n + i]) {
      return InvalidArgumentError(where + "size " + std::to_string(m.size) + ", expected " +
                                  std::to_string(size[n + i]));
    }
  }
  return Status::Ok();
}

// the sorted points of cluster `id`
std::vector<int> ClusterPoints(const Linkage& l, int id) {
  std::vector<int> out, stack{id};
  while (!stack.empty()) {
    const int c = stack.back();
    stack.pop_back();
    if (c < l.points) {
      out.push_back(c);
    } else {
      stack.push_back(l.merges[c - l.points].a);
      stack.push_back(l.merges[c - l.points].b);
    }
  }
  std::sort(out.begin(), out.end());
  return out;
}

}  // namespace

StatusOr<Linkage> SingleLinkage(const Eigen::Ref<const Eigen::MatrixXd>& points, int threads) {
  const Eigen::Index n = points.rows();
  if (n == 0) return InvalidArgumentError("single linkage: no points");
  if (n > std::numeric_limits<int>::max() / 2) {
    return InvalidArgumentError("single linkage: too many points (" + std::to_string(n) + ")");
  }
  if (!points.allFinite()) {
    for (Eigen::Index i = 0; i < n; ++i) {
      if (!points.row(i).allFinite()) {
        return InvalidArgumentError("single linkage: point " + std::to_string(i) +
                                    " has a non-finite value");
      }
    }
  }
  Linkage l;
  l.points = static_cast<int>(n);
  if (n == 1) return l;

  // one point per column, contiguous; rest holds the points not yet in the tree in increasing
  // index order and nearest[k] the distance of rest[k] to the tree
  const Eigen::MatrixXd cols = points.transpose();
  std::vector<int> rest(n - 1);
  std::iota(rest.begin(), rest.end(), 1);
  std::vector<double> nearest(n - 1, std::numeric_limits<double>::infinity());

  // Prim from point 0; edge k joins the point added before it to the point it adds, which
  // carries the same single-linkage level as the true tree edge (Muellner 2011, MST-linkage)
  std::vector<Linkage::Merge> edges(n - 1);
  std::mutex mutex;
  int last = 0;
  for (Eigen::Index k = 0; k + 1 < n; ++k) {
    Nearest best;
    ParallelFor(
        rest.size(),
        [&](size_t begin, size_t end) {
          Nearest local;
          const auto x = cols.col(last);
          for (size_t p = begin; p < end; ++p) {
            const double d = (cols.col(rest[p]) - x).norm();
            if (d < nearest[p]) nearest[p] = d;
            local.Offer(nearest[p], p);
          }
          std::lock_guard<std::mutex> lock(mutex);
          best.Offer(local.distance, local.position);
        },
        threads, kMinChunk);
    const int added = rest[best.position];
    edges[k] = {last, added, best.distance, 0};
    rest.erase(rest.begin() + static_cast<std::ptrdiff_t>(best.position));
    nearest.erase(nearest.begin() + static_cast<std::ptrdiff_t>(best.position));
    last = added;
  }
  // distances of points beyond ~1e154 overflow
  for (const Linkage::Merge& e : edges) {
    if (!std::isfinite(e.distance)) {
      return InvalidArgumentError("single linkage: a distance between points overflows");
    }
  }

  std::stable_sort(
      edges.begin(), edges.end(),
      [](const Linkage::Merge& u, const Linkage::Merge& v) { return u.distance < v.distance; });
  ClusterUnionFind uf(l.points);
  for (Linkage::Merge& e : edges) {
    const int ra = uf.Find(e.a), rb = uf.Find(e.b);
    e.a = std::min(ra, rb);
    e.b = std::max(ra, rb);
    e.size = uf.Merge(ra, rb);
  }
  l.merges = std::move(edges);
  return l;
}

std::vector<double> InconsistencyCoefficients(const Linkage& linkage, int depth) {
  POSECAST_CHECK(depth >= 1);
  POSECAST_CHECK(CheckLinkage(linkage).ok());
  const int n = linkage.points;
  std::vector<double> out(linkage.merges.size(), 0.0);
  std::vector<std::pair<int, int>> stack;  // (merge index, level below the link)
  std::vector<double> d;
  for (size_t i = 0; i < linkage.merges.size(); ++i) {
    d.clear();
    stack.assign(1, {static_cast<int>(i), 0});
    while (!stack.empty()) {
      const auto [m, level] = stack.back();
      stack.pop_back();
      const Linkage::Merge& merge = linkage.merges[m];
      d.push_back(merge.distance);
      if (level + 1 >= depth) continue;
      for (int child : {merge.a, merge.b})
        if (child >= n) stack.push_back({child - n, level + 1});
    }
    // a set of equal distances has sigma_c = 0 exactly: coefficient 0, as for a single link
    const auto [lo, hi] = std::minmax_element(d.begin(), d.end());
    if (d.size() < 2 || *lo == *hi) continue;
    const double count = static_cast<double>(d.size());
    const double mean = std::accumulate(d.begin(), d.end(), 0.0) / count;
    double ss = 0;
    for (double v : d) ss += (v - mean) * (v - mean);
    const double sigma = std::sqrt(ss / (count - 1));
    out[i] = (linkage.merges[i].distance - mean) / sigma;
  }
  return out;
}

StatusOr<std::vector<std::vector<int>>> SelectClusters(const Linkage& linkage,
                                                       const std::vector<double>& coefficients,
                                                       double threshold) {
  POSECAST_RETURN_IF_ERROR(CheckLinkage(linkage));
  if (!(threshold >= 0)) {
    return InvalidArgumentError("key-pose clusters: 'threshold' must be >= 0, got " +
                                std::to_string(threshold));
  }
  if (coefficients.size() != linkage.merges.size()) {
    return InvalidArgumentError("key-pose clusters: expected " +
                                std::to_string(linkage.merges.size()) + " coefficients, got " +
                                std::to_string(coefficients.size()));
  }
  for (size_t i = 0; i < coefficients.size(); ++i) {
    if (std::isnan(coefficients[i])) {
      return InvalidArgumentError("key-pose clusters: coefficient " + std::to_string(i) +
                                  " is NaN");
    }
  }

  const int n = linkage.points;
  std::vector<std::vector<int>> clusters;
  std::vector<int> queue{2 * n - 2};
  for (size_t head = 0; head < queue.size(); ++head) {
    const int c = queue[head];
    if (c < n || coefficients[c - n] <= threshold) {
      clusters.push_back(ClusterPoints(linkage, c));
    } else {
      queue.push_back(linkage.merges[c - n].a);
      queue.push_back(linkage.merges[c - n].b);
    }
  }
  std::sort(clusters.begin(), clusters.end(),
            [](const std::vector<int>& u, const std::vector<int>& v) { return u[0] < v[0]; });
  return clusters;
}

StatusOr<Eigen::MatrixXd> ClusterPrototypes(const Eigen::Ref<const Eigen::MatrixXd>& points,
                                            const std::vector<std::vector<int>>& clusters) {
  Eigen::MatrixXd out =
      Eigen::MatrixXd::Zero(static_cast<Eigen::Index>(clusters.size()), points.cols());
  for (size_t h = 0; h < clusters.size(); ++h) {
    const std::string where = "cluster prototypes: cluster " + std::to_string(h);
    if (clusters[h].empty()) return InvalidArgumentError(where + " is empty");
    for (int r : clusters[h]) {
      if (r < 0 || r >= points.rows()) {
        return InvalidArgumentError(where + " names row " + std::to_string(r) + ", expected [0, " +
                                    std::to_string(points.rows()) + ")");
      }
      out.row(h) += points.row(r);
    }
    out.row(h) /= static_cast<double>(clusters[h].size());
  }
  return out;
}

}  // namespace posecast
