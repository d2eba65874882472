#include "posecast/renderer/tof_noise.h"

#include <algorithm>
#include <cmath>
#include <complex>
#include <string>

#include "posecast/core/parallel.h"
#include "posecast/core/rng.h"

namespace posecast {
namespace {

constexpr double kPi = 3.14159265358979323846;

}  // namespace

StatusOr<ToFSensorModel> ToFSensorModel::Create(const SensorPreset& preset) {
  POSECAST_RETURN_IF_ERROR(ValidateSensorPreset(preset));
  return ToFSensorModel(preset);
}

double ToFSensorModel::ReturnAmplitude(HitKind kind, double range_m, double incidence_cos,
                                       double axis_cos) const {
  const ToFNoiseParameters& p = preset_.noise;
  double rho = 0;
  switch (kind) {
    case HitKind::kBody: rho = p.reflectivity_body; break;
    case HitKind::kOccluder: rho = p.reflectivity_occluder; break;
    case HitKind::kNothing: return 0.0;
  }
  if (!(range_m > 0)) return 0.0;
  const double q = p.reference_range_m / range_m;
  double a = rho / p.reference_reflectivity * std::max(0.0, incidence_cos) * q * q;
  if (p.vignetting) {
    const double c2 = std::clamp(axis_cos, 0.0, 1.0) * std::clamp(axis_cos, 0.0, 1.0);
    a *= c2 * c2;
  }
  return a;
}

double ToFSensorModel::AxialSigma(double amplitude) const {
  return preset_.noise.sigma_ref_m / std::max(amplitude, 1e-9);
}

double ToFSensorModel::WigglingError(double range_m) const {
  const ToFNoiseParameters& p = preset_.noise;
  const double period = preset_.UnambiguousRange() / 4.0;
  return p.wiggling_amplitude_m * std::sin(2 * kPi * range_m / period + p.wiggling_phase_rad);
}

std::vector<double> ToFSensorModel::SubframeTimes(int count) const {
  std::vector<double> t;
  const double T = preset_.IntegrationTime();
  for (int k = 0; k < count; ++k) t.push_back((k + 0.5) / count * T);
  return t;
}

StatusOr<DepthFrame> ToFSensorModel::Apply(const std::vector<GeometryFrame>& subsamples,
                                           uint64_t seed, uint64_t frame_index,
                                           int threads) const {
  DepthFrame out;
  POSECAST_RETURN_IF_ERROR(ApplyImpl({&subsamples}, seed, frame_index, threads, &out));
  return out;
}

Status ToFSensorModel::ApplyInto(const std::vector<GeometryFrame>& subsamples, uint64_t seed,
                                 uint64_t frame_index, DepthFrame* out, int threads) const {
  POSECAST_CHECK(out != nullptr);
  return ApplyImpl({&subsamples}, seed, frame_index, threads, out);
}

StatusOr<DepthFrame> ToFSensorModel::ApplySubframes(
    const std::vector<std::vector<GeometryFrame>>& subframes, uint64_t seed, uint64_t frame_index,
    int threads) const {
  std::vector<const std::vector<GeometryFrame>*> pointers;
  for (const auto& sub : subframes) pointers.push_back(&sub);
  DepthFrame out;
  POSECAST_RETURN_IF_ERROR(ApplyImpl(pointers, seed, frame_index, threads, &out));
  return out;
}

Status ToFSensorModel::ApplyImpl(const std::vector<const std::vector<GeometryFrame>*>& subframes,
                                 uint64_t seed, uint64_t frame_index, int threads,
                                 DepthFrame* out_frame) const {
  const CameraIntrinsics& k = preset_.intrinsics;
  const ToFNoiseParameters& p = preset_.noise;
  if (subframes.empty()) return InvalidArgumentError("ToF model: no sub-frames given");
  const size_t per_subframe = subframes[0]->size();
  const int s = static_cast<int>(std::lround(std::sqrt(static_cast<double>(per_subframe))));
  if (per_subframe == 0 || static_cast<size_t>(s) * s != per_subframe)
    return InvalidArgumentError("ToF model: expected S*S subsample frames per sub-frame, got " +
                                std::to_string(per_subframe));
  const size_t n = static_cast<size_t>(k.width) * k.height;
  for (size_t f = 0; f < subframes.size(); ++f) {
    if (subframes[f]->size() != per_subframe)
      return InvalidArgumentError("ToF model: sub-frame " + std::to_string(f) + " has " +
                                  std::to_string(subframes[f]->size()) +
                                  " subsample frames, expected " + std::to_string(per_subframe));
    for (const GeometryFrame& g : *subframes[f]) {
      if (g.width != k.width || g.height != k.height || g.range_m.size() != n ||
          g.depth_m.size() != n || g.hit_kind.size() != n || g.incidence_cos.size() != n ||
          g.body_part.size() != n)
        return InvalidArgumentError(
            "ToF model: geometry of " + std::to_string(g.width) + "x" + std::to_string(g.height) +
            " does not match the preset's " + std::to_string(k.width) + "x" +
            std::to_string(k.height) + " pixels");
    }
  }

  // with mixed pixels off, only the centre-most subsample of each sub-frame counts
  std::vector<const GeometryFrame*> samples;
  for (const std::vector<GeometryFrame>* sub_ptr : subframes) {
    const std::vector<GeometryFrame>& sub = *sub_ptr;
    if (p.mixed_pixels) {
      for (const GeometryFrame& g : sub) samples.push_back(&g);
    } else {
      samples.push_back(&sub[(s / 2) * s + s / 2]);
    }
  }
  const double wave = 4 * kPi * preset_.modulation_frequency_hz / kSpeedOfLight;  // rad / m
  const double r_amb = preset_.UnambiguousRange();
  const double inv_count = 1.0 / samples.size();

  DepthFrame& out = *out_frame;
  out.Resize(k.width, k.height);
  const int blocks = (k.height + kToFRowBlock - 1) / kToFRowBlock;
  auto process_block = [&](int block) {
    Rng rng = Rng::Stream(seed, frame_index, static_cast<uint64_t>(block));
    std::vector<double> amp(samples.size());
    const int y1 = std::min(k.height, (block + 1) * kToFRowBlock);
    for (int y = block * kToFRowBlock; y < y1; ++y) {
      for (int x = 0; x < k.width; ++x) {
        const size_t i = static_cast<size_t>(y) * k.width + x;
        // amplitude-weighted mean range as the phase reference keeps the sum unwrapped
        double a_sum = 0, ar_sum = 0;
        for (size_t j = 0; j < samples.size(); ++j) {
          const GeometryFrame* g = samples[j];
          const HitKind kind = static_cast<HitKind>(g->hit_kind[i]);
          amp[j] = 0;
          if (kind == HitKind::kNothing) continue;
          const double r = g->range_m[i];
          amp[j] = ReturnAmplitude(kind, r, g->incidence_cos[i], g->depth_m[i] / r);
          a_sum += amp[j];
          ar_sum += amp[j] * r;
        }
        if (!(a_sum > 0)) continue;
        const double r_ref = ar_sum / a_sum;
        std::complex<double> z(0, 0);
        for (size_t j = 0; j < samples.size(); ++j) {
          if (amp[j] == 0) continue;
          z += amp[j] * std::polar(1.0, wave * (samples[j]->range_m[i] - r_ref));
        }
        z *= inv_count;
        const double amplitude = std::abs(z);
        if (!(amplitude > 0)) continue;
        double r = r_ref + std::arg(z) / wave;

        // labels from the return closest to what the pixel reads
        const GeometryFrame* best = nullptr;
        double best_d = 0;
        for (const GeometryFrame* g : samples) {
          if (g->hit_kind[i] == 0) continue;
          const double d = std::abs(g->range_m[i] - r);
          if (!best || d < best_d) best = g, best_d = d;
        }
        out.hit_kind[i] = best->hit_kind[i];
        out.body_part[i] = best->body_part[i];

        if (p.wiggling) r += WigglingError(r);
        if (p.axial) r += rng.Normal(0.0, AxialSigma(amplitude));
        double measured_amplitude = amplitude;
        bool valid = true;
        if (p.dropout) {
          measured_amplitude = std::max(0.0, amplitude + rng.Normal(0.0, p.amplitude_sigma));
          if (measured_amplitude < p.dropout_amplitude) valid = false;
        }
        if (valid && p.outliers && rng.Uniform() < p.outlier_probability)
          r = rng.Uniform(preset_.min_range_m, preset_.max_range_m);
        if (p.phase_wrapping) {
          r = std::fmod(r, r_amb);
          if (r < 0) r += r_amb;
        }
        if (p.range_limits && (r < preset_.min_range_m || r > preset_.max_range_m)) valid = false;
        const double dir_norm = k.Unproject(x, y).norm();
        double depth = r / dir_norm;
        if (p.quantisation && preset_.depth_step_m > 0) {
          depth = std::round(depth / preset_.depth_step_m) * preset_.depth_step_m;
          r = depth * dir_norm;
        }
        if (!(depth > 0)) valid = false;
        out.amplitude[i] = static_cast<float>(measured_amplitude);
        if (!valid) continue;
        out.valid[i] = 1;
        out.depth_m[i] = static_cast<float>(depth);
        out.range_m[i] = static_cast<float>(r);
      }
    }
  };
  ParallelFor(
      static_cast<size_t>(blocks),
      [&](size_t b0, size_t b1) {
        for (size_t b = b0; b < b1; ++b) process_block(static_cast<int>(b));
      },
      threads, 1);
  return Status::Ok();
}

DepthFrame IdealDepthFrame(const GeometryFrame& g) {
  DepthFrame out;
  out.Resize(g.width, g.height);
  for (size_t i = 0; i < out.pixel_count(); ++i) {
    if (g.hit_kind[i] == 0) continue;
    out.valid[i] = 1;
    out.depth_m[i] = g.depth_m[i];
    out.range_m[i] = g.range_m[i];
    out.amplitude[i] = 1.f;
    out.hit_kind[i] = g.hit_kind[i];
    out.body_part[i] = g.body_part[i];
  }
  return out;
}

}  // namespace posecast
