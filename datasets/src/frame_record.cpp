// A frame record's checks and its occlusion record, and its point cloud as PCD.
#include <cmath>
#include <sstream>
#include <string>
#include <vector>

#include "posecast/core/atomic_file.h"
#include "posecast/datasets/dataset_writer.h"
#include "posecast/scenarios/simulation.h"

namespace posecast {

Status FrameRecord::Validate() const {
  POSECAST_RETURN_IF_ERROR(DepthImage::Validate().WithContext("frame record"));
  for (int j = 0; j < kJointCount; ++j) {
    if (!joints_world[j].allFinite()) {
      return InvalidArgumentError("frame record: joint '" + std::string(kJointNames[j]) +
                                  "' position must be finite");
    }
  }
  if (!(occluded_fraction >= 0 && occluded_fraction <= 1)) {
    return InvalidArgumentError("frame record: 'occluded_fraction' must be in [0, 1], got " +
                                std::to_string(occluded_fraction));
  }
  if (!std::isfinite(time_s)) return InvalidArgumentError("frame record: 'time_s' must be finite");
  return ValidateOcclusion();
}

Status FrameRecord::ValidateOcclusion() const {
  auto fraction = [](double v) { return v >= 0 && v <= 1; };
  if (!std::isnan(occlusion_target) && !fraction(occlusion_target))
    return InvalidArgumentError("frame record: 'occlusion_target' must be in [0, 1] or NaN, got " +
                                std::to_string(occlusion_target));
  for (int j = 0; j < kJointCount; ++j) {
    const std::string joint(kJointNames[j]);
    if (joint_occlusion[j] > static_cast<uint8_t>(JointOcclusion::kOutOfView))
      return InvalidArgumentError("frame record: joint '" + joint + "': 'joint_occlusion' " +
                                  std::to_string(joint_occlusion[j]) +
                                  " is no JointOcclusion value (0..3)");
    if (!fraction(joint_part_occluded[j]))
      return InvalidArgumentError("frame record: joint '" + joint +
                                  "': 'joint_part_occluded' must be in [0, 1], got " +
                                  std::to_string(joint_part_occluded[j]));
  }
  for (int p = 1; p < kBodyPartCount; ++p) {
    if (part_pixels[p] < 0 || !fraction(part_occluded[p]))
      return InvalidArgumentError("frame record: part '" + std::string(kBodyPartNames[p]) +
                                  "': 'part_pixels' must be >= 0 and 'part_occluded' in [0, 1]");
  }
  const size_t pixels = static_cast<size_t>(width) * height;
  for (const auto& [buffer, name] : {std::make_pair(&occlusion_mask, "occlusion_mask"),
                                     std::make_pair(&amodal_labels, "amodal_labels")}) {
    if (!buffer->empty() && buffer->size() != pixels)
      return InvalidArgumentError("frame record: '" + std::string(name) + "' holds " +
                                  std::to_string(buffer->size()) + " values for " +
                                  std::to_string(pixels) + " pixels");
  }
  return Status::Ok();
}

FrameOcclusion FrameRecord::Occlusion() const {
  FrameOcclusion o;
  o.occluded_fraction = occluded_fraction;
  o.occlusion_target = occlusion_target;
  o.occluder_kind = occluder_kind;
  o.has_ground_truth = true;
  o.joint_occlusion = joint_occlusion;
  o.joint_part_occluded = joint_part_occluded;
  for (int p = 1; p < kBodyPartCount; ++p)
    if (part_pixels[p] > 0) o.part_occluded[p] = part_occluded[p];
  return o;
}

Status WriteDepthPcd(const std::string& path, const FrameRecord& frame) {
  std::vector<float> xyz;
  return WriteDepthPcd(path, frame, &xyz);
}

Status WriteDepthPcd(const std::string& path, const FrameRecord& frame, std::vector<float>* out) {
  POSECAST_RETURN_IF_ERROR(frame.Validate());
  const CameraIntrinsics& k = frame.camera.intrinsics;
  std::vector<float>& xyz = *out;
  xyz.clear();
  xyz.reserve(frame.depth_m.size() * 3);
  for (int r = 0; r < frame.height; ++r) {
    for (int c = 0; c < frame.width; ++c) {
      const float z = frame.depth_m[static_cast<size_t>(r) * frame.width + c];
      if (!(z > 0) || !std::isfinite(z)) continue;
      const Eigen::Vector3d p = k.Unproject(c, r) * z;
      xyz.push_back(static_cast<float>(p.x()));
      xyz.push_back(static_cast<float>(p.y()));
      xyz.push_back(static_cast<float>(p.z()));
    }
  }
  const size_t points = xyz.size() / 3;
  std::ostringstream h;
  h << "# .PCD v0.7 - Point Cloud Data file format\n"
    << "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\n"
    << "WIDTH " << points << "\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\n"
    << "POINTS " << points << "\nDATA binary\n";
  AtomicFile file(path);
  POSECAST_RETURN_IF_ERROR(file.Open());
  POSECAST_RETURN_IF_ERROR(file.Write(h.str()));
  POSECAST_RETURN_IF_ERROR(file.Write(xyz.data(), xyz.size() * sizeof(float)));
  return file.Commit();
}

}  // namespace posecast
