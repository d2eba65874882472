// Skinning throughput on the 24k-vertex female body: LinearBlendSkinner on 1 and 2 threads
// against the naive double-precision SkinReference, measured in the same run.
//
//   posecast_bench_skinning [body.glb] [frames]
//
// Prints the median time per frame of each and the ratios. No pass/fail.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "posecast/bodies/skinned_mesh.h"
#include "posecast/bodies/skinning.h"
#include "posecast/core/data_paths.h"
#include "posecast/core/rng.h"

#include "bench_json.h"

namespace {

using Clock = std::chrono::steady_clock;

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0.0 : v[v.size() / 2];
}

// a smoothly varying pose: every joint swings about its own random axis
std::vector<posecast::SkeletonPose> MakePoses(const posecast::Skeleton& s, int frames) {
  posecast::Rng rng(2016);
  std::vector<Eigen::Vector3d> axis(s.joint_count());
  std::vector<double> phase(s.joint_count());
  for (int j = 0; j < s.joint_count(); ++j) {
    axis[j] = Eigen::Vector3d(rng.Normal(), rng.Normal(), rng.Normal()).normalized();
    phase[j] = rng.Uniform(0, 2 * M_PI);
  }
  std::vector<posecast::SkeletonPose> poses;
  for (int f = 0; f < frames; ++f) {
    posecast::SkeletonPose p = s.RestPose();
    for (int j = 0; j < s.joint_count(); ++j)
      p.rotation[j] =
          p.rotation[j] * Eigen::AngleAxisd(0.4 * std::sin(0.05 * f + phase[j]), axis[j]);
    poses.push_back(std::move(p));
  }
  return poses;
}

}  // namespace

int main(int argc, char** argv) {
  const std::string path =
      argc > 1 ? argv[1] : posecast::DataPath("bodies/quaternius-human-female.glb");
  const int frames = argc > 2 ? std::max(1, std::atoi(argv[2])) : 300;
  const auto mesh = posecast::LoadSkinnedMesh(path);
  if (!mesh.ok()) {
    std::fprintf(stderr, "%s\n", mesh.status().ToString().c_str());
    return 1;
  }
  const posecast::LinearBlendSkinner skinner(*mesh);
  const auto poses = MakePoses(mesh->skeleton, frames);

  std::vector<double> t1, t2, tref;
  posecast::TriangleMesh out1, out2;
  double checksum = 0, worst = 0;
  for (int f = 0; f < frames; ++f) {
    auto a = Clock::now();
    skinner.Skin(poses[f], &out1, 1);
    auto b = Clock::now();
    skinner.Skin(poses[f], &out2, 2);
    auto c = Clock::now();
    const Eigen::Matrix3Xd ref = posecast::SkinReference(*mesh, poses[f]);
    auto d = Clock::now();
    t1.push_back(std::chrono::duration<double, std::micro>(b - a).count());
    t2.push_back(std::chrono::duration<double, std::micro>(c - b).count());
    tref.push_back(std::chrono::duration<double, std::micro>(d - c).count());
    checksum += out1.vertices(2, f % out1.vertices.cols()) + out2.vertices(0, 0);
    worst = std::max(worst, (out2.vertices.cast<double>() - ref).cwiseAbs().maxCoeff());
  }
  const double m1 = Median(t1), m2 = Median(t2), mref = Median(tref);
  std::printf("body %s: %d vertices, %d joints, %d frames\n", path.c_str(), mesh->vertex_count(),
              mesh->skeleton.joint_count(), frames);
  std::printf(
      "median per frame: LinearBlendSkinner 1 thread %.1f us, 2 threads %.1f us, "
      "SkinReference %.1f us\n",
      m1, m2, mref);
  std::printf(
      "ratios: reference / 1 thread %.2f, reference / 2 threads %.2f, "
      "1 thread / 2 threads %.2f\n",
      mref / m1, mref / m2, m1 / m2);
  std::printf("max |skinner - reference| %.2g m (checksum %.3f)\n", worst, checksum);
  posecast::bench::JsonLine("skinning")
      .Add("vertices", mesh->vertex_count())
      .Add("frames", frames)
      .Add("skinner_1thr_us", m1)
      .Add("skinner_2thr_us", m2)
      .Add("reference_us", mref)
      .Add("reference_over_1thr", mref / m1)
      .Add("max_error_m", worst)
      .Print();
  return 0;
}
