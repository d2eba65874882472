// Private to the scenarios module: the state of a Simulation, shared by simulation.cpp (bodies,
// sensors, rendering) and simulation_occlusion.cpp (controlled occlusion and its ground truth).
#pragma once

#include <map>
#include <memory>
#include <vector>

#include "occlusion_control.h"
#include "posecast/bodies/retarget.h"
#include "posecast/bodies/skinning.h"
#include "posecast/renderer/tof_noise.h"
#include "posecast/scenarios/simulation.h"

namespace posecast {

/// Pose a at t = 0, b at t = 1: slerped rotations, linear translations.
SkeletonPose InterpolatePose(const SkeletonPose& a, const SkeletonPose& b, double t);

struct Simulation::Impl {
  Scenario scenario;
  SimulationOptions options;
  uint64_t seed = 0;
  std::vector<Body> bodies;
  std::vector<std::unique_ptr<LinearBlendSkinner>> skinners;
  std::vector<SensorPreset> presets;   // per sensor
  std::vector<ToFSensorModel> models;  // per sensor
  std::vector<int> subframes;          // per sensor
  bool noise = true;
  std::map<std::pair<int, int>, RetargetedClip> clips;  // (body, clip) at the sequence rate
  std::vector<SequenceSpec> sequences;
  std::vector<const RetargetedClip*> sequence_clip;
  std::vector<std::vector<TriangleMesh>> occluders;  // per sequence
  std::unique_ptr<DepthRenderer> renderer;           // body and occluders
  std::unique_ptr<DepthRenderer> body_only;          // body alone, for the occluded fraction
  int loaded_sequence = -1;                          // whose occluders the renderer holds
  // buffers of the frame loop, reused
  std::vector<TriangleMesh> instant_bodies;  // the body at each exposure instant
  TriangleMesh centre_body;                  // at the exposure's middle, for an even count
  ExposureRequest request;
  ExposureFrame exposure;
  std::vector<GeometryFrame> samples;
  // controlled occlusion (occlusion.h)
  std::unique_ptr<OcclusionPlacer> placer;
  int person_body = -1;                       // the second person's body, -1 = none
  RetargetedClip person_clip;                 // its motion
  GeometryFrame amodal;                       // the body alone at the truth instant
  TriangleMesh amodal_body;                   // and its mesh
  TriangleMesh person_mesh;                   // the second person, in its own frame
  std::vector<TriangleMesh> frame_occluders;  // the sequence's plus the frame's placed one
  bool moving_occluders = false;              // some scenario occluder has a motion

  Status Load();
  Status LoadOcclusion();
  // frame_occluders: the sequence's occluders, the moving ones where they are at time t
  void MoveOccluders(int sequence, double t);
  // the second person at time t of sequence `sequence` into person_mesh
  void PosePerson(int sequence, double t);
  // draws the frame's target and places its occluder into frame_occluders; sets the frame's
  // target and kind
  Status PlaceOcclusion(int sequence, int noise_index, double truth_s, const Camera& camera,
                        SimulatedFrame* out);
  // the mask, amodal parts, part and joint occlusion and the occluded fraction of `out`
  // (amodal: the body alone at the truth instant; nullptr = the ideal frame is the body alone)
  void OcclusionTruth(const GeometryFrame* amodal, SimulatedFrame* out) const;
  // turns the mask's visible pixels that hide another surface of `body` (the body at the truth
  // instant, `alone` its render without occluders) behind them into kMaskSelfOccluding
  void MarkSelfOccluding(const TriangleMesh& body, const GeometryFrame& alone, SimulatedFrame* out);
  std::unique_ptr<RayCaster> self_caster;
  // the sensor pose of a sequence at time t: the trajectory, moved with the person when the
  // sensor follows (the ground point under the hip-joint midpoint)
  CameraPose SensorPose(int sequence, double t) const;
  Status MakeOccluders(int sequence);
  Status UseSequence(int sequence);
  void PoseAt(int sequence, double t, SkeletonPose* pose, JointPositions15* joints) const;
  Status RenderGeometry(int sequence, double t, const CameraPose& pose, int subsamples,
                        std::vector<GeometryFrame>* out);
  // the ToF exposure starting at time t into out->depth and out->ideal; sets the truth instant
  // and camera
  Status RenderExposure(int sequence, double t, const CameraPose* pose, int noise_index,
                        SimulatedFrame* out);
  void SkinInto(int sequence, double t, TriangleMesh* body, int threads) const;
};

}  // namespace posecast
