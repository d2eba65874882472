#include "posecast/renderer/wall_noise.h"

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "posecast/renderer/renderer.h"
#include "posecast/renderer/tof_noise.h"

namespace posecast {
namespace {

struct Block {
  std::vector<double> residuals;  // standardised, of every kept reading
  std::vector<double> sds;        // per pixel
  int outliers = 0, valid = 0, readings = 0;
};

// the 5 x 5 block at (cx, cy) of the frames' ranges
void Measure(const std::vector<DepthFrame>& frames, int cx, int cy, Block* b) {
  const int width = frames[0].width;
  for (int y = cy - 2; y <= cy + 2; ++y)
    for (int x = cx - 2; x <= cx + 2; ++x) {
      const size_t i = static_cast<size_t>(y) * width + x;
      std::vector<double> r;
      for (const DepthFrame& f : frames) {
        ++b->readings;
        if (!f.valid[i]) continue;
        ++b->valid;
        r.push_back(f.range_m[i]);
      }
      if (r.size() < 3) continue;
      std::vector<double> sorted = r;
      std::nth_element(sorted.begin(), sorted.begin() + sorted.size() / 2, sorted.end());
      const double median = sorted[sorted.size() / 2];
      std::vector<double> kept;
      for (double v : r) (std::abs(v - median) < 0.05 ? kept.push_back(v) : void(++b->outliers));
      if (kept.size() < 3) continue;
      double mean = 0, var = 0;
      for (double v : kept) mean += v / kept.size();
      for (double v : kept) var += (v - mean) * (v - mean) / (kept.size() - 1);
      const double sd = std::sqrt(var);
      b->sds.push_back(sd);
      if (sd > 0)
        for (double v : kept) b->residuals.push_back((v - mean) / sd);
    }
}

double Rms(const std::vector<double>& v) {
  if (v.empty()) return 0;
  double s = 0;
  for (double x : v) s += x * x;
  return std::sqrt(s / v.size());
}

}  // namespace

StatusOr<WallNoise> MeasureWallNoise(const SensorPreset& preset, double distance_m,
                                     double reflectivity, int frames, uint64_t seed) {
  if (!(distance_m > 0) || !(reflectivity > 0 && reflectivity <= 1) || frames < 3)
    return InvalidArgumentError(
        "wall noise: expected a distance > 0 m, a reflectivity in (0, 1] and at least 3 frames");
  SensorPreset p = preset;
  p.noise.reflectivity_occluder = reflectivity;  // the wall is the scene's one occluder
  POSECAST_ASSIGN_OR_RETURN(ToFSensorModel model, ToFSensorModel::Create(p));
  POSECAST_ASSIGN_OR_RETURN(std::unique_ptr<DepthRenderer> renderer,
                            CreateRenderer(RendererBackend::kEmbree));
  // the wall: 40 m x 40 m at camera depth distance_m, the camera at the origin looking along +z
  const CameraPose pose;  // camera frame = world frame
  TriangleMesh wall;
  const double h = 20;
  const Eigen::Vector3d corners[4] = {
      {-h, -h, distance_m}, {h, -h, distance_m}, {-h, h, distance_m}, {h, h, distance_m}};
  wall.vertices.resize(3, 4);
  for (int c = 0; c < 4; ++c) wall.vertices.col(c) = pose.CameraToWorld(corners[c]).cast<float>();
  wall.triangles.resize(3, 2);
  wall.triangles.col(0) << 0, 2, 1;
  wall.triangles.col(1) << 1, 2, 3;
  POSECAST_RETURN_IF_ERROR(renderer->SetOccluders({wall}));
  RenderOptions options;
  options.subsamples = p.noise.mixed_pixels ? p.noise.subsamples : 1;
  POSECAST_ASSIGN_OR_RETURN(std::vector<GeometryFrame> geometry,
                            renderer->RenderSubsamples(Camera{p.intrinsics, pose}, options));
  std::vector<DepthFrame> read(frames);
  for (int f = 0; f < frames; ++f)
    POSECAST_RETURN_IF_ERROR(model.ApplyInto(geometry, seed, static_cast<uint64_t>(f), &read[f]));
  const int w = p.intrinsics.width, hgt = p.intrinsics.height;
  if (w < 5 || hgt < 5) return InvalidArgumentError("wall noise: the image is under 5 x 5 pixels");
  Block centre, border;
  Measure(read, w / 2, hgt / 2, &centre);
  Measure(read, 2, hgt / 2, &border);
  Measure(read, w - 3, hgt / 2, &border);
  WallNoise out;
  out.distance_m = distance_m;
  out.centre_sd_m = Rms(centre.sds);
  out.border_sd_m = Rms(border.sds);
  out.outliers = centre.outliers + border.outliers;
  out.centre_valid = centre.readings ? double(centre.valid) / centre.readings : 0;
  double m4 = 0;
  const double n = static_cast<double>(centre.residuals.size());
  for (double z : centre.residuals) {
    m4 += z * z * z * z / n;
    for (int k = 0; k < 3; ++k) out.within_sd[k] += std::abs(z) <= k + 1 ? 1.0 / n : 0.0;
  }
  out.kurtosis = m4;
  // the closed form at the centre pixel: normal incidence, on the axis
  const double a = model.ReturnAmplitude(HitKind::kOccluder, distance_m, 1.0, 1.0);
  out.model_centre_sd_m = p.noise.axial ? model.AxialSigma(a) : 0.0;
  return out;
}

}  // namespace posecast
