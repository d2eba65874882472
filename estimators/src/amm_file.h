// Private: the action-mixture model's part of a model file (model_file.h, model kind 3):
//
//   u32 N actions, N x str names; f64 z, u_f, u_a; u32 top_actions
//   M x D f32 key-pose features, M x 15 x 3 f64 poses, M x u32 actions (M, D: the common header's)
//   N x N f64 chain generator (its classes and stationary weights are recomputed on load)
//   u32 trees, then per tree u32 nodes and per node: i32 dim, f32 threshold, i32 left, i32 right,
//       u32 label, f64 weight, f64 errors, u8 pruned
//   u8 kinematic (0 or 1); with 1: u32 non-evidential parts, each u8 BodyPart, then the 14 parts'
//       factors: i32 parent, 4 x 4 f64 a (zeros for the torso), 4 f64 b, 4 x 4 f64 covariance
#pragma once

#include <memory>
#include <string>

#include "posecast/core/byte_io.h"
#include "posecast/core/status.h"
#include "posecast/estimators/amm.h"
#include "posecast/estimators/kinematic.h"

namespace posecast {

void PutAmm(ByteWriter& w, const ActionMixtureModel& amm, const KinematicModel* kinematic);

struct ParsedAmm {
  std::shared_ptr<const ActionMixtureModel> amm;
  std::shared_ptr<const KinematicModel> kinematic;  ///< null when the file has none
};

/// Reads what PutAmm wrote for M key poses of D values; every count and index is checked.
StatusOr<ParsedAmm> GetAmm(ByteReader& r, uint64_t m, uint64_t d, const std::string& name);

}  // namespace posecast
