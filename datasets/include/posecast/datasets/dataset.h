// Reading what `posecast generate` writes (dataset_writer.h): one Dataset type for every
// consumer (scoring, training, experiments, hosts).
//
// A dataset is a sequence folder (joints.csv, camera.json, meta.json, depth/, labels/) or a
// folder of such sequence folders, taken in name order. joints.csv is required (header row
// frame,time_s,joint,world_x,world_y,world_z,camera_x,camera_y,camera_z,u,v,visible, columns
// found by name; at least frame, joint and world_x..z; the columns occlusion and
// part_occluded, written since the occlusion ground truth, are read when present); a joint
// whose world (or camera) coordinates are empty or not finite has no ground truth there.
// meta.json gives the action label and the per-frame occluded_fraction and occlusion_target
// when present. camera.json and the images are read when a frame asks for them. Datasets
// written before a field existed read as unknown: kJointOcclusionUnknown, NaN.
#pragma once

#include <array>
#include <memory>
#include <string>
#include <vector>

#include "posecast/bodies/body.h"
#include "posecast/core/camera.h"
#include "posecast/core/depth_image.h"
#include "posecast/core/joints.h"
#include "posecast/core/status.h"
#include "posecast/datasets/occlusion_summary.h"

namespace posecast {

/// The ground truth and files of one generated sequence, frames ascending.
struct DatasetSequence {
  std::string name;         ///< the sequence folder's name, e.g. "male_131_01_front"
  std::string folder;       ///< the sequence folder
  std::string joints_csv;   ///< its joints.csv
  std::string action;       ///< meta.json's "action", "" when the file or the key is absent
  std::vector<int> frames;  ///< frame numbers in joints.csv, ascending
  std::vector<JointPositions15> world;   ///< world metres, NaN = no ground truth
  std::vector<JointPositions15> camera;  ///< camera frame (x right, y down, z forward), m
  std::vector<std::array<bool, kJointCount>> world_valid, camera_valid;
  /// Per frame and joint: joints.csv's occlusion as a JointOcclusion value (posecast/
  /// scenarios/simulation.h), kJointOcclusionUnknown where the column or the cell is empty.
  std::vector<std::array<uint8_t, kJointCount>> joint_occlusion;
  /// Per frame and joint: joints.csv's part_occluded, the hidden share of the joint's body
  /// part, NaN where unknown.
  std::vector<std::array<float, kJointCount>> joint_part_occluded;
  /// Per frame: meta.json's occluded_fraction (NaN when meta.json or the frame's entry is
  /// absent) and occlusion_target (NaN without a target, or when unknown).
  std::vector<double> occluded_fraction, occlusion_target;

  /// "<folder>/depth/NNNNNN.png" and "<folder>/labels/NNNNNN.png".
  std::string DepthPath(int frame) const;
  std::string LabelsPath(int frame) const;
};

/// A generated dataset: its sequences' ground truth, and their frames on demand. Reading
/// frames is safe from several threads at once.
class Dataset {
 public:
  /// Opens `dir` (a sequence folder, or a folder of them). NotFound when it holds no
  /// joints.csv; errors name the file, the line and the column.
  static StatusOr<Dataset> Open(const std::string& dir);
  Dataset(Dataset&&) noexcept;
  Dataset& operator=(Dataset&&) noexcept;
  ~Dataset();

  const std::string& root() const;
  const std::vector<DatasetSequence>& sequences() const;
  /// Frames in all sequences.
  size_t frame_count() const;

  /// The camera (intrinsics and the frame's pose) of frame `frame` of sequence `sequence`,
  /// from its camera.json, which is parsed once and whole: every entry of 'frames' must hold
  /// an integer 'frame', a 3 x 3 rotation 'R' and a 'centre', or every frame of the sequence
  /// fails with the message naming the bad entry.
  StatusOr<Camera> FrameCamera(int sequence, int frame) const;
  /// The depth image of a frame: its 16-bit depth PNG in metres (0 = no reading) with its
  /// camera; with its body-part labels when `labels` is true (labels/ must then exist).
  StatusOr<DepthImage> ReadFrame(int sequence, int frame, bool labels = false) const;

 private:
  struct Impl;
  explicit Dataset(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

/// A camera.json of a generated sequence (dataset_writer.h): the intrinsics and the pose of
/// frame `frame`. Errors name the file and the key.
StatusOr<Camera> LoadSequenceCamera(const std::string& camera_json, int frame);
/// A 16-bit depth PNG (millimetres, 0 = none) with its camera, as a DepthImage in metres.
StatusOr<DepthImage> LoadDepthImage(const std::string& depth_png, const Camera& camera);

}  // namespace posecast
