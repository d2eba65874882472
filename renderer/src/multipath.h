// Private to renderer/: one extra bounce of the sensor's own light between the surfaces the
// camera sees (screen-space multipath). Each block of B x B pixels of the centre frame is a
// Lambertian emitter lit by the sensor: it sends on Phi = sum of rho_i * Omega_i * cos^n(theta_i)
// / pi over its pixels (Omega the pixel's solid angle; the 1 / r^2 of the illumination and the
// r^2 of the pixel's footprint cancel). A pixel p then receives, relative to the sensor's
// intensity, E' = sum over blocks q of Phi_q cos(theta_q) cos(theta_p) / d^2 (the cosines between
// the normals and the line p - q, both facing; d >= 5 cm), and returns it like its direct light:
// an extra phasor of amplitude ReturnAmplitude with cos(incidence) / r^2 replaced by E' (times
// r_ref^2; the lens's vignetting kept, the illumination's fall-off not), at range
// (r_q + d + r_p) / 2, the path's length halved. Occlusion between p and q and
// surfaces outside the view are left out.
#pragma once

#include <vector>

#include "posecast/core/camera.h"
#include "posecast/renderer/renderer.h"
#include "posecast/renderer/sensor_preset.h"

namespace posecast {

/// Pixel i's one-bounce return: relative amplitude (0 = none) and range, metres.
struct MultipathReturn {
  float amplitude = 0;
  float range_m = 0;
};

/// The one-bounce return of every pixel of `centre` (rendered with `intrinsics`), blocks of
/// `block_px` pixels as emitters (wider when that would make more than 400 of them), the
/// reflectivities and fall-offs of `noise`. Uses `threads`.
void ComputeMultipath(const GeometryFrame& centre, const CameraIntrinsics& intrinsics,
                      const ToFNoiseParameters& noise, int block_px, int threads,
                      std::vector<MultipathReturn>* out);

}  // namespace posecast
