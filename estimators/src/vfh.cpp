#include "posecast/estimators/vfh.h"

#include <pcl/features/normal_3d.h>
#include <pcl/features/vfh.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/search/brute_force.h>
#include <pcl/search/kdtree.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <sstream>

namespace posecast {

Status NormalParams::Validate() const {
  const bool by_k = k > 0;
  const bool by_r = std::isfinite(radius_m) && radius_m > 0.f;
  if (k < 0 || by_k == by_r) {
    return InvalidArgumentError(
        "normals: exactly one of 'normals' k (neighbours, >= 3) or radius (metres, > 0) must be "
        "set, got " +
        ToString());
  }
  if (by_k && k < 3) {
    return InvalidArgumentError("normals: 'normals' k must be >= 3 for a plane fit, got " +
                                std::to_string(k));
  }
  return Status::Ok();
}

std::string NormalParams::ToString() const {
  if (k > 0) return "k" + std::to_string(k);
  std::ostringstream s;
  s << "r" << radius_m;
  return s.str();
}

StatusOr<NormalParams> NormalParams::Parse(const std::string& text) {
  const auto bad = [&] {
    return InvalidArgumentError("normals: 'normals' value '" + text +
                                "' is not k<count> or r<metres>, e.g. 'k16' or 'r0.03'");
  };
  if (text.size() < 2) return bad();
  char* end = nullptr;
  NormalParams p;
  if (text[0] == 'k') {
    const long k = std::strtol(text.c_str() + 1, &end, 10);
    if (*end != '\0' || k > 100000) return bad();
    p.k = static_cast<int>(k);
  } else if (text[0] == 'r') {
    p.k = 0;
    p.radius_m = std::strtof(text.c_str() + 1, &end);
    if (*end != '\0') return bad();
  } else {
    return bad();
  }
  POSECAST_RETURN_IF_ERROR(p.Validate());
  return p;
}

namespace {

pcl::PointCloud<pcl::PointXYZ>::Ptr ToPcl(const Eigen::Ref<const Eigen::Matrix3Xf>& points) {
  pcl::PointCloud<pcl::PointXYZ>::Ptr out(new pcl::PointCloud<pcl::PointXYZ>);
  out->resize(points.cols());
  for (Eigen::Index i = 0; i < points.cols(); ++i) {
    (*out)[i].x = points(0, i);
    (*out)[i].y = points(1, i);
    (*out)[i].z = points(2, i);
  }
  out->width = static_cast<uint32_t>(points.cols());
  out->height = 1;
  out->is_dense = true;
  return out;
}

}  // namespace

StatusOr<Eigen::Matrix3Xf> EstimateNormals(const Eigen::Ref<const Eigen::Matrix3Xf>& points,
                                           const Eigen::Vector3f& viewpoint,
                                           const NormalParams& params) {
  POSECAST_RETURN_IF_ERROR(params.Validate());
  const float nan = std::numeric_limits<float>::quiet_NaN();
  Eigen::Matrix3Xf normals = Eigen::Matrix3Xf::Constant(3, points.cols(), nan);
  if (points.cols() < 3) return normals;
  if (!points.allFinite()) {
    return InvalidArgumentError("normals: the points hold non-finite coordinates");
  }
  auto cloud = ToPcl(points);
  pcl::NormalEstimation<pcl::PointXYZ, pcl::Normal> ne;
  ne.setInputCloud(cloud);
  ne.setSearchMethod(pcl::search::KdTree<pcl::PointXYZ>::Ptr(
      new pcl::search::KdTree<pcl::PointXYZ>(/*sorted=*/false)));
  if (params.k > 0) {
    ne.setKSearch(params.k);
  } else {
    ne.setRadiusSearch(params.radius_m);
  }
  ne.setViewPoint(viewpoint.x(), viewpoint.y(), viewpoint.z());
  pcl::PointCloud<pcl::Normal> out;
  ne.compute(out);
  if (static_cast<Eigen::Index>(out.size()) != points.cols()) {
    return InternalError("normals: PCL returned " + std::to_string(out.size()) + " normals for " +
                         std::to_string(points.cols()) + " points");
  }
  for (Eigen::Index i = 0; i < points.cols(); ++i) {
    const pcl::Normal& n = out[i];
    if (std::isfinite(n.normal_x) && std::isfinite(n.normal_y) && std::isfinite(n.normal_z)) {
      normals.col(i) << n.normal_x, n.normal_y, n.normal_z;
    }
  }
  return normals;
}

StatusOr<Eigen::VectorXf> ComputeVfhWithNormals(const Eigen::Ref<const Eigen::Matrix3Xf>& points,
                                                const Eigen::Ref<const Eigen::Matrix3Xf>& normals,
                                                const Eigen::Vector3f& viewpoint,
                                                const VfhParams& params) {
  if (normals.cols() != points.cols()) {
    return InvalidArgumentError("vfh: " + std::to_string(normals.cols()) + " normals for " +
                                std::to_string(points.cols()) + " points");
  }
  // PCL's viewpoint loop does not skip NaN normals: keep only points that have one
  pcl::PointCloud<pcl::PointXYZ>::Ptr cloud(new pcl::PointCloud<pcl::PointXYZ>);
  pcl::PointCloud<pcl::Normal>::Ptr pcl_normals(new pcl::PointCloud<pcl::Normal>);
  cloud->reserve(points.cols());
  pcl_normals->reserve(points.cols());
  for (Eigen::Index i = 0; i < points.cols(); ++i) {
    if (!normals.col(i).allFinite() || !points.col(i).allFinite()) continue;
    cloud->push_back(pcl::PointXYZ(points(0, i), points(1, i), points(2, i)));
    pcl_normals->push_back(pcl::Normal(normals(0, i), normals(1, i), normals(2, i)));
  }
  Eigen::VectorXf hist = Eigen::VectorXf::Zero(kVfhBins);
  if (cloud->size() < 3) return hist;

  pcl::VFHEstimation<pcl::PointXYZ, pcl::Normal, pcl::VFHSignature308> vfh;
  vfh.setInputCloud(cloud);
  vfh.setInputNormals(pcl_normals);
  // the one global signature looks up no neighbours, but Feature::initCompute hands the input
  // to a search object on every call: a brute-force one only stores the pointer, where a k-d
  // tree would be built for nothing (the larger part of the histogram's time)
  vfh.setSearchMethod(pcl::search::BruteForce<pcl::PointXYZ>::Ptr(
      new pcl::search::BruteForce<pcl::PointXYZ>(/*sorted=*/false)));
  vfh.setViewPoint(viewpoint.x(), viewpoint.y(), viewpoint.z());
  vfh.setNormalizeBins(true);
  vfh.setNormalizeDistance(params.fill_distance_component);
  vfh.setFillSizeComponent(params.fill_distance_component);
  pcl::PointCloud<pcl::VFHSignature308> out;
  vfh.compute(out);
  if (out.size() != 1) return InternalError("vfh: PCL returned no signature");
  for (int b = 0; b < kVfhBins; ++b) hist[b] = out[0].histogram[b];
  if (!hist.allFinite()) return InternalError("vfh: PCL returned non-finite bins");
  return hist;
}

StatusOr<Eigen::VectorXf> ComputeVfh(const Eigen::Ref<const Eigen::Matrix3Xf>& points,
                                     const Eigen::Vector3f& viewpoint, const VfhParams& params) {
  POSECAST_ASSIGN_OR_RETURN(Eigen::Matrix3Xf normals,
                            EstimateNormals(points, viewpoint, params.normals));
  return ComputeVfhWithNormals(points, normals, viewpoint, params);
}

}  // namespace posecast
