// Writing frames as an ITOP-compatible pair of HDF5 files (Haque et al., "Towards Viewpoint
// Invariant 3D Human Pose Estimation", ECCV 2016), so ITOP tools read posecast data unchanged:
//
//   <name>_depth_map.h5
//     data                    N x H x W  float32   camera-frame depth z, metres, 0 = none
//     id                      N          string    "XX_YYYYY" (8 bytes): XX the person, YYYYY
//                                                  the person's frame in the file, from 0
//   <name>_labels.h5
//     id                      N          string    as above
//     is_valid                N          uint8     1 when the frame's labels are usable
//     visible_joints          N x 15     int32     1 when the joint is visible (its occlusion
//                                                  is JointOcclusion::kVisible; the torso: it
//                                                  projects onto a torso pixel whose depth is
//                                                  at most kVisibleSurfaceDepthM in front)
//     image_coordinates       N x 15 x 2 int32     (u, v) pixel rounded to nearest; -1 behind
//                                                  the camera
//     real_world_coordinates  N x 15 x 3 float32   ITOP's frame: x right, y up, z forward,
//                                                  metres, i.e. the camera frame with y negated
//     segmentation            N x H x W  int8      -1 = no body, else BodyPart value - 1
//                                                  (0 torso ... 13 right lower leg, Fig. 3.10)
//
// Joints are in ITOP order with ITOP's torso at index 8 (itop_camera.h), not the hip centre.
// The labels file's root carries the attribute 'joint_8' (kItopTorsoDefinition); with
// ItopWriterOptions::camera both files' roots carry the frames' camera (ItopCamera). Datasets are
// chunked one frame per chunk and extendable along N, so frames stream in; both files are written
// under temporary names and renamed into place by Close(). A writer destroyed before Close() leaves
// no file behind.
#pragma once

#include <memory>
#include <optional>
#include <string>

#include "posecast/core/status.h"
#include "posecast/datasets/dataset_writer.h"
#include "posecast/datasets/itop_camera.h"
#include "posecast/datasets/itop_reader.h"

namespace posecast {

struct ItopWriterOptions {
  /// The person number "XX" of the ids, [0, 99], until SetSubjectId() changes it.
  int subject_id = 0;
  /// The camera of the file's frames, written as attributes of both files; absent = none.
  std::optional<ItopCamera> camera;
  /// Append() reprojects each frame into camera->intrinsics (ResampleFrame()); needs camera.
  bool resample = false;
  int deflate_level = 0;  ///< gzip level of the image datasets, 0 (none) to 9
  /// Close() syncs both files before renaming them and the folder after.
  bool fsync = true;
};

/// Streams frames into an ITOP pair.
class ItopWriter {
 public:
  /// Creates "<folder>/<name>_depth_map.h5" and "<folder>/<name>_labels.h5" (as temporaries)
  /// for width x height frames (those of options.camera, when given).
  static StatusOr<std::unique_ptr<ItopWriter>> Create(const std::string& folder,
                                                      const std::string& name, int width,
                                                      int height,
                                                      const ItopWriterOptions& options = {});
  ~ItopWriter();
  ItopWriter(const ItopWriter&) = delete;
  ItopWriter& operator=(const ItopWriter&) = delete;

  /// The person number "XX" of the frames appended from now on, [0, 99].
  Status SetSubjectId(int subject_id);
  /// Appends one frame: its id is "XX_YYYYY" with XX the subject id and YYYYY the number of
  /// frames of that person already in the file (at most 100000 per person). Joint 8 is written
  /// as ITOP's torso. The frame's size must be the writer's (with `resample`, its intrinsics
  /// are reprojected into the writer's camera instead).
  Status Append(const FrameRecord& frame, bool is_valid = true);
  /// Appends row `row` of `pair` (read with itop_reader.h) as it is, with the row's person and
  /// the next frame number of that person, so that the frames of several files are joined into
  /// one (posecast merge): appending each frame's row gives the bytes Append() gave for the
  /// frame. The pair's frame size must be the writer's.
  Status AppendFrom(const ItopPair& pair, int row);
  /// Flushes, closes and renames both files into place. Appending afterwards is an error.
  Status Close();

  int frame_count() const;
  /// Final paths of the two files.
  const std::string& depth_path() const;
  const std::string& labels_path() const;

 private:
  struct Impl;
  explicit ItopWriter(std::unique_ptr<Impl> impl);
  Status NextId(int person, char* id);
  std::unique_ptr<Impl> impl_;
};

}  // namespace posecast
