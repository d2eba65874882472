#include "posecast/renderer/tof_noise.h"

#include <algorithm>
#include <cmath>
#include <complex>
#include <string>

#include "multipath.h"
#include "posecast/core/parallel.h"
#include "posecast/core/rng.h"

namespace posecast {
namespace {

constexpr double kPi = 3.14159265358979323846;

using SubframeList = std::vector<const std::vector<GeometryFrame>*>;

// the subsamples per axis S of the sub-frames: each must hold S*S frames of the preset's size
StatusOr<int> SubsamplesPerAxis(const SubframeList& subframes, const CameraIntrinsics& k) {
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
        return InvalidArgumentError("ToF model: geometry of " + std::to_string(g.width) + "x" +
                                    std::to_string(g.height) + " does not match the preset's " +
                                    std::to_string(k.width) + "x" + std::to_string(k.height) +
                                    " pixels");
    }
  }
  return s;
}

// the returns each pixel sums, packed as an exposure: every subsample of every sub-frame, or with
// mixed pixels off only the centre-most subsample of each sub-frame
void PackSubframes(const SubframeList& subframes, int s, bool mixed_pixels, bool with_centre,
                   ExposureFrame* out) {
  std::vector<const GeometryFrame*> frames;
  for (const std::vector<GeometryFrame>* sub_ptr : subframes) {
    const std::vector<GeometryFrame>& sub = *sub_ptr;
    if (mixed_pixels) {
      for (const GeometryFrame& g : sub) frames.push_back(&g);
    } else {
      frames.push_back(&sub[(s / 2) * s + s / 2]);
    }
  }
  const GeometryFrame& g0 = *frames[0];
  out->centre.width = g0.width;
  out->centre.height = g0.height;
  // the centre ray of the middle sub-frame, for what needs the whole frame's geometry
  if (with_centre) out->centre = (*subframes[subframes.size() / 2])[(s / 2) * s + s / 2];
  const size_t pixels = g0.pixel_count(), n = frames.size();
  out->first.resize(pixels + 1);
  out->samples.resize(pixels * n);
  for (size_t i = 0; i <= pixels; ++i) out->first[i] = static_cast<uint32_t>(i * n);
  for (size_t i = 0; i < pixels; ++i)
    for (size_t j = 0; j < n; ++j) out->samples[i * n + j] = SampleOf(*frames[j], i);
  out->supersampled_pixels = n > 1 ? pixels : 0;
}

// one pixel on its way through the model's stages
struct PixelReading {
  double range_m = 0;             // radial range, metres
  double amplitude = 0;           // |Z| of the phasor sum, relative
  double offset = 0;              // the mean of the returns' amplitudes (B's active part)
  double measured_amplitude = 0;  // the amplitude as the sensor reads it (dropout's noise)
  bool valid = true;
};

// the per-pixel stages of one exposure, in the order of tof_noise.h; each stage that draws
// random numbers draws them from the pixel's row-block stream in that order
class PixelStages {
 public:
  PixelStages(const ToFSensorModel& model, const ExposureFrame& exposure,
              const std::vector<MultipathReturn>* multipath)
      : model_(model),
        multipath_(multipath),
        preset_(model.preset()),
        p_(preset_.noise),
        exposure_(exposure),
        wave_(4 * kPi * preset_.modulation_frequency_hz / kSpeedOfLight),
        r_amb_(preset_.UnambiguousRange()) {}

  // pixel (x, y): every stage, written into `out`; `amp` is scratch of the pixel's sample count
  void Process(int x, int y, Rng* rng, std::vector<double>* amp, DepthFrame* out) const {
    const size_t i = static_cast<size_t>(y) * preset_.intrinsics.width + x;
    const PixelSample* s = exposure_.samples.data() + exposure_.first[i];
    const size_t n = exposure_.first[i + 1] - exposure_.first[i];
    PixelReading px;
    if (!SumPhasors(s, n, amp, &px)) return;
    TakeLabels(s, n, px.range_m, i, out);
    AddMultipath(i, &px);
    AddWiggling(&px);
    AddSystematicErrors(i, &px);
    ApplySaturation(&px);
    AddAxialNoise(rng, &px);
    ApplyDropout(rng, &px);
    ApplyOutliers(rng, &px);
    WrapPhase(&px);
    ApplyRangeLimits(&px);
    const double depth = DepthOf(x, y, &px);
    out->amplitude[i] = static_cast<float>(px.measured_amplitude);
    if (!px.valid) return;
    out->valid[i] = 1;
    out->depth_m[i] = static_cast<float>(depth);
    out->range_m[i] = static_cast<float>(px.range_m);
  }

 private:
  // the phasor sum Z of the pixel's n returns: amplitude |Z| and range from the phase of Z;
  // false when nothing returned. The amplitude-weighted mean range as the phase reference keeps
  // the sum unwrapped. A pixel of one return reads it exactly (Z = A).
  bool SumPhasors(const PixelSample* s, size_t n, std::vector<double>* amp_ptr,
                  PixelReading* px) const {
    if (n == 1) {
      const HitKind kind = static_cast<HitKind>(s->hit_kind);
      if (kind == HitKind::kNothing) return false;
      const double r = s->range_m;
      px->amplitude = model_.ReturnAmplitude(kind, r, s->incidence_cos, s->depth_m / r);
      if (!(px->amplitude > 0)) return false;
      px->range_m = r;
      px->offset = px->amplitude;
      px->measured_amplitude = px->amplitude;
      return true;
    }
    std::vector<double>& amp = *amp_ptr;
    if (amp.size() < n) amp.resize(n);
    double a_sum = 0, ar_sum = 0;
    for (size_t j = 0; j < n; ++j) {
      const HitKind kind = static_cast<HitKind>(s[j].hit_kind);
      amp[j] = 0;
      if (kind == HitKind::kNothing) continue;
      const double r = s[j].range_m;
      amp[j] = model_.ReturnAmplitude(kind, r, s[j].incidence_cos, s[j].depth_m / r);
      a_sum += amp[j];
      ar_sum += amp[j] * r;
    }
    if (!(a_sum > 0)) return false;
    const double r_ref = ar_sum / a_sum;
    std::complex<double> z(0, 0);
    for (size_t j = 0; j < n; ++j) {
      if (amp[j] == 0) continue;
      z += amp[j] * std::polar(1.0, wave_ * (s[j].range_m - r_ref));
    }
    z *= 1.0 / n;
    px->amplitude = std::abs(z);
    if (!(px->amplitude > 0)) return false;
    px->range_m = r_ref + std::arg(z) / wave_;
    px->offset = a_sum / static_cast<double>(n);
    px->measured_amplitude = px->amplitude;
    return true;
  }

  // labels from the return closest to the range the pixel reads
  void TakeLabels(const PixelSample* s, size_t n, double range_m, size_t i, DepthFrame* out) const {
    const PixelSample* best = nullptr;
    double best_d = 0;
    for (size_t j = 0; j < n; ++j) {
      if (s[j].hit_kind == 0) continue;
      const double d = std::abs(s[j].range_m - range_m);
      if (!best || d < best_d) best = &s[j], best_d = d;
    }
    out->hit_kind[i] = best->hit_kind;
    out->body_part[i] = best->body_part;
  }

  void AddWiggling(PixelReading* px) const {
    if (p_.wiggling) px->range_m += model_.WigglingError(px->range_m);
  }

  // the one-bounce return joins the pixel's phasor sum: a longer path, so a range too far
  void AddMultipath(size_t i, PixelReading* px) const {
    if (!multipath_) return;
    const MultipathReturn& m = (*multipath_)[i];
    if (!(m.amplitude > 0)) return;
    const std::complex<double> z =
        px->amplitude +
        static_cast<double>(m.amplitude) * std::polar(1.0, wave_ * (m.range_m - px->range_m));
    px->range_m += std::arg(z) / wave_;
    px->amplitude = std::abs(z);
    px->offset += m.amplitude;
    px->measured_amplitude = px->amplitude;
  }

  void AddSystematicErrors(size_t i, PixelReading* px) const {
    if (p_.intensity_bias) px->range_m += model_.IntensityBias(px->amplitude);
    if (p_.fixed_pattern) px->range_m += model_.FixedPatternOffset(i);
  }

  // a saturated pixel reads nothing useful: the SR4000 flags it and reports no distance
  void ApplySaturation(PixelReading* px) const {
    if (p_.saturation && p_.full_well_electrons > 0 &&
        model_.OffsetElectrons(px->offset) > p_.full_well_electrons)
      px->valid = false;
  }

  void AddAxialNoise(Rng* rng, PixelReading* px) const {
    if (p_.axial) px->range_m += rng->Normal(0.0, model_.AxialSigma(px->amplitude, px->offset));
  }

  void ApplyDropout(Rng* rng, PixelReading* px) const {
    if (!p_.dropout) return;
    px->measured_amplitude = std::max(0.0, px->amplitude + rng->Normal(0.0, p_.amplitude_sigma));
    if (px->measured_amplitude < p_.dropout_amplitude) px->valid = false;
  }

  void ApplyOutliers(Rng* rng, PixelReading* px) const {
    if (px->valid && p_.outliers && rng->Uniform() < p_.outlier_probability)
      px->range_m = rng->Uniform(preset_.min_range_m, preset_.max_range_m);
  }

  void WrapPhase(PixelReading* px) const {
    if (!p_.phase_wrapping) return;
    if (px->range_m >= 0 && px->range_m < r_amb_) return;  // what fmod would return
    px->range_m = std::fmod(px->range_m, r_amb_);
    if (px->range_m < 0) px->range_m += r_amb_;
  }

  void ApplyRangeLimits(PixelReading* px) const {
    if (p_.range_limits && (px->range_m < preset_.min_range_m || px->range_m > preset_.max_range_m))
      px->valid = false;
  }

  // depth z of the pixel-centre ray at the reading's range, quantised (and the range with it);
  // a pixel without a positive depth is invalid
  double DepthOf(int x, int y, PixelReading* px) const {
    const double dir_norm = model_.RayLength(x, y);
    double depth = px->range_m / dir_norm;
    if (p_.quantisation && preset_.depth_step_m > 0) {
      depth = std::round(depth / preset_.depth_step_m) * preset_.depth_step_m;
      px->range_m = depth * dir_norm;
    }
    if (!(depth > 0)) px->valid = false;
    return depth;
  }

  const ToFSensorModel& model_;
  const std::vector<MultipathReturn>* multipath_;  // nullptr when the effect is off
  const SensorPreset& preset_;
  const ToFNoiseParameters& p_;
  const ExposureFrame& exposure_;
  const double wave_;   // phase per metre of range, rad / m
  const double r_amb_;  // unambiguous range, m
};

}  // namespace

ToFSensorModel::ToFSensorModel(const SensorPreset& preset) : preset_(preset) {
  const ToFNoiseParameters& p = preset_.noise;
  if (p.axial_model == ToFNoiseParameters::AxialModel::kShot) {
    // the electrons x of the reference target's amplitude at the anchor, from
    // sigma = K sqrt(x / c + beta) / x: sigma^2 x^2 - (K^2 / c) x - K^2 beta = 0
    const double k = ShotNoiseConstant(), sigma = p.anchor_sigma_m, c = p.demodulation_contrast;
    const double beta = p.ambient_electrons_per_s * p.anchor_integration_time_s;
    const double k2 = k * k;
    const double x = (k2 / c + std::sqrt(k2 * k2 / (c * c) + 4 * sigma * sigma * k2 * beta)) /
                     (2 * sigma * sigma);
    const double q = p.reference_range_m / p.anchor_range_m;
    gain_ = x / (q * q * p.anchor_integration_time_s);
  }
  const CameraIntrinsics& k = preset_.intrinsics;
  if (p.fixed_pattern && p.fixed_pattern_m > 0) {
    // one camera's pattern: its own stream, whatever the run's seed
    Rng rng = Rng::Stream(static_cast<uint64_t>(p.fixed_pattern_seed), 0x46504e /* "FPN" */);
    fixed_pattern_.resize(static_cast<size_t>(k.width) * k.height);
    for (float& o : fixed_pattern_) o = static_cast<float>(rng.Normal(0.0, p.fixed_pattern_m));
  }
  ray_length_.resize(static_cast<size_t>(k.width) * k.height);
  for (int y = 0; y < k.height; ++y)
    for (int x = 0; x < k.width; ++x)
      ray_length_[static_cast<size_t>(y) * k.width + x] = k.Unproject(x, y).norm();
}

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
  const double c = std::clamp(axis_cos, 0.0, 1.0);
  if (p.vignetting) a *= (c * c) * (c * c);
  for (int i = 0; i < p.illumination_falloff_power; ++i) a *= c;
  return a;
}

double ToFSensorModel::ShotNoiseConstant() const {
  return preset_.UnambiguousRange() / std::sqrt(8.0) / 2.0;
}

double ToFSensorModel::OffsetElectrons(double offset) const {
  const ToFNoiseParameters& p = preset_.noise;
  if (p.axial_model != ToFNoiseParameters::AxialModel::kShot) return 0.0;
  const double t = preset_.IntegrationTime();
  return gain_ * std::max(offset, 0.0) * t / p.demodulation_contrast +
         p.ambient_electrons_per_s * t;
}

double ToFSensorModel::AxialSigma(double amplitude, double offset) const {
  const ToFNoiseParameters& p = preset_.noise;
  if (p.axial_model != ToFNoiseParameters::AxialModel::kShot)
    return p.sigma_ref_m / std::max(amplitude, 1e-9);
  const double a = gain_ * std::max(amplitude, 1e-12) * preset_.IntegrationTime();
  return ShotNoiseConstant() * std::sqrt(OffsetElectrons(offset)) / a;
}

double ToFSensorModel::WigglingError(double range_m) const {
  const ToFNoiseParameters& p = preset_.noise;
  const double period = preset_.UnambiguousRange() / 4.0;
  double e = p.wiggling_amplitude_m * std::sin(2 * kPi * range_m / period + p.wiggling_phase_rad);
  if (p.wiggling8_amplitude_m > 0)
    e += p.wiggling8_amplitude_m *
         std::sin(2 * kPi * range_m / (period / 2) + p.wiggling8_phase_rad);
  return e;
}

double ToFSensorModel::IntensityBias(double amplitude) const {
  const ToFNoiseParameters& p = preset_.noise;
  if (!p.intensity_bias || !(amplitude > 0)) return 0.0;
  return p.intensity_bias_m * std::log(1.0 / amplitude);
}

std::vector<double> ToFSensorModel::SubframeTimes(int count) const {
  std::vector<double> t;
  const double T = preset_.IntegrationTime();
  for (int k = 0; k < count; ++k) t.push_back((k + 0.5) / count * T);
  return t;
}

StatusOr<DepthFrame> ToFSensorModel::Apply(const std::vector<GeometryFrame>& subsamples,
                                           uint64_t seed, uint64_t frame_index, int threads) const {
  DepthFrame out;
  POSECAST_RETURN_IF_ERROR(ApplyFrames({&subsamples}, seed, frame_index, threads, &out));
  return out;
}

Status ToFSensorModel::ApplyInto(const std::vector<GeometryFrame>& subsamples, uint64_t seed,
                                 uint64_t frame_index, DepthFrame* out, int threads) const {
  POSECAST_CHECK(out != nullptr);
  return ApplyFrames({&subsamples}, seed, frame_index, threads, out);
}

StatusOr<DepthFrame> ToFSensorModel::ApplySubframes(
    const std::vector<std::vector<GeometryFrame>>& subframes, uint64_t seed, uint64_t frame_index,
    int threads) const {
  std::vector<const std::vector<GeometryFrame>*> pointers;
  for (const auto& sub : subframes) pointers.push_back(&sub);
  DepthFrame out;
  POSECAST_RETURN_IF_ERROR(ApplyFrames(pointers, seed, frame_index, threads, &out));
  return out;
}

Status ToFSensorModel::ApplyFrames(const std::vector<const std::vector<GeometryFrame>*>& subframes,
                                   uint64_t seed, uint64_t frame_index, int threads,
                                   DepthFrame* out) const {
  POSECAST_ASSIGN_OR_RETURN(const int s, SubsamplesPerAxis(subframes, preset_.intrinsics));
  ExposureFrame exposure;
  PackSubframes(subframes, s, preset_.noise.mixed_pixels, preset_.noise.multipath, &exposure);
  return ApplyExposure(exposure, seed, frame_index, out, threads);
}

Status ToFSensorModel::ApplyExposure(const ExposureFrame& exposure, uint64_t seed,
                                     uint64_t frame_index, DepthFrame* out, int threads) const {
  POSECAST_CHECK(out != nullptr);
  const CameraIntrinsics& k = preset_.intrinsics;
  const size_t pixels = static_cast<size_t>(k.width) * k.height;
  if (exposure.centre.width != k.width || exposure.centre.height != k.height ||
      exposure.first.size() != pixels + 1 || exposure.first[pixels] > exposure.samples.size())
    return InvalidArgumentError(
        "ToF model: an exposure of " + std::to_string(exposure.centre.width) + "x" +
        std::to_string(exposure.centre.height) + " pixels does not match the preset's " +
        std::to_string(k.width) + "x" + std::to_string(k.height) + " pixels");
  // the multipath returns of the frame, in a buffer the calling thread keeps
  thread_local std::vector<MultipathReturn> multipath;
  const GeometryFrame& c = exposure.centre;
  if (preset_.noise.multipath && (c.depth_m.size() != pixels || c.hit_kind.size() != pixels ||
                                  c.normal_camera.size() != 3 * pixels))
    return InvalidArgumentError(
        "ToF model: multipath needs the exposure's centre frame with its depth, hits and normals");
  if (preset_.noise.multipath)
    ComputeMultipath(exposure.centre, k, preset_.noise, preset_.noise.multipath_block_px, threads,
                     &multipath);
  const PixelStages stages(*this, exposure, preset_.noise.multipath ? &multipath : nullptr);
  out->Resize(k.width, k.height);
  // one random stream per block of rows: the frame does not depend on the thread count
  auto process_block = [&](int block) {
    Rng rng = Rng::Stream(seed, frame_index, static_cast<uint64_t>(block));
    std::vector<double> amp;
    const int y1 = std::min(k.height, (block + 1) * kToFRowBlock);
    for (int y = block * kToFRowBlock; y < y1; ++y)
      for (int x = 0; x < k.width; ++x) stages.Process(x, y, &rng, &amp, out);
  };
  const int blocks = (k.height + kToFRowBlock - 1) / kToFRowBlock;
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
