// The time-of-flight sensor model: ideal geometry (GeometryFrame) in, a sensor's DepthFrame out.
//
// Per pixel, for each of its returns s (its sub-pixel and motion-blur samples: one where the
// renderer's adaptive sampling found no edge and no motion, DepthRenderer::RenderExposure):
//   A_s = (rho_kind / rho_ref) * cos(incidence) * (r_ref / r_s)^2 * cos^(4 + n)(theta_s)
// where theta_s is the ray's angle to the optical axis (the lens's cos^4 vignetting and the
// illumination's cos^n fall-off). The returns are summed as
// phasors, Z = (1/N) sum_s A_s exp(i 4 pi f r_s / c) over the pixel's N returns (misses add
// nothing), so the measured amplitude is A = |Z| and the range is the phase of Z: a pixel
// straddling a depth edge reads a range between the two surfaces (a mixed or "flying" pixel), not a
// blur. Then, in order, each switchable in ToFNoiseParameters:
//   wiggling      r += a sin(2 pi r / (R_amb / 4) + phase) + a8 sin(2 pi r / (R_amb / 8) + phase8)
//                 (odd harmonics of the modulation aliased by 4-tap sampling)
//   intensity     r += b ln(A_ref / A)  (dark surfaces read farther)
//   fixed pattern r += o_i, the pixel's offset, drawn once per camera (fixed_pattern_seed)
//   saturation    (shot model) invalid when the offset B exceeds the full well
//   axial noise   r += N(0, sigma), by the preset's axial model:
//                   inverse_amplitude  sigma = sigma_ref * (A_ref / A), A_ref = 1
//                   shot               sigma = R_amb / sqrt(8) * sqrt(B) / (2 A_e)  (Lange)
//                 with A_e = g * A * t the amplitude in electrons, B = g * D * t / c + b * t
//                 the offset (D the mean of the returns' amplitudes, c the demodulation
//                 contrast, b the ambient electrons per second, t the integration time), and
//                 the gain g (electrons per second per unit of relative amplitude) set so that
//                 the reference target at the anchor reads the anchor's sigma
//   dropout       invalid when A + N(0, amplitude_sigma) < dropout_amplitude
//   outliers      with probability p, r = U(min_range, max_range)
//   wrapping      r = r mod R_amb
//   range limits  invalid when r is outside [min_range_m, max_range_m]
//   quantisation  z = round(z / depth_step_m) * depth_step_m
// and z = r * dir_z / |dir| for the pixel-centre ray (Eq. 2.9's camera, dir_z = 1).
//
// Randomness: pixel rows are processed in blocks of kToFRowBlock rows, block b drawing from
// Rng::Stream(seed, frame_index, b), so a frame does not depend on the thread count.
#pragma once

#include <cstdint>
#include <vector>

#include "posecast/core/status.h"
#include "posecast/renderer/depth_frame.h"
#include "posecast/renderer/renderer.h"
#include "posecast/renderer/sensor_preset.h"

namespace posecast {

/// Rows per random-number stream of the ToF model.
inline constexpr int kToFRowBlock = 8;

/// Turns ideal per-pixel geometry into sensor readings for one SensorPreset.
class ToFSensorModel {
 public:
  /// Checks the preset (ValidateSensorPreset) and keeps a copy.
  static StatusOr<ToFSensorModel> Create(const SensorPreset& preset);

  const SensorPreset& preset() const { return preset_; }

  /// The ideal relative amplitude of one return: `kind` selects the reflectivity, `range_m`
  /// the radial distance, `incidence_cos` the cosine between ray and normal, and
  /// `axis_cos` = dir_z / |dir| the cosine of the ray's angle to the optical axis. 0 for
  /// HitKind::kNothing.
  double ReturnAmplitude(HitKind kind, double range_m, double incidence_cos, double axis_cos) const;
  /// Axial 1-sigma range noise in metres of a pixel of relative amplitude `amplitude` whose
  /// returns' mean amplitude (the offset's active part) is `offset`, at the preset's
  /// integration time: sigma_ref / A, or the shot-noise law (see above).
  double AxialSigma(double amplitude, double offset) const;
  /// AxialSigma() of a single return (offset = amplitude).
  double AxialSigma(double amplitude) const { return AxialSigma(amplitude, amplitude); }
  /// Shot model: the offset in electrons (active light and background) of a pixel whose
  /// returns' mean relative amplitude is `offset`; 0 for the inverse-amplitude model.
  double OffsetElectrons(double offset) const;
  /// Shot model: electrons of amplitude per second of integration for relative amplitude 1
  /// (derived from the anchor); 0 for the inverse-amplitude model.
  double GainElectronsPerSecond() const { return gain_; }
  /// The systematic wiggling error in metres at a range.
  double WigglingError(double range_m) const;
  /// The intensity-related range error in metres of a pixel of relative amplitude `amplitude`
  /// (0 when the effect is off).
  double IntensityBias(double amplitude) const;
  /// The fixed-pattern range offset of pixel i (row-major), metres; 0 when the effect is off.
  double FixedPatternOffset(size_t i) const {
    return fixed_pattern_.empty() ? 0.0 : fixed_pattern_[i];
  }
  /// |Unproject(x, y)| of a pixel of the preset: the pixel-centre ray's range per metre of depth.
  double RayLength(int x, int y) const {
    return ray_length_[static_cast<size_t>(y) * preset_.intrinsics.width + x];
  }

  /// One exposure without motion blur. `subsamples` are the S*S frames of
  /// DepthRenderer::RenderSubsamples (or a single Render() frame), rendered with the preset's
  /// intrinsics. The same (seed, frame_index) give the same bytes.
  StatusOr<DepthFrame> Apply(const std::vector<GeometryFrame>& subsamples, uint64_t seed,
                             uint64_t frame_index, int threads = 0) const;

  /// Apply() into a caller-owned frame whose buffers are reused (no allocation per frame).
  Status ApplyInto(const std::vector<GeometryFrame>& subsamples, uint64_t seed,
                   uint64_t frame_index, DepthFrame* out, int threads = 0) const;

  /// One exposure with motion blur: subframes[k] holds the S*S subsample frames of the scene at
  /// time SubframeTimes(K)[k] inside the integration time; all their phasors are averaged.
  StatusOr<DepthFrame> ApplySubframes(const std::vector<std::vector<GeometryFrame>>& subframes,
                                      uint64_t seed, uint64_t frame_index, int threads = 0) const;

  /// One exposure as DepthRenderer::RenderExposure packs it (rendered with the preset's
  /// intrinsics): each pixel sums its own returns, one or many. Reuses `out`'s buffers.
  Status ApplyExposure(const ExposureFrame& exposure, uint64_t seed, uint64_t frame_index,
                       DepthFrame* out, int threads = 0) const;

  /// The K instants, in seconds after the frame's start, at which a caller renders sub-frames:
  /// the centres of K equal slices of preset().IntegrationTime().
  std::vector<double> SubframeTimes(int count) const;

 private:
  explicit ToFSensorModel(const SensorPreset& preset);
  /// K of sigma = K sqrt(B) / A: R_amb / sqrt(8) / 2 (Lange's four-sample demodulation).
  double ShotNoiseConstant() const;
  Status ApplyFrames(const std::vector<const std::vector<GeometryFrame>*>& subframes, uint64_t seed,
                     uint64_t frame_index, int threads, DepthFrame* out) const;
  SensorPreset preset_;
  double gain_ = 0;  ///< shot model: electrons per second per unit of relative amplitude
  std::vector<float> fixed_pattern_;  ///< per-pixel offsets, metres (empty when off)
  /// |Unproject(x, y)| of each pixel (row-major): range over depth of the pixel-centre ray.
  std::vector<double> ray_length_;
};

/// The ideal DepthFrame of one GeometryFrame: depth, range and labels copied, every hit valid,
/// amplitude 1 where hit. Used when noise is off altogether.
DepthFrame IdealDepthFrame(const GeometryFrame& geometry);

}  // namespace posecast
