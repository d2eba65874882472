// A flat wall faced by a sensor, rendered and read through the ToF model frame after frame: the
// per-pixel noise as a calibration measures it (e.g. Chiabrando et al. 2009 on a real SR4000).
// Used by `posecast sensor` and by the preset's calibration tests.
#pragma once

#include <cstdint>

#include "posecast/core/status.h"
#include "posecast/renderer/sensor_preset.h"

namespace posecast {

/// What the frames of one wall showed. Standard deviations are the RMS over a 5 x 5 pixel block
/// of each pixel's standard deviation of range over the frames, after dropping readings more
/// than 5 cm from the pixel's median (the model's sparse uniform outliers).
struct WallNoise {
  double distance_m = 0;
  double centre_sd_m = 0;  ///< the block at the image centre
  double border_sd_m = 0;  ///< the blocks at the middles of the left and right edges
  double kurtosis = 0;     ///< of the centre block's standardised residuals (3 when Gaussian)
  double within_sd[3] = {0, 0, 0};  ///< share of those residuals within 1, 2 and 3 sd
  int outliers = 0;                 ///< readings dropped in the three blocks
  double centre_valid = 0;          ///< share of the centre block's readings that are valid
  double model_centre_sd_m = 0;     ///< the model's closed-form sigma at the centre pixel
};

/// Renders a wall of reflectivity `reflectivity` (facing the camera, filling the image) at
/// `distance_m` with `preset` (every effect it switches on), reads `frames` frames (seeds
/// `seed`, frames 0 .. frames - 1) and measures them. Blocks with fewer than 3 valid readings
/// per pixel (a saturated or out-of-range wall) report sd 0.
StatusOr<WallNoise> MeasureWallNoise(const SensorPreset& preset, double distance_m,
                                     double reflectivity, int frames, uint64_t seed);

}  // namespace posecast
