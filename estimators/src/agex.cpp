#include "posecast/estimators/agex.h"

#include <cmath>
#include <functional>
#include <limits>
#include <queue>
#include <string>
#include <utility>

namespace posecast {
namespace {

constexpr float kInf = std::numeric_limits<float>::infinity();

// Adjacency of the 8-connected pixel graph, built once per cloud.
struct PixelGraph {
  std::vector<int> offsets;  // CSR: edges of vertex i are [offsets[i], offsets[i + 1])
  std::vector<int> target;
  std::vector<float> weight;
};

StatusOr<PixelGraph> BuildGraph(const PointCloud& cloud, float edge_max_m) {
  const int n = cloud.size();
  if (n > 0 &&
      (cloud.width <= 0 || cloud.height <= 0 || static_cast<int>(cloud.pixel_index.size()) != n)) {
    return InvalidArgumentError(
        "agex: the cloud needs 'pixel_index' per point and the image 'width' and 'height'");
  }
  const long pixels = static_cast<long>(cloud.width) * cloud.height;
  std::vector<int> vertex_of(static_cast<size_t>(std::max(0L, pixels)), -1);
  for (int i = 0; i < n; ++i) {
    const int p = cloud.pixel_index[i];
    if (p < 0 || p >= pixels) {
      return InvalidArgumentError("agex: point " + std::to_string(i) + " has 'pixel_index' " +
                                  std::to_string(p) + " outside the " +
                                  std::to_string(cloud.width) + " x " +
                                  std::to_string(cloud.height) + " image");
    }
    vertex_of[p] = i;
  }
  PixelGraph g;
  g.offsets.reserve(n + 1);
  g.offsets.push_back(0);
  const float max_sq = edge_max_m * edge_max_m;
  for (int i = 0; i < n; ++i) {
    const int row = cloud.pixel_index[i] / cloud.width, col = cloud.pixel_index[i] % cloud.width;
    for (int dr = -1; dr <= 1; ++dr) {
      for (int dc = -1; dc <= 1; ++dc) {
        const int r = row + dr, c = col + dc;
        if ((dr == 0 && dc == 0) || r < 0 || c < 0 || r >= cloud.height || c >= cloud.width) {
          continue;
        }
        const int j = vertex_of[r * cloud.width + c];
        if (j < 0 || j == i) continue;
        const float sq = (cloud.points.col(i) - cloud.points.col(j)).squaredNorm();
        if (sq >= max_sq) continue;
        g.target.push_back(j);
        g.weight.push_back(std::sqrt(sq));
      }
    }
    g.offsets.push_back(static_cast<int>(g.target.size()));
  }
  return g;
}

// Dijkstra from `sources` at distance 0; `dist` holds upper bounds from earlier runs (the
// distances to earlier sources), so a run only improves what the new sources reach sooner.
void Relax(const PixelGraph& g, const std::vector<int>& sources, std::vector<float>* dist) {
  using Item = std::pair<float, int>;
  std::priority_queue<Item, std::vector<Item>, std::greater<Item>> queue;
  for (int s : sources) {
    (*dist)[s] = 0.f;
    queue.push({0.f, s});
  }
  while (!queue.empty()) {
    const auto [d, v] = queue.top();
    queue.pop();
    if (d > (*dist)[v]) continue;
    for (int e = g.offsets[v]; e < g.offsets[v + 1]; ++e) {
      const float nd = d + g.weight[e];
      const int t = g.target[e];
      if (nd < (*dist)[t]) {
        (*dist)[t] = nd;
        queue.push({nd, t});
      }
    }
  }
}

int NearestToCentroid(const PointCloud& cloud) {
  const Eigen::Vector3f c = Centroid(cloud.points);
  int best = 0;
  float best_sq = kInf;
  for (int i = 0; i < cloud.size(); ++i) {
    const float sq = (cloud.points.col(i) - c).squaredNorm();
    if (sq < best_sq) {
      best_sq = sq;
      best = i;
    }
  }
  return best;
}

}  // namespace

Status AgexParams::Validate() const {
  if (num_extrema < 1 || num_extrema > 1000) {
    return InvalidArgumentError("agex: 'extrema' must be in [1, 1000], got " +
                                std::to_string(num_extrema));
  }
  if (!std::isfinite(edge_max_m) || edge_max_m <= 0) {
    return InvalidArgumentError("agex: 'edge_m' must be a positive length in metres, got " +
                                std::to_string(edge_max_m));
  }
  return Status::Ok();
}

StatusOr<std::vector<float>> GeodesicDistances(const PointCloud& cloud,
                                               const std::vector<int>& sources,
                                               const AgexParams& params) {
  POSECAST_RETURN_IF_ERROR(params.Validate());
  for (int s : sources) {
    if (s < 0 || s >= cloud.size()) {
      return InvalidArgumentError("agex: source " + std::to_string(s) + " is not a point of the " +
                                  std::to_string(cloud.size()) + "-point cloud");
    }
  }
  POSECAST_ASSIGN_OR_RETURN(PixelGraph g, BuildGraph(cloud, params.edge_max_m));
  std::vector<float> dist(cloud.size(), kInf);
  Relax(g, sources, &dist);
  return dist;
}

StatusOr<GeodesicExtrema> FindGeodesicExtrema(const PointCloud& cloud, const AgexParams& params) {
  POSECAST_RETURN_IF_ERROR(params.Validate());
  GeodesicExtrema out;
  if (cloud.empty()) return out;
  POSECAST_ASSIGN_OR_RETURN(PixelGraph g, BuildGraph(cloud, params.edge_max_m));
  out.source = NearestToCentroid(cloud);
  std::vector<float> dist(cloud.size(), kInf);
  Relax(g, {out.source}, &dist);
  const std::vector<float> from_source = dist;
  for (int k = 0; k < params.num_extrema; ++k) {
    int best = -1;
    float best_d = 0.f;
    for (int i = 0; i < cloud.size(); ++i) {
      const bool better = std::isfinite(dist[i]) &&
                          (dist[i] > best_d || (dist[i] == best_d && best >= 0 &&
                                                cloud.pixel_index[i] < cloud.pixel_index[best]));
      if (better) {
        best = i;
        best_d = dist[i];
      }
    }
    if (best < 0) break;  // every reachable vertex is a source
    out.points.push_back(best);
    out.geodesic_m.push_back(from_source[best]);
    Relax(g, {best}, &dist);
  }
  return out;
}

StatusOr<Eigen::VectorXf> ComputeAgex(const PointCloud& cloud, const AgexParams& params) {
  POSECAST_ASSIGN_OR_RETURN(GeodesicExtrema ex, FindGeodesicExtrema(cloud, params));
  Eigen::VectorXf f = Eigen::VectorXf::Zero(params.Dimension());
  const Eigen::Vector3f c = Centroid(cloud.points);
  for (size_t k = 0; k < ex.points.size(); ++k) {
    f.segment<3>(4 * k) = cloud.points.col(ex.points[k]) - c;
    f[4 * k + 3] = ex.geodesic_m[k];
  }
  return f;
}

}  // namespace posecast
