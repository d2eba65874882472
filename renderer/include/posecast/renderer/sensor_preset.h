// Depth-sensor presets: intrinsics, frame rate, range limits, modulation and noise parameters
// of a real time-of-flight (or structured-light) camera, loaded from data/presets/<name>.yaml.
//
// A preset file is a YAML map. Top-level keys describe the camera; the `noise:` map holds the
// ToFNoiseParameters. Every key can be overridden afterwards with "key=value" strings, using the
// same dotted names ("fov_x_deg=50", "noise.sigma_ref_m=0.006", "noise.wiggling=false").
// SensorPresetKeys() lists every key with its unit, range and meaning.
#pragma once

#include <string>
#include <vector>

#include "posecast/core/camera.h"
#include "posecast/core/status.h"

namespace posecast {

/// Speed of light in vacuum, m/s.
inline constexpr double kSpeedOfLight = 299792458.0;

/// Parameters of the time-of-flight noise model (posecast/renderer/tof_noise.h). Each effect has
/// a switch; amplitudes are relative, 1.0 being the return of the reference target
/// (reflectivity `reference_reflectivity`, at `reference_range_m`, normal incidence, central
/// pixel), for which the axial noise is `sigma_ref_m`.
struct ToFNoiseParameters {
  // amplitude model: A = (rho / rho_ref) * cos(incidence) * (r_ref / r)^2 * cos^4(off-axis)
  double reference_range_m = 2.0;        ///< where sigma_ref_m is specified, metres
  double reference_reflectivity = 0.99;  ///< reflectivity of the data sheet's target
  double reflectivity_body = 0.5;        ///< skin and clothing near 850 nm (assumed)
  double reflectivity_occluder = 0.7;    ///< furniture, walls (assumed)
  bool vignetting = true;                ///< the cos^4 fall-off away from the optical axis

  /// Extra fall-off of the active illumination away from the optical axis: A *= cos^n(off-axis)
  /// (an LED array's beam profile), on top of the lens's cos^4 vignetting. 0 = uniform.
  int illumination_falloff_power = 0;

  /// How the axial noise follows the amplitude.
  enum class AxialModel {
    /// sigma = sigma_ref * (A_ref / A), A_ref = 1: the data sheet's figure scaled by amplitude.
    kInverseAmplitude,
    /// Photon shot noise of the signal and the background (Lange's model): with A and B the
    /// accumulated amplitude and offset in electrons, sigma = R_amb / sqrt(8) * sqrt(B) / (2 A),
    /// B = A_dc / demodulation_contrast + ambient * t, both growing with the integration time t.
    /// The electrons per unit of relative amplitude follow from one measured anchor
    /// (anchor_sigma_m of the reference target at anchor_range_m, normal incidence, image
    /// centre, anchor_integration_time_s).
    kShot,
  };
  bool axial = true;
  AxialModel axial_model = AxialModel::kInverseAmplitude;
  double sigma_ref_m = 0.004;  ///< inverse_amplitude: 1-sigma range noise of the reference target
  double anchor_sigma_m = 0.004;              ///< shot: the measured 1-sigma range noise, metres
  double anchor_range_m = 1.3;                ///< shot: the anchor's distance, metres
  double anchor_integration_time_s = 0.0085;  ///< shot: the anchor's integration time
  double demodulation_contrast = 0.4;         ///< shot: amplitude over the active light's offset
  double ambient_electrons_per_s = 0.0;       ///< shot: background light and dark current per pixel
  /// shot: a pixel whose offset (active light and background) exceeds this many electrons is
  /// saturated and invalid; 0 = never
  double full_well_electrons = 0.0;
  bool saturation = true;  ///< shot: invalidate saturated pixels

  /// Sums the sub-pixel returns as phasors (mixed / flying pixels); off takes the centre-most
  /// sub-pixel sample alone.
  bool mixed_pixels = true;

  // dropout: a pixel is invalid when its (noisy) amplitude is below the threshold
  bool dropout = true;
  double dropout_amplitude = 0.03;  ///< relative amplitude threshold
  double amplitude_sigma = 0.01;    ///< 1-sigma noise of the measured amplitude, relative

  bool phase_wrapping = true;  ///< report range modulo the unambiguous range
  bool range_limits = true;    ///< invalidate readings outside [min_range_m, max_range_m]
  bool quantisation = true;    ///< round depth z to depth_step_m

  // systematic "wiggling": e = a * sin(2 pi r / (R_amb / 4) + phase)
  //                          + a8 * sin(2 pi r / (R_amb / 8) + phase8)
  // (the modulation's odd harmonics 3 and 5, then 7 and 9, aliased by four-tap sampling)
  bool wiggling = true;
  double wiggling_amplitude_m = 0.003;
  double wiggling_phase_rad = 0.0;
  double wiggling8_amplitude_m = 0.0;  ///< of the R_amb / 8 term
  double wiggling8_phase_rad = 0.0;

  /// Intensity-related distance error: r += b * ln(A_ref / A), A_ref = 1 (the reference target
  /// at the reference range): a dark or far surface (A < 1) reads farther, a bright near one
  /// nearer.
  bool intensity_bias = false;
  double intensity_bias_m = 0.0;  ///< b, metres per e-fold of amplitude

  /// Multipath: one extra bounce of the sensor's light between the surfaces in view (each block
  /// of multipath_block_px x multipath_block_px pixels an emitter, wider blocks when there would
  /// be more than 400; renderer/src/multipath.h). The walls of a concave corner read farther.
  /// Its time grows with the pixels: 2.4 x an SR4000 frame's (posecast_bench_render).
  bool multipath = false;
  int multipath_block_px = 8;

  /// Fixed-pattern noise: a per-pixel range offset N(0, fixed_pattern_m), the same in every
  /// frame and every run of the sensor: it is drawn from fixed_pattern_seed (one physical
  /// camera), not from the run's seed.
  bool fixed_pattern = false;
  double fixed_pattern_m = 0.0;
  int fixed_pattern_seed = 0;

  // sparse outliers: a valid pixel is replaced by a uniform range in [min, max] with this
  // probability (the isolated pixels removed by the seed's Sec. 2.2.1 outlier removal)
  bool outliers = true;
  double outlier_probability = 2e-4;

  /// Sub-pixel samples per axis the model wants from the renderer for mixed pixels.
  int subsamples = 3;
  /// Traces the sub-pixel (and motion-blur) samples only at pixels whose centre rays show a
  /// depth edge, another surface, or motion (DepthRenderer::RenderExposure); elsewhere the
  /// centre ray alone. Off: every pixel gets every sample.
  bool adaptive = true;
  /// The depth step between neighbouring centre rays (or between a pixel's first and last
  /// instants) that marks an edge for adaptive sampling, metres.
  double edge_threshold_m = 0.05;
};

/// A depth camera: what LoadSensorPreset returns.
struct SensorPreset {
  std::string name;             ///< e.g. "sr4000"
  CameraIntrinsics intrinsics;  ///< pixels, Eq. (2.8)
  double frame_rate_hz = 30.0;  ///< frames per second
  /// Exposure per frame (the shot-noise model's signal and the motion-blur span); 0 = 1 / frame
  /// rate, capped at integration_time_max_s.
  double integration_time_s = 0.0;
  double integration_time_min_s = 0.0;    ///< the shortest the sensor allows; 0 = no limit
  double integration_time_max_s = 0.0;    ///< the longest the sensor allows; 0 = no limit
  double min_range_m = 0.0;               ///< closest valid radial range, metres
  double max_range_m = 10.0;              ///< farthest valid radial range, metres
  double modulation_frequency_hz = 30e6;  ///< of the phasor model (mixed pixels, wiggling)
  /// Range at which the phase wraps; 0 = c / (2 f) of modulation_frequency_hz.
  double unambiguous_range_m = 0.0;
  double depth_step_m = 0.001;  ///< quantisation step of reported depth z, metres
  ToFNoiseParameters noise;

  /// The wrap distance in metres: unambiguous_range_m or c / (2 f).
  double UnambiguousRange() const;
  /// The exposure per frame in seconds: integration_time_s, or 1 / frame rate capped at
  /// integration_time_max_s.
  double IntegrationTime() const;
};

/// The kind of value a preset key takes.
enum class SensorKeyType {
  kBool,     ///< true or false
  kInteger,  ///< a whole number in [min, max]
  kNumber,   ///< a finite real number in [min, max]
  kChoice,   ///< one of SensorPresetKey::choices
};

/// One settable key of a preset: dotted name, value type, unit, valid range and meaning.
struct SensorPresetKey {
  std::string key;  ///< e.g. "noise.sigma_ref_m"
  SensorKeyType type = SensorKeyType::kNumber;
  std::string unit;         ///< of an integer or number, e.g. "m", "degrees"; empty if none
  double min = 0, max = 0;  ///< valid range of an integer or number
  bool min_open = false;    ///< min itself is not valid: (min, max] instead of [min, max]
  bool max_open = false;    ///< max itself is not valid: [min, max) instead of [min, max]
  std::vector<std::string> choices;  ///< the valid texts of a kChoice key
  std::string description;           ///< one sentence

  /// What a valid value is, as error messages say it: "true or false", "an integer in
  /// [1, 16384] pixels", "a number in (0, 179] degrees", "one of a, b or c".
  std::string Expected() const;
};

/// Every key a preset file or an override may set, in the order a file is applied.
std::vector<SensorPresetKey> SensorPresetKeys();

/// Loads a preset by name ("sr4000" -> DataPath("presets/sr4000.yaml")) or by a path to a YAML
/// file (anything containing '/' or ending in ".yaml"). Errors name the file, line and column.
StatusOr<SensorPreset> LoadSensorPreset(const std::string& name_or_path);

/// Parses preset YAML text; `source` names it in error messages ("sr4000.yaml:12:3: ...").
StatusOr<SensorPreset> ParseSensorPreset(const std::string& yaml_text, const std::string& source);

/// Sets one key (a SensorPresetKeys() name) from its text value; unknown keys and values out of
/// range are errors naming the key and the expected range, and a change that leaves the preset
/// inconsistent (ValidateSensorPreset) is refused, leaving `preset` unchanged. Setting
/// fov_x_deg / fov_y_deg recomputes fx / fy from the current width / height; setting width /
/// height scales fx and cx / fy and cy with the image (the field of view and the principal
/// point's place in the image stay), so set the size before any intrinsic. Every route that
/// changes a loaded preset (a scenario's overrides and noise map, the plug-in's sensor.* keys)
/// sets its keys through this function.
Status ApplySensorOverride(const std::string& key, const std::string& value, SensorPreset* preset);

/// Applies "key=value" strings in order.
Status ApplySensorOverrides(const std::vector<std::string>& key_equals_value, SensorPreset* preset);

/// Checks cross-field consistency (min < max range, valid intrinsics); the message names keys.
Status ValidateSensorPreset(const SensorPreset& preset);

}  // namespace posecast
