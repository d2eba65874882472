// A tiny viewpoint model for the tests of ABI 1.4: a 1-NN VISH pose model of every third frame of
// a 12-frame walk seen by four SR4000s around the person (the other frames have real errors),
// and a viewpoint model over 8 azimuths at 3 m and 1 m height, trained in-process (as
// tests/viewpoint/viewpoint_loop_test.cpp does).
#pragma once

#include <string>

#include "posecast/core/status.h"
#include "posecast/estimators/pose_model.h"
#include "posecast/experiments/extraction.h"
#include "posecast/scenarios/scenario.h"
#include "posecast/scenarios/simulation.h"
#include "posecast/viewpoint/view_model.h"
#include "posecast/viewpoint/viewpoint_loop.h"

namespace posecast::testing {

// the walk: its first sequence is seen by sensor `s`, 3 m along -y, following the person
inline constexpr const char* kTinyViewYaml = R"(schema_version: 1
name: tiny-viewpoint
seed: 9
frames: 12
bodies:
  - {name: male, file: bodies/quaternius-human-male.glb}
clips:
  - {file: mocap/cmu-3dsmax/131_01.bvh, action: walk}
sensors:
  - {name: s, preset: sr4000, follow: true, pose: {position: [0.0, -3.0, 1.0], look_at: [0.0, 0.0, 0.95]}}
  - {name: e, preset: sr4000, follow: true, pose: {position: [3.0, 0.0, 1.0], look_at: [0.0, 0.0, 0.95]}}
  - {name: n, preset: sr4000, follow: true, pose: {position: [0.0, 3.0, 1.0], look_at: [0.0, 0.0, 0.95]}}
  - {name: w, preset: sr4000, follow: true, pose: {position: [-3.0, 0.0, 1.0], look_at: [0.0, 0.0, 0.95]}}
noise:
  enabled: true
)";

// trains the pose model and the viewpoint model on `yaml` and writes the viewpoint model (which
// embeds the pose model) to `path`
inline StatusOr<ViewModel> TrainTinyViewModel(const std::string& yaml, const std::string& path) {
  POSECAST_ASSIGN_OR_RETURN(Scenario scenario, ParseScenario(yaml, "tiny_view_model.yaml"));
  POSECAST_ASSIGN_OR_RETURN(std::unique_ptr<Simulation> sim, Simulation::Create(scenario));
  POSECAST_ASSIGN_OR_RETURN(ModelSpec spec, ModelSpec::Parse("VISH:knn", 1));
  ExtractionOptions eo;
  eo.threads = 2;
  eo.selection.every = 3;
  POSECAST_ASSIGN_OR_RETURN(std::vector<TrainingSet> sets,
                            ExtractScenarioFeatures(*sim, {spec.feature}, eo));
  POSECAST_ASSIGN_OR_RETURN(PoseModel model, TrainPoseModel(sets[0], spec, spec.feature));
  POSECAST_ASSIGN_OR_RETURN(std::unique_ptr<ViewpointScorer> scorer,
                            ViewpointScorer::Create(*sim, model, 2));
  ViewTrainOptions o;
  o.grid.azimuths = 8;
  o.grid.distances_m = {3.0};
  o.grid.heights_m = {1.0};
  o.every = 4;
  o.horizon_s = 0.2;
  o.threads = 2;
  POSECAST_ASSIGN_OR_RETURN(ViewModel view, TrainViewModel(*scorer, model, o));
  POSECAST_RETURN_IF_ERROR(SaveViewModel(path, view));
  return view;
}

}  // namespace posecast::testing
