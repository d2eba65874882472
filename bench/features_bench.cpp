// Feature extraction cost per frame on a synthetic 176 x 144 SR4000-like frame of a person-like
// stick figure 2.5 m from the sensor, with a floor, a back wall, 4 mm depth noise and scattered
// flying pixels. Every stage is timed against a baseline measured in the same run:
//   pre-processing (PCL outlier filter)     vs the brute-force O(N^2) filter
//   VFH histogram (given normals)           vs the normal estimation it needs
//   shape feature                           vs the normal estimation
//   whole VISH                              vs the sum of its parts timed one by one
//   Extract(VISH), default spec             vs the k-d tree path (outlier_search=kdtree;
//                                              frame_normals=0), alternating in one run
//   Extract(VISH) on 2 threads              vs 1 thread (FeatureExtractor::set_threads), and
//                                              whether the two vectors are the same bytes
// and prints the normal-neighbourhood sizes that chose NormalParams' default.
//
//   posecast_bench_features [frames]
//
// Prints medians per frame and ratios. No pass/fail.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <functional>
#include <iterator>
#include <vector>

#include "posecast/core/rng.h"
#include "posecast/estimators/agex.h"
#include "posecast/estimators/feature.h"
#include "posecast/estimators/hierarchy.h"
#include "posecast/estimators/preprocessing.h"
#include "posecast/estimators/shape_feature.h"
#include "posecast/estimators/vfh.h"
#include "posecast/estimators/vish.h"
#include "posecast/testing/synthetic_depth.h"

#include "bench_json.h"

namespace {

using namespace posecast;
using Clock = std::chrono::steady_clock;

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0.0 : v[v.size() / 2];
}

// median milliseconds of fn over `reps` runs, after one warm-up run
double TimeMs(int reps, const std::function<void()>& fn) {
  fn();
  std::vector<double> t;
  for (int r = 0; r < reps; ++r) {
    const auto a = Clock::now();
    fn();
    t.push_back(std::chrono::duration<double, std::milli>(Clock::now() - a).count());
  }
  return Median(t);
}

DepthImage Frame() {
  testing::SyntheticScene s = testing::StickFigure(testing::StickPose::kLeftArmSide);
  s.floor = true;
  s.wall_y = 1.5;
  DepthImage in = testing::RenderSynthetic(s, testing::Sr4000Camera(), 0.004, 7);
  Rng rng(11);  // flying pixels between the figure and the wall
  for (int i = 0; i < 150; ++i) {
    in.depth_m[rng.UniformInt(in.depth_m.size())] = static_cast<float>(rng.Uniform(2.0, 3.9));
  }
  return in;
}

void NeighbourCounts(const PointCloud& c) {
  const int n = c.size();
  std::printf("normal neighbourhoods on the pre-processed cloud (%d points, incl. the point):\n",
              n);
  for (float r : {0.01f, 0.02f, 0.03f, 0.05f}) {
    long total = 0;
    int few = 0;
    std::vector<int> counts(n, 0);
    for (int i = 0; i < n; ++i) {
      for (int j = 0; j < n; ++j) counts[i] += (c.points.col(i) - c.points.col(j)).norm() <= r;
      total += counts[i];
      few += counts[i] < 3;
    }
    std::sort(counts.begin(), counts.end());
    std::printf(
        "  radius %.2f m: mean %.1f, median %d, 5%% quantile %d, %.1f%% with < 3 (no normal)\n", r,
        double(total) / n, counts[n / 2], counts[n / 20], 100.0 * few / n);
  }
  std::vector<float> d16(n);
  std::vector<float> d(n);
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) d[j] = (c.points.col(i) - c.points.col(j)).norm();
    std::nth_element(d.begin(), d.begin() + 15, d.end());
    d16[i] = d[15];
  }
  std::sort(d16.begin(), d16.end());
  std::printf(
      "  k = 16: radius of the 16-point neighbourhood median %.3f m, 95%% quantile %.3f m\n",
      d16[n / 2], d16[n * 95 / 100]);
}

}  // namespace

int main(int argc, char** argv) {
  const int reps = argc > 1 ? std::max(1, std::atoi(argv[1])) : 20;
  const DepthImage in = Frame();
  auto raw = DepthToPointCloud(in);
  if (!raw.ok()) {
    std::fprintf(stderr, "%s\n", raw.status().ToString().c_str());
    return 1;
  }
  PreprocessParams pre;
  pre.region = WorldBox{Eigen::Vector3f(-1.5f, -1.f, 0.01f), Eigen::Vector3f(1.5f, 1.2f, 2.5f)};
  const PointCloud cropped = CropToRegion(*raw, *pre.region);
  const PointCloud cloud = *RemoveOutliers(cropped, pre.outliers);
  const Camera& cam = in.camera;
  const Eigen::Vector3f vp = cam.pose.centre.cast<float>();
  std::printf("frame %d x %d: %d valid pixels, %d in the region, %d after outlier removal\n",
              in.width, in.height, raw->size(), cropped.size(), cloud.size());
  NeighbourCounts(cloud);

  const VishParams vish;
  std::printf("\nmedian ms per frame over %d runs (1 thread):\n", reps);
  const double t_cloud = TimeMs(reps, [&] { (void)DepthToPointCloud(in); });
  const double t_pre = TimeMs(reps, [&] {
    (void)RemoveOutliers(CropToRegion(*DepthToPointCloud(in), *pre.region), pre.outliers);
  });
  const double t_brute = TimeMs(std::max(1, reps / 4), [&] {
    (void)RemoveOutliersBruteForce(CropToRegion(*DepthToPointCloud(in), *pre.region), pre.outliers);
  });
  std::printf("  depth -> point cloud              %8.3f\n", t_cloud);
  std::printf("  pre-processing (PCL filter)       %8.3f   brute force %8.3f   ratio %.3f\n", t_pre,
              t_brute, t_pre / t_brute);

  const Eigen::Matrix3Xf normals = *EstimateNormals(cloud.points, vp, vish.vfh.normals);
  const double t_normals =
      TimeMs(reps, [&] { (void)EstimateNormals(cloud.points, vp, vish.vfh.normals); });
  NormalParams r3;
  r3.k = 0;
  r3.radius_m = 0.03f;
  const double t_normals_r = TimeMs(reps, [&] { (void)EstimateNormals(cloud.points, vp, r3); });
  const double t_hist =
      TimeMs(reps, [&] { (void)ComputeVfhWithNormals(cloud.points, normals, vp, vish.vfh); });
  const double t_shape = TimeMs(reps, [&] { (void)ComputeShapeFeature(cloud.points, cam, 8); });
  std::printf("  normals, k = 16 (whole cloud)     %8.3f   radius 0.03 m %6.3f   ratio %.3f\n",
              t_normals, t_normals_r, t_normals / t_normals_r);
  std::printf("  VFH histogram given normals       %8.3f   vs normals    %6.3f   ratio %.3f\n",
              t_hist, t_normals, t_hist / t_normals);
  std::printf("  shape feature (whole cloud)       %8.3f   vs normals    %6.3f   ratio %.3f\n",
              t_shape, t_normals, t_shape / t_normals);

  // VISH against the sum of its parts, each part timed alone
  const Hierarchy tree = *BuildHierarchy(cloud, cam.pose, vish.hierarchy);
  double parts = TimeMs(reps, [&] { (void)BuildHierarchy(cloud, cam.pose, vish.hierarchy); });
  double parts_normals = 0, parts_hist = 0, parts_shape = 0;
  for (const HierarchyNode& node : tree.nodes) {
    Eigen::Matrix3Xf pts(3, node.points.size());
    for (size_t j = 0; j < node.points.size(); ++j) pts.col(j) = cloud.points.col(node.points[j]);
    const Eigen::Matrix3Xf nn = *EstimateNormals(pts, vp, vish.vfh.normals);
    parts_normals += TimeMs(reps, [&] { (void)EstimateNormals(pts, vp, vish.vfh.normals); });
    parts_hist += TimeMs(reps, [&] { (void)ComputeVfhWithNormals(pts, nn, vp, vish.vfh); });
    parts_shape += TimeMs(reps, [&] { (void)ComputeShapeFeature(pts, cam, 8); });
  }
  parts += parts_normals + parts_hist + parts_shape;
  const double t_vish = TimeMs(reps, [&] { (void)ComputeVish(cloud, cam, vish); });
  std::printf("  VISH (7 nodes, given P_H)         %8.3f   sum of parts  %6.3f   ratio %.3f\n",
              t_vish, parts, t_vish / parts);
  std::printf("    parts: normals %.3f, VFH histograms %.3f, shape %.3f, hierarchy %.3f\n",
              parts_normals, parts_hist, parts_shape,
              parts - parts_normals - parts_hist - parts_shape);

  const double t_gvfh = TimeMs(reps, [&] { (void)ComputeVfh(cloud.points, vp, vish.vfh); });
  const double t_agex = TimeMs(reps, [&] { (void)ComputeAgex(cloud, AgexParams{}); });
  std::printf("  global VFH (given P_H)            %8.3f   vs VISH       %6.3f   ratio %.3f\n",
              t_gvfh, t_vish, t_gvfh / t_vish);
  std::printf("  AGEX, K = 5 (given P_H)           %8.3f   vs VISH       %6.3f   ratio %.3f\n",
              t_agex, t_vish, t_agex / t_vish);
  // the organised-image path: outliers from a pixel window, normals once per frame
  OutlierRemovalParams window = pre.outliers;
  window.search = NeighbourSearch::kImageWindow;
  const double t_pre_window = TimeMs(reps, [&] {
    (void)RemoveOutliers(CropToRegion(*DepthToPointCloud(in), *pre.region), window);
  });
  const PointCloud cloud_w = *RemoveOutliers(cropped, window);
  std::vector<int> kept_a(cloud.pixel_index.begin(), cloud.pixel_index.end());
  std::vector<int> kept_b(cloud_w.pixel_index.begin(), cloud_w.pixel_index.end());
  std::vector<int> both;
  std::set_intersection(kept_a.begin(), kept_a.end(), kept_b.begin(), kept_b.end(),
                        std::back_inserter(both));
  const double same_points =
      1.0 - static_cast<double>(kept_a.size() + kept_b.size() - 2 * both.size()) / cropped.size();
  const double t_normals_w =
      TimeMs(reps, [&] { (void)EstimateNormalsImageWindow(cloud, vp, vish.vfh.normals, 3); });
  VishParams fast_vish = vish;
  fast_vish.frame_normals = true;
  const double t_vish_w = TimeMs(reps, [&] { (void)ComputeVish(cloud, cam, fast_vish); });
  std::printf("\norganised-image path (pixel windows, no k-d tree):\n");
  std::printf("  pre-processing (11 x 11 window)   %8.3f   PCL filter    %6.3f   ratio %.3f\n",
              t_pre_window, t_pre, t_pre_window / t_pre);
  std::printf("    same keep/drop decision as PCL's filter for %.2f %% of the %d points\n",
              100 * same_points, cropped.size());
  std::printf("  normals, k = 16 (7 x 7 window)    %8.3f   k-d tree      %6.3f   ratio %.3f\n",
              t_normals_w, t_normals, t_normals_w / t_normals);
  std::printf("  VISH, normals once per frame      %8.3f   per node      %6.3f   ratio %.3f\n",
              t_vish_w, t_vish, t_vish_w / t_vish);

  const std::string region = "region=-1.5,-1,0.01,1.5,1.2,2.5";
  posecast::bench::JsonLine json("features");
  json.Add("preprocess_window_ms", t_pre_window)
      .Add("preprocess_window_same_points", same_points)
      .Add("normals_window_ms", t_normals_w)
      .Add("vish_frame_normals_ms", t_vish_w)
      .Add("vish_frame_over_node_normals", t_vish_w / t_vish);
  json.Add("points", cloud.size())
      .Add("cloud_ms", t_cloud)
      .Add("preprocess_pcl_ms", t_pre)
      .Add("preprocess_brute_ms", t_brute)
      .Add("preprocess_pcl_over_brute", t_pre / t_brute)
      .Add("normals_k16_ms", t_normals)
      .Add("vfh_given_normals_ms", t_hist)
      .Add("vish_given_cloud_ms", t_vish)
      .Add("vish_parts_normals_ms", parts_normals)
      .Add("global_vfh_ms", t_gvfh)
      .Add("agex_ms", t_agex);
  // the default specs: the organised-image path
  for (const char* name : {"VISH", "VFH", "AGEX"}) {
    auto e = MakeFeatureExtractor(std::string(name) + ":" + region);
    const double t = TimeMs(reps, [&] { (void)(*e)->Extract(in); });
    std::printf("  Extract(%s) end to end          %8.3f   vs pre-proc.  %6.3f   ratio %.3f\n",
                name, t, t_pre, t / t_pre);
    std::string key = name;
    for (char& c : key) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    json.Add(key + "_end_to_end_ms", t);
  }
  // the default spec (the organised-image path) against the k-d tree path of the same frame,
  // alternating so that both see the same machine state
  auto new_vish = MakeFeatureExtractor("VISH:" + region);
  auto old_vish = MakeFeatureExtractor("VISH:" + region + ";outlier_search=kdtree;frame_normals=0");
  std::vector<double> t_new_runs, t_old_runs;
  for (int r = 0; r < reps; ++r) {
    t_new_runs.push_back(TimeMs(1, [&] { (void)(*new_vish)->Extract(in); }));
    t_old_runs.push_back(TimeMs(1, [&] { (void)(*old_vish)->Extract(in); }));
  }
  const double t_new = Median(t_new_runs), t_old = Median(t_old_runs);
  // the same spec on two threads inside one call, alternating with one thread; the vectors
  // must be the same bytes
  auto two_vish = MakeFeatureExtractor("VISH:" + region);
  (*two_vish)->set_threads(2);
  std::vector<double> t_one_runs, t_two_runs;
  for (int r = 0; r < reps; ++r) {
    t_one_runs.push_back(TimeMs(1, [&] { (void)(*new_vish)->Extract(in); }));
    t_two_runs.push_back(TimeMs(1, [&] { (void)(*two_vish)->Extract(in); }));
  }
  const double t_one = Median(t_one_runs), t_two = Median(t_two_runs);
  const Eigen::VectorXf f_one = *(*new_vish)->Extract(in), f_two = *(*two_vish)->Extract(in);
  const bool same_bytes =
      f_one.size() == f_two.size() &&
      std::memcmp(f_one.data(), f_two.data(), sizeof(float) * f_one.size()) == 0;
  // the organised path's vector against the k-d tree path's (different neighbours, normals)
  const Eigen::VectorXf f_old = *(*old_vish)->Extract(in);
  const double rel_l2_old = (f_one - f_old).norm() / f_old.norm();
  std::printf("\nExtract(VISH) end to end, default spec against the k-d tree path, %d runs each:\n",
              reps);
  std::printf("  organised-image path (default)    %8.3f   (%s)\n", t_new,
              (*new_vish)->spec().c_str());
  std::printf("  k-d tree path (old default)       %8.3f   ratio new / old %.3f\n", t_old,
              t_new / t_old);
  std::printf("    of the new path: pre-processing %.3f, frame normals %.3f\n", t_pre_window,
              t_normals_w);
  std::printf("  organised-image path, 2 threads   %8.3f   1 thread %8.3f   ratio %.3f\n", t_two,
              t_one, t_two / t_one);
  std::printf(
      "    vectors of 1 and 2 threads byte-identical: %s; relative L2 to the k-d tree "
      "path's %.4f\n",
      same_bytes ? "yes" : "NO", rel_l2_old);
  json.Add("old_path_ms", t_old)
      .Add("vish_new_over_old", t_new / t_old)
      .Add("vish_end_to_end_new_ms", t_new)
      .Add("preprocess_ms", t_pre_window)
      .Add("normals_ms", t_normals_w)
      .Add("vish_end_to_end_2_threads_ms", t_two)
      .Add("vish_2_threads_over_1", t_two / t_one)
      .Add("vish_threads_same_bytes", same_bytes ? 1 : 0)
      .Add("vish_rel_l2_to_old_path", rel_l2_old);
  json.Print();
  return 0;
}
