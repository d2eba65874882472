#include "posecast/estimators/preprocessing.h"

#include <pcl/filters/statistical_outlier_removal.h>
#include <pcl/kdtree/kdtree_flann.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

namespace posecast {
namespace {

pcl::PointCloud<pcl::PointXYZ>::Ptr ToPcl(const PointCloud& cloud) {
  pcl::PointCloud<pcl::PointXYZ>::Ptr out(new pcl::PointCloud<pcl::PointXYZ>);
  out->resize(cloud.size());
  for (int i = 0; i < cloud.size(); ++i) {
    (*out)[i].x = cloud.points(0, i);
    (*out)[i].y = cloud.points(1, i);
    (*out)[i].z = cloud.points(2, i);
  }
  out->width = static_cast<uint32_t>(cloud.size());
  out->height = 1;
  out->is_dense = true;
  return out;
}

// Z of Eq. (2.4) thresholded as the rule says; mean and sample sigma over all points.
std::vector<int> Inliers(const std::vector<double>& d, const OutlierRemovalParams& params) {
  double sum = 0, sq = 0;
  for (double x : d) {
    sum += x;
    sq += x * x;
  }
  const double n = static_cast<double>(d.size());
  const double mean = sum / n;
  const double sigma = std::sqrt(std::max(0.0, (sq - sum * sum / n) / (n - 1)));
  std::vector<int> keep;
  keep.reserve(d.size());
  for (size_t i = 0; i < d.size(); ++i) {
    const double dev = d[i] - mean;
    const bool outlier = params.rule == OutlierRule::kUpperTail
                             ? dev > params.stddev_mult * sigma
                             : std::abs(dev) > params.stddev_mult * sigma;
    if (!outlier) keep.push_back(static_cast<int>(i));
  }
  return keep;
}

}  // namespace

PointCloud CropToRegion(const PointCloud& cloud, const WorldBox& region) {
  std::vector<int> keep;
  keep.reserve(cloud.size());
  for (int i = 0; i < cloud.size(); ++i) {
    if (region.Contains(cloud.points.col(i))) keep.push_back(i);
  }
  return SelectPoints(cloud, keep);
}

Status OutlierRemovalParams::Validate() const {
  if (mean_k < 1) {
    return InvalidArgumentError("outlier removal: 'outlier_k' must be >= 1, got " +
                                std::to_string(mean_k));
  }
  if (search == NeighbourSearch::kImageWindow && (window_px < 1 || window_px > 50)) {
    return InvalidArgumentError(
        "outlier removal: 'outlier_window' must be in [1, 50] pixels, got " +
        std::to_string(window_px));
  }
  if (!std::isfinite(stddev_mult) || stddev_mult < 0) {
    return InvalidArgumentError("outlier removal: 'outlier_sigma' must be finite and >= 0, got " +
                                std::to_string(stddev_mult));
  }
  return Status::Ok();
}

std::vector<double> MeanNeighbourDistancesBruteForce(const PointCloud& cloud, int mean_k) {
  const int n = cloud.size();
  std::vector<double> out(n, 0.0);
  std::vector<float> dist(n > 0 ? n - 1 : 0);
  for (int i = 0; i < n; ++i) {
    int m = 0;
    for (int j = 0; j < n; ++j) {
      if (j != i) dist[m++] = (cloud.points.col(i) - cloud.points.col(j)).squaredNorm();
    }
    const int k = std::min(mean_k, m);
    if (k == 0) continue;
    std::nth_element(dist.begin(), dist.begin() + (k - 1), dist.begin() + m);
    double s = 0;
    for (int j = 0; j < k; ++j) s += std::sqrt(static_cast<double>(dist[j]));
    out[i] = s / k;
  }
  return out;
}

StatusOr<PointCloud> RemoveOutliersBruteForce(const PointCloud& cloud,
                                              const OutlierRemovalParams& params) {
  POSECAST_RETURN_IF_ERROR(params.Validate());
  if (cloud.size() < params.mean_k + 2) return cloud;
  return SelectPoints(cloud,
                      Inliers(MeanNeighbourDistancesBruteForce(cloud, params.mean_k), params));
}

StatusOr<PointCloud> RemoveOutliers(const PointCloud& cloud, const OutlierRemovalParams& params,
                                    int threads) {
  POSECAST_RETURN_IF_ERROR(params.Validate());
  if (cloud.size() < params.mean_k + 2) return cloud;
  if (!cloud.points.allFinite()) {
    return InvalidArgumentError("outlier removal: the cloud holds non-finite coordinates");
  }
  if (params.search == NeighbourSearch::kImageWindow) {
    POSECAST_ASSIGN_OR_RETURN(
        std::vector<double> d,
        MeanNeighbourDistancesImageWindow(cloud, params.mean_k, params.window_px, threads));
    return SelectPoints(cloud, Inliers(d, params));
  }
  auto pcl_cloud = ToPcl(cloud);
  if (params.rule == OutlierRule::kUpperTail) {
    pcl::StatisticalOutlierRemoval<pcl::PointXYZ> sor;
    sor.setInputCloud(pcl_cloud);
    sor.setMeanK(params.mean_k);
    sor.setStddevMulThresh(params.stddev_mult);
    pcl::Indices kept;
    sor.filter(kept);  // ascending input order
    return SelectPoints(cloud, std::vector<int>(kept.begin(), kept.end()));
  }
  // two-sided: the same k-d tree distances, our threshold
  pcl::KdTreeFLANN<pcl::PointXYZ> tree;
  tree.setInputCloud(pcl_cloud);
  std::vector<double> d(cloud.size());
  pcl::Indices nn(params.mean_k + 1);
  std::vector<float> nn_sq(params.mean_k + 1);
  for (int i = 0; i < cloud.size(); ++i) {
    const int found = tree.nearestKSearch((*pcl_cloud)[i], params.mean_k + 1, nn, nn_sq);
    double s = 0;
    for (int j = 1; j < found; ++j) s += std::sqrt(static_cast<double>(nn_sq[j]));
    d[i] = found > 1 ? s / (found - 1) : 0.0;
  }
  return SelectPoints(cloud, Inliers(d, params));
}

Status PreprocessParams::Validate() const {
  if (region && !(region->min.array() <= region->max.array()).all()) {
    return InvalidArgumentError("pre-processing: 'region' needs min <= max on every axis");
  }
  return remove_outliers ? outliers.Validate() : Status::Ok();
}

CloudSummary SummariseCloud(const PointCloud& cloud) {
  CloudSummary s;
  s.points = cloud.size();
  if (cloud.empty()) return s;
  std::vector<float> v(static_cast<size_t>(cloud.size()));
  const size_t lo = v.size() * 2 / 100, hi = v.size() - 1 - v.size() * 2 / 100;
  for (int axis = 0; axis < 3; ++axis) {
    for (int i = 0; i < cloud.size(); ++i) v[static_cast<size_t>(i)] = cloud.points(axis, i);
    std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(lo), v.end());
    s.low[axis] = v[lo];
    std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(hi), v.end());
    s.high[axis] = v[hi];
  }
  return s;
}

Status CheckPersonCloud(const CloudSummary& kept) {
  char why[200];
  if (kept.points < kMinPersonPoints) {
    std::snprintf(why, sizeof why,
                  "no person found: the pre-processed frame holds %d points, a person at least %d",
                  kept.points, kMinPersonPoints);
    return NoPersonError(why);
  }
  const Eigen::Vector3d extent = kept.high - kept.low;
  if (extent.x() > kMaxPersonWidthM || extent.y() > kMaxPersonWidthM ||
      extent.z() > kMaxPersonHeightM) {
    std::snprintf(why, sizeof why,
                  "no person found: the pre-processed points span %.2f x %.2f x %.2f m (x, y, "
                  "height; 2nd-98th percentiles), more than a person's %.1f x %.1f x %.1f m",
                  extent.x(), extent.y(), extent.z(), kMaxPersonWidthM, kMaxPersonWidthM,
                  kMaxPersonHeightM);
    return NoPersonError(why);
  }
  return Status::Ok();
}

StatusOr<PointCloud> Preprocess(const PointCloud& cloud, const PreprocessParams& params,
                                int threads) {
  POSECAST_RETURN_IF_ERROR(params.Validate());
  PointCloud a = params.region ? CropToRegion(cloud, *params.region) : cloud;
  if (!params.remove_outliers) return a;
  return RemoveOutliers(a, params.outliers, threads);
}

}  // namespace posecast
