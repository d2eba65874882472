// The figures of `posecast viewpoint evaluate` (viewpoint_eval.cpp): error against azimuth per
// action (polar), each policy's sensor path around the person (top view), and the error over
// time per policy.
#pragma once

#include <string>
#include <vector>

#include "posecast/core/status.h"
#include "posecast/viewpoint/viewpoint_loop.h"

namespace posecast {

/// What the figures draw.
struct ViewpointFigureData {
  std::vector<double> azimuth_deg;                 ///< the grid's azimuths
  std::vector<std::string> actions;                ///< one polar curve each
  std::vector<std::vector<double>> azimuth_error;  ///< [action][azimuth], metres (NaN = none)
  std::vector<std::string> sequences;              ///< one path and one time plot each
  std::vector<ViewpointPolicy> policies;
  std::vector<std::vector<std::vector<LoopFrame>>> frames;  ///< [sequence][policy] loops
};

/// Writes viewpoint_azimuth.png and, per sequence, viewpoint_paths_SEQUENCE.png and
/// viewpoint_error_time_SEQUENCE.png into out_dir; appends the paths to *files.
Status WriteViewpointFigures(const ViewpointFigureData& data, const std::string& out_dir,
                             std::vector<std::string>* files);

}  // namespace posecast
