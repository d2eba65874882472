// The shape feature of the dissertation's Eq. (2.7)-(2.10): a depth window around the
// projected centroid of one element of W.
#pragma once

#include <Eigen/Core>

#include "posecast/core/camera.h"
#include "posecast/core/status.h"

namespace posecast {

/// Length of a shape feature: (2w + 1)^2, e.g. 289 for w = 8.
inline int ShapeFeatureLength(int w) { return (2 * w + 1) * (2 * w + 1); }

/// The shape feature f_s(X) of Eq. (2.10) of the points X (3 x N, world frame, metres).
///
/// Every point is projected through the sensor's K, R, C (Eq. 2.9) into its own image I and
/// rounded to the nearest pixel (pixel centres at integer (u, v)). I(u, v) is the Euclidean
/// distance in metres from the point to the sensor centre C (not camera z); where several
/// points land on a pixel the nearest wins; pixels without a point are 0. The window is
/// (2w + 1)^2 pixels centred on (u*, v*) = the rounded projection of the centroid c of Eq.
/// (2.7); window pixels outside the sensor's image are 0. Order as written in Eq. (2.10): u
/// (column) is the slow index, v (row) the fast one,
///   f[(du + w) * (2w + 1) + (dv + w)] = I(u* + du, v* + dv),   du, dv in [-w, w].
/// An empty X, or a centroid behind the camera, gives all zeros (Sec. 4.4.1).
///
/// `relative` (posecast's variant, not the dissertation's): an occupied pixel holds
/// 1 + (|c - C| - I(u, v)) instead of I(u, v), i.e. 1 m plus how far the point lies in front of
/// the centroid's range (at least 0.001, so that no occupied pixel reads as empty), so the
/// window describes the body's relief whatever its distance to
/// the sensor, and an empty pixel (0) differs from an occupied one by about 1 m instead of the
/// whole range. Fails when w < 0 or the intrinsics are invalid.
StatusOr<Eigen::VectorXf> ComputeShapeFeature(const Eigen::Ref<const Eigen::Matrix3Xf>& points,
                                              const Camera& camera, int w, bool relative = false);

}  // namespace posecast
