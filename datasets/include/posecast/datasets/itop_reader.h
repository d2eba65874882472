// Reading an ITOP pair (itop_writer.h has the layout): what `posecast generate` wrote, or the
// ITOP dataset itself, or any HDF5 file of ITOP-style joint rows (prediction files).
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "posecast/bodies/body.h"
#include "posecast/core/status.h"
#include "posecast/datasets/itop_camera.h"

namespace posecast {

/// Every dataset of an ITOP pair, N frames of width x height, in file order.
struct ItopPair {
  int frames = 0, width = 0, height = 0;
  std::vector<std::string> ids;   ///< N ids, "XX_YYYYY": person, that person's frame
  std::vector<float> depth_m;     ///< N x H x W, camera z, metres, 0 = none
  std::vector<uint8_t> is_valid;  ///< N
  /// N x 15, ITOP's joints: index 8 is ITOP's torso (kItopTorsoIndex), not the hip centre
  std::vector<int32_t> visible_joints;
  std::vector<int32_t> image_coordinates;  ///< N x 15 x 2, (u, v), joints as visible_joints
  /// N x 15 x 3 in ITOP's frame (x right, y up, z forward, metres), joints as visible_joints
  std::vector<float> real_world_coordinates;
  std::vector<int8_t> segmentation;  ///< N x H x W, -1 = no body, else BodyPart - 1
  /// The depth file's camera attributes (ItopCamera); absent in the ITOP dataset's own files,
  /// whose camera is ItopIntrinsics().
  std::optional<ItopCamera> camera;
  /// The labels file's 'joint_8' attribute (kItopTorsoDefinition for posecast's files); empty
  /// when it has none (the ITOP dataset's own files: joint 8 is ITOP's torso there too).
  std::string joint_8;
};

/// Reads "<name>_depth_map.h5" and "<name>_labels.h5". Fails, naming the file and dataset,
/// when a dataset is missing, has another shape or cannot be read as its type, or the two files
/// disagree on the frame count or ids.
StatusOr<ItopPair> ReadItopPair(const std::string& depth_map_h5, const std::string& labels_h5);

/// Frames [first, first + count) of the pair (count < 0: to the end), checked as
/// ReadItopPair() checks the whole pair; `frames` and `ids` are those of the rows read. Reading
/// a long pair in blocks keeps the memory to one block.
StatusOr<ItopPair> ReadItopPairRows(const std::string& depth_map_h5, const std::string& labels_h5,
                                    int64_t first, int64_t count);

/// The rows of an HDF5 file's 'real_world_coordinates' dataset (N x 15 x 3, ITOP's frame), as
/// stored: joint 8 is ITOP's torso in ITOP files (ToItopJoints() gives posecast's joints the
/// same joint 8 to compare with).
StatusOr<std::vector<JointPositions15>> ReadItopJointRows(const std::string& h5_path);

/// True when the file starts with HDF5's signature.
bool IsHdf5File(const std::string& path);

}  // namespace posecast
