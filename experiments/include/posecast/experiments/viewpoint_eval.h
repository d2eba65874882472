// `posecast viewpoint evaluate`: every policy of the moving-sensor loop (viewpoint_loop.h) on
// the same frames of a scenario's sequences (held-out clips, never trained on), the truth
// tables the oracle and the error-against-azimuth figure need, the tables per policy and
// action, results.json and the figures.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "posecast/core/status.h"
#include "posecast/scenarios/simulation.h"
#include "posecast/viewpoint/view_model.h"
#include "posecast/viewpoint/viewpoint_loop.h"

namespace posecast {

/// What `posecast viewpoint evaluate` runs.
struct ViewpointEvalOptions {
  std::string out_dir;
  LoopOptions loop;
  std::vector<ViewpointPolicy> policies = {
      ViewpointPolicy::kFixedFront,   ViewpointPolicy::kFixedRandom,
      ViewpointPolicy::kOrbit,        ViewpointPolicy::kRandomWalk,
      ViewpointPolicy::kDiscreteBest, ViewpointPolicy::kContinuousBest,
      ViewpointPolicy::kOracle};
  int truth_every = 5;  ///< frames between the truth tables (oracle decisions, polar figure)
  int threads = 0;
  int min_body_pixels = 200;
  std::function<void(const std::string&)> log;
};

/// One policy over one group of frames (an action, or every frame: action "all").
struct ViewpointRow {
  std::string policy, action;
  int frames = 0, failures = 0;
  double zeta1_m = 0, std_m = 0;  ///< mean and standard deviation of the frames' zeta_1
  double zeta2_at_0_2 = 0;        ///< share of joints within 0.2 m
  double distance_m = 0;          ///< mean path length per sequence
  double mean_reduction_pct = 0, std_reduction_pct = 0;  ///< against fixed-front, same frames
  double oracle_gap_m = 0;  ///< zeta1 minus the oracle's (0 without an oracle run)
};

struct ViewpointEvalResult {
  std::vector<ViewpointRow> rows;  ///< per policy: each action, then "all"
  std::vector<std::string> files;
  std::string table;             ///< the text tables
  double loop_frames_per_s = 0;  ///< the loop's rate over every non-oracle policy's frames
};

/// Runs the policies on every sequence of the simulation and writes results.json and the
/// figures into out_dir.
StatusOr<ViewpointEvalResult> EvaluateViewpoints(Simulation& simulation, const ViewModel& model,
                                                 const ViewpointEvalOptions& options);

}  // namespace posecast
