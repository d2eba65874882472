// Controlled occlusion for training sets: a scenario's `occlusion` block asks for a fraction of
// the body's pixels to be hidden (a value, or drawn per frame or per sequence), optionally on
// chosen body parts, by chosen kinds of occluder. For each frame the Simulation draws the
// target, shapes an occluder of one of the kinds, stands it on the line of sight between the
// sensor and the parts, and moves it along one control axis (its height, its lateral offset or
// a doorway's opening) until the measured fraction lies within the tolerance of the target.
//
// The measurement is the one meta.json reports: the share of the body's pixel-centre rays
// (rendered without occluders, at the frame's truth instant) whose first hit is an occluder.
// Placement is a pure function of the scenario, the seed, the sequence and the frame.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "posecast/core/joints.h"
#include "posecast/core/rng.h"
#include "posecast/core/status.h"
#include "posecast/scenarios/scenario.h"

namespace posecast {

/// The part groups an occlusion block's `parts` may name besides the Fig. 3.10 parts
/// (kBodyPartNames): legs, left_leg, right_leg, lower_body (= legs), arms, left_arm,
/// right_arm, upper_body (torso, head, shoulders, arms), head, torso.
const std::vector<std::pair<std::string, std::vector<BodyPart>>>& OcclusionPartGroups();

/// The BodyPart values a list of part and group names covers: sorted, unique. An unknown name
/// is an error listing the names there are.
StatusOr<std::vector<uint8_t>> ExpandOcclusionParts(const std::vector<std::string>& names);

/// Draws a target from its distribution (kFixed returns its value without drawing); normal
/// draws are truncated to [low, high] by redrawing (at most 64 times, then clamped).
double DrawOcclusionTarget(const OcclusionTarget& target, Rng& rng);

/// The largest target a scenario may ask for.
inline constexpr double kMaxOcclusionTarget = 0.95;

}  // namespace posecast
