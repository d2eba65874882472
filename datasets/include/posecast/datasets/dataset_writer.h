// Writing one sequence (one body, one clip, one sensor) of a dataset to a folder:
//
//   depth/NNNNNN.png    16-bit gray, camera-frame depth z in millimetres, 0 = no measurement
//   labels/NNNNNN.png   8-bit gray, BodyPart values (posecast/core/joints.h), 0 = no body
//   occlusion/NNNNNN.png  with SequenceWriterOptions::occlusion_png: 8-bit gray, the occlusion
//                       mask as SimulatedFrame::occlusion_mask holds it (0 no body on the ray,
//                       1 body seen, 2 body seen hiding more of itself, 3 + k hidden by occluder k)
//   amodal_labels/NNNNNN.png  with occlusion_png: 8-bit gray, the body part each pixel would see
//                       without occluders (SimulatedFrame::amodal_part), 0 = none
//   cloud/NNNNNN.pcd    optional: PCD v0.7 binary, FIELDS x y z (float32, camera frame, metres),
//                       one point per valid depth pixel, VIEWPOINT the camera (identity)
//   joints.csv          frame,time_s,joint,world_x..z,camera_x..z,u,v,visible,occlusion,
//                       part_occluded: one row per frame and joint (ITOP joint order);
//                       occlusion is JointOcclusionName() (visible = 1 exactly when it is
//                       "visible"), part_occluded the hidden share of the joint's body part
//                       (4 decimals); both empty for frames recorded without them
//   camera.json         intrinsics and per-frame extrinsics: R (world to camera, row-major) and
//                       the centre C in world metres (Eq. 2.9)
//   meta.json           scenario name and text hash, seed, posecast version, noise settings as
//                       written, the scenario's occlusion block (null without one), and per
//                       frame (lists indexed by frame): time_s, occluded_fraction,
//                       occlusion_target (null without a target), occluder_kind ("" = none) and
//                       part_occluded ({part name: hidden share} for the parts with pixels)
//   progress.json       the resume record, rewritten atomically after every frame: the frames
//                       done, and the journal's length and CRC-32 (journal_crc32), so that a
//                       journal changed since it was written is refused on resume
//   frames.jsonl        one JSON line per finished frame, from which Finish() builds the
//                       joints, camera and meta files (kept, so a finished sequence can grow)
//
// NNNNNN is the zero-based frame index, six digits. Every file is written atomically
// (posecast/core/atomic_file.h). Frames are written in order, so "the frames done" is
// the count recorded in progress.json: reopening a folder whose progress.json carries the same
// scenario hash resumes after the last complete frame.
//
// What is fsynced, and when (SequenceWriterOptions::fsync, on by default): nothing per frame.
// Finish() syncs the file system holding the folder once (syncfs: the frame files, previews,
// folders and frames.jsonl written so far), then writes joints.csv, camera.json and meta.json
// each fsynced before its rename, then the "finished" progress.json the same way, and fsyncs
// the sequence folder after each rename. So once
// Finish() returns, the finished sequence survives a power loss; a crash of the process (not
// of the machine) never needs a sync, because the kernel keeps what was written. After a power
// loss in the middle of a sequence, its unsynced last frames may be lost or, on file systems
// that reorder data and renames, be empty files that progress.json still counts: such a
// sequence is to be regenerated with --force.
#pragma once

#include <array>
#include <cstdint>
#include <limits>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "posecast/core/camera.h"
#include "posecast/core/depth_image.h"
#include "posecast/core/joints.h"
#include "posecast/core/status.h"
#include "posecast/datasets/occlusion_summary.h"
#include "posecast/datasets/png_encoder.h"
#include "posecast/scenarios/scenario.h"

namespace posecast {

/// Everything written about one frame: its depth image (depth, labels, camera: the intrinsics
/// are constant in a sequence, the pose is this frame's) and its ground truth.
struct FrameRecord : DepthImage {
  std::array<Eigen::Vector3d, kJointCount> joints_world;  ///< ITOP order, world metres
  /// Per joint, why it is or is not seen: JointOcclusion values (posecast/scenarios/
  /// simulation.h). The one definition of visibility: a joint is visible (joints.csv's
  /// `visible`, the ITOP pair's visible_joints) exactly when its value is kVisible (0).
  std::array<uint8_t, kJointCount> joint_occlusion{};
  /// Per joint: the hidden share of its body part (JointBodyPart), [0, 1].
  std::array<float, kJointCount> joint_part_occluded{};
  double occluded_fraction = 0;  ///< fraction of the body's pixels hidden by occluders, [0, 1]
  /// The fraction the scenario's occlusion block aimed at, [0, 1]; NaN without one.
  double occlusion_target = std::numeric_limits<double>::quiet_NaN();
  std::string occluder_kind;  ///< the kind placed for the target (OccluderKindName), "" = none
  /// Per pixel: the occlusion mask (SimulatedFrame::occlusion_mask) and the amodal body parts;
  /// empty = not available (then occlusion_png cannot be written).
  std::vector<uint8_t> occlusion_mask, amodal_labels;
  /// Per body part (BodyPart value, [0] unused): its pixels without occluders and their
  /// hidden share, [0, 1].
  std::array<int32_t, kBodyPartCount> part_pixels{};
  std::array<float, kBodyPartCount> part_occluded{};
  double time_s = 0;  ///< time of the frame in the sequence, seconds

  /// True when joint j's occlusion is kVisible.
  bool JointVisible(int j) const { return joint_occlusion[j] == 0; }
  /// The frame's occlusion fields as a dataset records them (part_occluded NaN for the parts
  /// without pixels).
  FrameOcclusion Occlusion() const;

  /// DepthImage::Validate(), then the joints, the occlusion fields and the time are finite and
  /// in range and the mask and amodal labels empty or one per pixel; the message names the
  /// field.
  Status Validate() const;
  /// The occlusion fields' part of Validate().
  Status ValidateOcclusion() const;
};

/// What identifies a sequence; recorded in meta.json and progress.json.
struct SequenceInfo {
  std::string scenario_name;
  std::string scenario_hash;  ///< ScenarioTextHash of the scenario text
  uint64_t seed = 0;
  std::string sequence_name;  ///< e.g. "male_131_01_front"
  std::string sensor_preset;  ///< e.g. "sr4000"
  std::string action;         ///< the clip's action label
  /// Noise settings as written in the scenario (effect or effect.parameter -> text), plus
  /// "enabled".
  std::map<std::string, std::string> noise;
  /// The scenario's occlusion block, recorded in meta.json; none = null.
  std::optional<ScenarioOcclusion> occlusion;
};

/// Which files a SequenceWriter produces.
struct SequenceWriterOptions {
  bool depth_png = true;
  bool labels_png = true;
  bool cloud_pcd = false;
  bool joints_csv = true;
  bool camera_json = true;
  bool meta_json = true;
  /// occlusion/ and amodal_labels/ PNGs (every frame must then carry its mask and labels).
  bool occlusion_png = false;
  /// Start over when the folder holds a sequence of another scenario hash (the command line's
  /// --force); its frame files and records are removed first.
  bool force = false;
  /// zlib level and filters of the depth and label PNGs.
  PngEncodeOptions png;
  /// Sync the sequence's files in Finish() (see the top of this file).
  bool fsync = true;
  /// The index of the folder's first frame: 0 for a whole sequence; a shard's part of a
  /// sequence (posecast/datasets/shards.h) starts where its range does. progress.json records
  /// it when it is not 0, and a folder is resumed only by a writer with the same first frame.
  int first_frame = 0;
};

/// Writes the frames of one sequence folder, resumably.
class SequenceWriter {
 public:
  /// Opens (creating as needed) `folder`. When folder/progress.json exists with the same
  /// scenario hash, the writer resumes: frames_done() frames are kept and the next WriteFrame()
  /// writes frame frames_done(). A different hash is an InvalidArgument error naming both
  /// hashes unless options.force.
  static StatusOr<std::unique_ptr<SequenceWriter>> Open(const std::string& folder,
                                                        const SequenceInfo& info,
                                                        const SequenceWriterOptions& options = {});
  ~SequenceWriter();
  SequenceWriter(const SequenceWriter&) = delete;
  SequenceWriter& operator=(const SequenceWriter&) = delete;

  /// Frames complete on disk; the next WriteFrame() writes frame first_frame + frames_done().
  int frames_done() const;
  /// True when Open() found earlier frames of the same scenario.
  bool resumed() const;
  const std::string& folder() const;

  /// Writes frame first_frame + frames_done(): its images, then its record, then progress.json.
  /// The intrinsics must equal the first frame's.
  Status WriteFrame(const FrameRecord& frame);

  /// Writes joints.csv, camera.json and meta.json for every frame done, and marks the sequence
  /// finished in progress.json. May be called again after more frames.
  Status Finish();

  /// The occlusion records of the frames done, resumed ones included (from the journal;
  /// frames recorded by an older posecast have only the occluded fraction), in frame order.
  std::vector<FrameOcclusion> FrameOcclusions() const;

  /// Builds the sequence folder `folder` (which must not exist) from `parts`: finished folders
  /// of the same sequence and scenario hash whose frame ranges follow each other from frame 0,
  /// as the shards of a run write them. Frame files and previews are hard-linked where the file
  /// system allows, else copied; frames.jsonl is the parts' journals end to end; joints.csv,
  /// camera.json, meta.json and progress.json are written from the records as Finish() writes
  /// them, so the folder is byte for byte the one a single writer would have written. Writes
  /// the files `options` asks for (each must be in every part); options.first_frame must be 0.
  /// Errors name the part and the file.
  static Status Assemble(const std::vector<std::string>& parts, const std::string& folder,
                         const SequenceWriterOptions& options);

 private:
  struct Impl;
  explicit SequenceWriter(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

/// Writes `frame`'s valid depth pixels as a PCD v0.7 binary cloud of camera-frame points
/// (x = (u - cx) z / fx ..., float32 metres), unorganised (HEIGHT 1).
Status WriteDepthPcd(const std::string& path, const FrameRecord& frame);
/// The same, with the points gathered in `xyz` (resized; kept by the caller so the buffer is
/// reused from frame to frame).
Status WriteDepthPcd(const std::string& path, const FrameRecord& frame, std::vector<float>* xyz);

}  // namespace posecast
