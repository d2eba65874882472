// The plug-in's instance and what its entry points share: the catch-everything guard, the
// status codes, the struct-size checks and the copies between CameraPose and posecast_pose.
// Private to the plug-in (plugin.cpp, viewpoint_entry.cpp).
#pragma once

#include <cstddef>
#include <deque>
#include <exception>
#include <memory>
#include <new>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "posecast/core/camera.h"
#include "posecast/core/status.h"
#include "posecast/estimators/feature.h"
#include "posecast/estimators/model_file.h"
#include "posecast/estimators/pose.h"
#include "posecast/plugin/posecast_plugin.h"
#include "posecast/scenarios/simulation.h"
#include "posecast/viewpoint/view_model.h"

struct posecast_instance {
  std::unique_ptr<posecast::Simulation> simulation;
  int sequence = 0;
  int frame = 0;  // the noise stream of the next render
  double time_s = 0;
  bool on_frame = true;                      // set_frame(): render exactly frame `frame`
  std::optional<posecast::CameraPose> pose;  // set_sensor_pose(); empty = the trajectory
  std::string error;
  std::string sequence_name, action, sensor_preset;  // storage for get_info()'s strings
  // ABI 1.1: the loaded model and the extractor it was trained with (both or neither)
  std::unique_ptr<posecast::PoseModel> model;
  std::unique_ptr<posecast::FeatureExtractor> extractor;
  std::string model_path;
  std::vector<std::string> model_actions;  // ABI 1.3: the AMM's actions, else empty
  Eigen::VectorXd action_votes;            // ABI 1.3: g_a of the last estimate(); empty = none
  int threads = 0;                         // config key 'threads': the render's and the extractor's
  // the camera pose of the last render(), while the time and pose it was rendered at hold
  std::optional<posecast::CameraPose> rendered_pose;
  posecast::SimulatedFrame rendered;  // the last render(), its buffers reused by the next
  // ABI 1.4: the viewpoint model (its pose model is `model`) and suggest_viewpoint()'s
  // (time, estimate) history for the constant-velocity predictor, oldest first
  std::unique_ptr<posecast::ViewModel> view_model;
  std::string view_model_path;
  std::deque<std::pair<double, posecast::Pose15>> history;
};

namespace posecast::plugin {

posecast_status ToCode(StatusCode code);

// a failure with the ABI's own codes (BUFFER_TOO_SMALL has no StatusCode)
struct Failure {
  posecast_status code = POSECAST_OK;
  std::string message;
  static Failure Of(const Status& s) { return {ToCode(s.code()), s.message()}; }
  static Failure Invalid(std::string m) { return {POSECAST_ERROR_INVALID_ARGUMENT, std::move(m)}; }
};

// records `f` as the instance's last error ("" for success) and returns its code
posecast_status Record(posecast_instance* instance, const char* function, const Failure& f);

// runs `body` (returning Failure) on an instance; records the message; nothing escapes
template <typename Body>
posecast_status Guard(posecast_instance* instance, const char* function, Body&& body) {
  if (instance == nullptr) return POSECAST_ERROR_INVALID_ARGUMENT;
  Failure f;
  try {
    f = body();
  } catch (const std::bad_alloc&) {
    f = {POSECAST_ERROR_INTERNAL,
         "out of memory: an allocation failed (lower the sensor size or the threads)"};
  } catch (const std::exception& e) {
    f = {POSECAST_ERROR_INTERNAL, std::string("unexpected exception: ") + e.what()};
  } catch (...) {
    f = {POSECAST_ERROR_INTERNAL, "unexpected exception"};
  }
  return Record(instance, function, f);
}

// the least struct_size of each host-filled struct, and the ABI that set it: a host's struct must
// hold at least these fields; fields appended by later minors are read or written only when they
// lie inside it
template <typename T>
struct MinimumSize {
  static constexpr size_t kBytes = sizeof(T);
  static constexpr const char* kAbi = "1.0";
};
template <>
struct MinimumSize<posecast_instance_info> {
  static constexpr size_t kBytes = offsetof(posecast_instance_info, body_index);
  static constexpr const char* kAbi = "1.0";
};
// ABI 1.5 appended the occlusion ground truth: a 1.0 host's frame ends at occluded_fraction
template <>
struct MinimumSize<posecast_frame> {
  static constexpr size_t kBytes = offsetof(posecast_frame, occlusion_mask);
  static constexpr const char* kAbi = "1.0";
};
template <>
struct MinimumSize<posecast_viewpoint_constraints> {
  static constexpr size_t kBytes = sizeof(posecast_viewpoint_constraints);
  static constexpr const char* kAbi = "1.4";
};

template <typename T>
bool SizeOk(const T* p) {
  return p->struct_size >= MinimumSize<T>::kBytes;
}
template <typename T>
std::string SizeMessage(const char* type, const T* p) {
  return std::string("'") + type + "' struct_size is " + std::to_string(p->struct_size) +
         ", expected at least " + std::to_string(MinimumSize<T>::kBytes) + " (ABI " +
         MinimumSize<T>::kAbi + ")";
}

// the pose in the ABI's layout (struct_size = sizeof(posecast_pose))
void ToAbiPose(const CameraPose& pose, posecast_pose* out);
// the ABI pose as a CameraPose (check it with CheckRotation first)
CameraPose FromAbiPose(const posecast_pose& pose);
// why `p` is not a finite rotation and centre; empty when it is
std::optional<std::string> CheckRotation(const posecast_pose& p);

// forgets the instance's model, viewpoint model and everything derived from them
void ClearModels(posecast_instance* instance);
// makes `model` the instance's model with the extractor it was trained with; `path` names the
// file in messages. On failure the instance keeps no model.
Failure InstallModel(posecast_instance* instance, PoseModel model, const std::string& path);

// ABI 1.4 (viewpoint_entry.cpp)
posecast_status LoadViewModelEntry(posecast_instance* instance, const char* path);
posecast_status SuggestViewpoint(posecast_instance* instance, const double* estimate_world_m,
                                 const posecast_viewpoint_constraints* constraints,
                                 posecast_pose* pose_out);

}  // namespace posecast::plugin
