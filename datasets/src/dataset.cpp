#include "posecast/datasets/dataset.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <mutex>

#include <nlohmann/json.hpp>

#include "posecast/core/file_read.h"
#include "posecast/datasets/csv.h"
#include "posecast/renderer/png_io.h"
#include "posecast/scenarios/simulation.h"

namespace posecast {
namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

std::string FrameFile(const std::string& folder, const char* sub, int frame) {
  char name[32];
  std::snprintf(name, sizeof name, "%06d.png", frame);
  return (fs::path(folder) / sub / name).string();
}

// the occlusion cell of a joints.csv row: a JointOcclusionName, or empty for unknown
StatusOr<uint8_t> OcclusionCell(const CsvTable& csv, size_t r, int col) {
  if (col < 0 || csv.rows[r][col].empty()) return kJointOcclusionUnknown;
  for (uint8_t o = 0; o <= static_cast<uint8_t>(JointOcclusion::kOutOfView); ++o)
    if (csv.rows[r][col] == JointOcclusionName(static_cast<JointOcclusion>(o))) return o;
  return InvalidArgumentError(csv.path + ":" + std::to_string(csv.lines[r]) +
                              ": column 'occlusion': expected visible, occluder, self, "
                              "out_of_view or nothing, got '" +
                              csv.rows[r][col] + "'");
}

// the part_occluded cell: a share in [0, 1], or empty for unknown (NaN)
StatusOr<float> PartOccludedCell(const CsvTable& csv, size_t r, int col) {
  if (col < 0) return std::numeric_limits<float>::quiet_NaN();
  POSECAST_ASSIGN_OR_RETURN(double v, csv.Real(r, col));
  if (!std::isnan(v) && !(v >= 0 && v <= 1))
    return InvalidArgumentError(csv.path + ":" + std::to_string(csv.lines[r]) +
                                ": column 'part_occluded': expected a share in [0, 1], got '" +
                                csv.rows[r][col] + "'");
  return static_cast<float>(v);
}

// joints.csv into a sequence, frames ascending
Status ReadJoints(DatasetSequence* t) {
  POSECAST_ASSIGN_OR_RETURN(CsvTable csv, ReadCsv(t->joints_csv));
  POSECAST_RETURN_IF_ERROR(csv.Require({"frame", "joint", "world_x", "world_y", "world_z"}));
  const int fcol = csv.Column("frame"), jcol = csv.Column("joint");
  const int ocol = csv.Column("occlusion"), pcol = csv.Column("part_occluded");
  std::map<int, size_t> slot;
  std::map<std::pair<int, int>, int> seen;
  std::vector<int> frames;
  std::vector<JointPositions15> world, camera;
  std::vector<std::array<uint8_t, kJointCount>> occlusion;
  std::vector<std::array<float, kJointCount>> part_occluded;
  JointPositions15 nan_pose;
  for (auto& j : nan_pose) j.setConstant(kNaN);
  std::array<uint8_t, kJointCount> unknown_states;
  unknown_states.fill(kJointOcclusionUnknown);
  std::array<float, kJointCount> unknown_shares;
  unknown_shares.fill(std::numeric_limits<float>::quiet_NaN());
  for (size_t r = 0; r < csv.rows.size(); ++r) {
    POSECAST_ASSIGN_OR_RETURN(int frame, csv.Int(r, fcol));
    POSECAST_ASSIGN_OR_RETURN(int joint, csv.Joint(r, jcol));
    if (!seen.emplace(std::make_pair(frame, joint), csv.lines[r]).second)
      return InvalidArgumentError(t->joints_csv + ":" + std::to_string(csv.lines[r]) + ": frame " +
                                  std::to_string(frame) + " joint '" + csv.rows[r][jcol] +
                                  "' appears twice");
    auto [it, added] = slot.emplace(frame, frames.size());
    if (added) {
      frames.push_back(frame);
      world.push_back(nan_pose);
      camera.push_back(nan_pose);
      occlusion.push_back(unknown_states);
      part_occluded.push_back(unknown_shares);
    }
    POSECAST_ASSIGN_OR_RETURN(world[it->second][joint], csv.Xyz(r, "world_"));
    POSECAST_ASSIGN_OR_RETURN(camera[it->second][joint], csv.Xyz(r, "camera_"));
    POSECAST_ASSIGN_OR_RETURN(occlusion[it->second][joint], OcclusionCell(csv, r, ocol));
    POSECAST_ASSIGN_OR_RETURN(part_occluded[it->second][joint], PartOccludedCell(csv, r, pcol));
  }
  if (frames.empty()) return InvalidArgumentError(t->joints_csv + ": no frames");
  for (const auto& [frame, i] : slot) {  // std::map: frames ascending
    t->frames.push_back(frame);
    t->world.push_back(world[i]);
    t->camera.push_back(camera[i]);
    t->joint_occlusion.push_back(occlusion[i]);
    t->joint_part_occluded.push_back(part_occluded[i]);
    std::array<bool, kJointCount> wv, cv;
    for (int j = 0; j < kJointCount; ++j) {
      wv[j] = world[i][j].allFinite();
      cv[j] = camera[i][j].allFinite();
    }
    t->world_valid.push_back(wv);
    t->camera_valid.push_back(cv);
  }
  return Status::Ok();
}

// a per-frame list of meta.json (indexed by frame number) into `out`, one value per frame of
// `frames`: numbers in [0, 1] or null; an absent key or a frame beyond the list stays NaN
Status ReadFrameList(const std::string& file, const json& meta, const char* key,
                     const std::vector<int>& frames, std::vector<double>* out) {
  if (!meta.contains(key)) return Status::Ok();
  const json& list = meta.at(key);
  if (!list.is_array())
    return InvalidArgumentError(file + ": '" + key + "' must be a list, one entry per frame");
  for (size_t i = 0; i < frames.size(); ++i) {
    if (frames[i] < 0 || static_cast<size_t>(frames[i]) >= list.size()) continue;
    const json& v = list.at(frames[i]);
    if (v.is_null()) continue;
    if (!v.is_number() || !(v.get<double>() >= 0 && v.get<double>() <= 1))
      return InvalidArgumentError(file + ": '" + key + "' entry " + std::to_string(frames[i]) +
                                  " must be a number in [0, 1] or null");
    (*out)[i] = v.get<double>();
  }
  return Status::Ok();
}

StatusOr<DatasetSequence> OpenSequence(const fs::path& dir) {
  DatasetSequence t;
  t.name = dir.filename().string();
  if (t.name.empty()) t.name = dir.parent_path().filename().string();
  t.folder = dir.string();
  t.joints_csv = (dir / "joints.csv").string();
  POSECAST_RETURN_IF_ERROR(ReadJoints(&t));
  t.occluded_fraction.assign(t.frames.size(), kNaN);
  t.occlusion_target.assign(t.frames.size(), kNaN);
  std::ifstream mf(dir / "meta.json");
  if (mf) {
    const json mj = json::parse(mf, nullptr, /*allow_exceptions=*/false);
    if (!mj.is_discarded() && mj.is_object()) {
      if (mj.contains("action") && mj["action"].is_string())
        t.action = mj["action"].get<std::string>();
      const std::string file = (dir / "meta.json").string();
      POSECAST_RETURN_IF_ERROR(
          ReadFrameList(file, mj, "occluded_fraction", t.frames, &t.occluded_fraction));
      POSECAST_RETURN_IF_ERROR(
          ReadFrameList(file, mj, "occlusion_target", t.frames, &t.occlusion_target));
    }
  }
  return t;
}

// a camera.json: the intrinsics and every frame's pose
struct SequenceCameras {
  CameraIntrinsics intrinsics;
  std::map<int, CameraPose> poses;
};

Status ParseNumber(const std::string& file, const json& o, const char* key, double* v) {
  if (!o.contains(key) || !o.at(key).is_number())
    return InvalidArgumentError(file + ": 'intrinsics." + key + "' must be a number");
  *v = o.at(key).get<double>();
  return Status::Ok();
}

StatusOr<CameraIntrinsics> ParseIntrinsics(const std::string& file, const json& j) {
  if (!j.contains("intrinsics") || !j.at("intrinsics").is_object())
    return InvalidArgumentError(file + ": 'intrinsics' missing");
  const json& k = j.at("intrinsics");
  CameraIntrinsics in;
  double w = 0, h = 0;
  POSECAST_RETURN_IF_ERROR(ParseNumber(file, k, "width", &w));
  POSECAST_RETURN_IF_ERROR(ParseNumber(file, k, "height", &h));
  POSECAST_RETURN_IF_ERROR(ParseNumber(file, k, "fx", &in.fx));
  POSECAST_RETURN_IF_ERROR(ParseNumber(file, k, "fy", &in.fy));
  POSECAST_RETURN_IF_ERROR(ParseNumber(file, k, "cx", &in.cx));
  POSECAST_RETURN_IF_ERROR(ParseNumber(file, k, "cy", &in.cy));
  if (k.contains("skew")) POSECAST_RETURN_IF_ERROR(ParseNumber(file, k, "skew", &in.skew));
  // whole pixel counts in range before the conversion to int
  for (const auto& [key, v] : {std::pair<const char*, double>{"width", w}, {"height", h}})
    if (!(v >= 1 && v <= 65536 && v == std::floor(v)))
      return InvalidArgumentError(file + ": 'intrinsics." + key +
                                  "' must be a whole number of pixels in [1, 65536]");
  in.width = static_cast<int>(w);
  in.height = static_cast<int>(h);
  Status v = in.Validate();
  if (!v.ok()) return v.WithContext(file + ": 'intrinsics'");
  return in;
}

StatusOr<CameraPose> ParsePose(const std::string& where, const json& fr) {
  if (!fr.contains("R") || !fr.at("R").is_array() || fr.at("R").size() != 3 ||
      !fr.contains("centre") || !fr.at("centre").is_array() || fr.at("centre").size() != 3)
    return InvalidArgumentError(where + ": 'R' must be 3 x 3 and 'centre' 3 numbers");
  CameraPose pose;
  for (int r = 0; r < 3; ++r) {
    const json& row = fr.at("R")[r];
    if (!row.is_array() || row.size() != 3)
      return InvalidArgumentError(where + ": 'R' row " + std::to_string(r) + " needs 3 numbers");
    for (int c = 0; c < 3; ++c) {
      if (!row[c].is_number()) return InvalidArgumentError(where + ": 'R' must hold numbers");
      pose.R(r, c) = row[c].get<double>();
    }
    if (!fr.at("centre")[r].is_number())
      return InvalidArgumentError(where + ": 'centre' must hold numbers");
    pose.centre[r] = fr.at("centre")[r].get<double>();
  }
  const double orth = (pose.R * pose.R.transpose() - Eigen::Matrix3d::Identity()).norm();
  if (!(orth < 1e-4)) return InvalidArgumentError(where + ": 'R' is not a rotation");
  return pose;
}

StatusOr<SequenceCameras> ParseCameras(const std::string& file, const std::string& text) {
  const json j = json::parse(text, nullptr, /*allow_exceptions=*/false);
  if (j.is_discarded() || !j.is_object()) return InvalidArgumentError(file + ": not JSON");
  if (!j.contains("format") || !j.at("format").is_string() ||
      j.at("format").get<std::string>() != "posecast-camera")
    return InvalidArgumentError(file + ": 'format' must be \"posecast-camera\"");
  SequenceCameras out;
  POSECAST_ASSIGN_OR_RETURN(out.intrinsics, ParseIntrinsics(file, j));
  if (!j.contains("frames") || !j.at("frames").is_array())
    return InvalidArgumentError(file + ": 'frames' must be a list");
  for (const json& fr : j.at("frames")) {
    if (!fr.is_object() || !fr.contains("frame") || !fr.at("frame").is_number_integer())
      return InvalidArgumentError(file + ": every entry of 'frames' needs an integer 'frame'");
    const int64_t frame = fr.at("frame").get<int64_t>();
    if (frame < 0 || frame > std::numeric_limits<int>::max())
      return InvalidArgumentError(file + ": 'frame' " + std::to_string(frame) +
                                  " is outside [0, 2147483647]");
    POSECAST_ASSIGN_OR_RETURN(CameraPose pose,
                              ParsePose(file + ": frame " + std::to_string(frame), fr));
    out.poses[static_cast<int>(frame)] = pose;
  }
  return out;
}

StatusOr<SequenceCameras> ReadCameras(const std::string& file) {
  // camera.json holds a few hundred bytes per frame: 256 MiB is a million frames
  POSECAST_ASSIGN_OR_RETURN(std::string text,
                            ReadInputFile(file, uint64_t{256} << 20, "camera record"));
  try {
    return ParseCameras(file, text);
  } catch (const json::exception& e) {
    // every access above is type-checked; a JSON value of a shape none of them foresaw is
    // still an error, not a crash
    return InvalidArgumentError(file + ": malformed camera record (" + std::string(e.what()) + ")");
  }
}

StatusOr<Camera> CameraOf(const std::string& file, const SequenceCameras& cams, int frame) {
  auto it = cams.poses.find(frame);
  if (it == cams.poses.end())
    return NotFoundError(file + ": no entry for frame " + std::to_string(frame) + " in 'frames'");
  Camera c;
  c.intrinsics = cams.intrinsics;
  c.pose = it->second;
  return c;
}

}  // namespace

std::string DatasetSequence::DepthPath(int frame) const {
  return FrameFile(folder, "depth", frame);
}
std::string DatasetSequence::LabelsPath(int frame) const {
  return FrameFile(folder, "labels", frame);
}

struct Dataset::Impl {
  std::string root;
  std::vector<DatasetSequence> sequences;
  // camera.json of each sequence, parsed on first use
  mutable std::mutex mutex;
  mutable std::vector<std::unique_ptr<StatusOr<SequenceCameras>>> cameras;
};

Dataset::Dataset(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
Dataset::Dataset(Dataset&&) noexcept = default;
Dataset& Dataset::operator=(Dataset&&) noexcept = default;
Dataset::~Dataset() = default;

StatusOr<Dataset> Dataset::Open(const std::string& dir) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return NotFoundError(dir + ": not a folder");
  auto impl = std::make_unique<Impl>();
  impl->root = dir;
  if (fs::exists(fs::path(dir) / "joints.csv", ec)) {
    POSECAST_ASSIGN_OR_RETURN(DatasetSequence s, OpenSequence(fs::path(dir)));
    impl->sequences.push_back(std::move(s));
  } else {
    std::vector<fs::path> subdirs;
    for (const auto& e : fs::directory_iterator(dir, ec))
      if (e.is_directory() && fs::exists(e.path() / "joints.csv")) subdirs.push_back(e.path());
    if (subdirs.empty())
      return NotFoundError(dir + ": no joints.csv in the folder or in any sub-folder");
    std::sort(subdirs.begin(), subdirs.end());
    for (const fs::path& p : subdirs) {
      POSECAST_ASSIGN_OR_RETURN(DatasetSequence s, OpenSequence(p));
      impl->sequences.push_back(std::move(s));
    }
  }
  impl->cameras.resize(impl->sequences.size());
  return Dataset(std::move(impl));
}

const std::string& Dataset::root() const { return impl_->root; }
const std::vector<DatasetSequence>& Dataset::sequences() const { return impl_->sequences; }

size_t Dataset::frame_count() const {
  size_t n = 0;
  for (const DatasetSequence& s : impl_->sequences) n += s.frames.size();
  return n;
}

StatusOr<Camera> Dataset::FrameCamera(int sequence, int frame) const {
  if (sequence < 0 || sequence >= static_cast<int>(impl_->sequences.size()))
    return InvalidArgumentError(impl_->root + ": no sequence " + std::to_string(sequence));
  const std::string file = (fs::path(impl_->sequences[sequence].folder) / "camera.json").string();
  std::lock_guard<std::mutex> lock(impl_->mutex);
  auto& cams = impl_->cameras[sequence];
  if (!cams) cams = std::make_unique<StatusOr<SequenceCameras>>(ReadCameras(file));
  if (!cams->ok()) return cams->status();
  return CameraOf(file, **cams, frame);
}

StatusOr<DepthImage> Dataset::ReadFrame(int sequence, int frame, bool labels) const {
  POSECAST_ASSIGN_OR_RETURN(Camera camera, FrameCamera(sequence, frame));
  const DatasetSequence& s = impl_->sequences[sequence];
  POSECAST_ASSIGN_OR_RETURN(DepthImage image, LoadDepthImage(s.DepthPath(frame), camera));
  if (labels) {
    POSECAST_ASSIGN_OR_RETURN(Gray8Image l, ReadPngGray8(s.LabelsPath(frame)));
    if (l.width != image.width || l.height != image.height)
      return InvalidArgumentError(s.LabelsPath(frame) + ": " + std::to_string(l.width) + " x " +
                                  std::to_string(l.height) + " pixels, the depth image has " +
                                  std::to_string(image.width) + " x " +
                                  std::to_string(image.height));
    image.labels = std::move(l.pixels);
  }
  return image;
}

StatusOr<Camera> LoadSequenceCamera(const std::string& camera_json, int frame) {
  POSECAST_ASSIGN_OR_RETURN(SequenceCameras cams, ReadCameras(camera_json));
  return CameraOf(camera_json, cams, frame);
}

StatusOr<DepthImage> LoadDepthImage(const std::string& depth_png, const Camera& camera) {
  POSECAST_ASSIGN_OR_RETURN(Gray16Image img, ReadPngGray16(depth_png));
  if (img.width != camera.intrinsics.width || img.height != camera.intrinsics.height)
    return InvalidArgumentError(depth_png + ": " + std::to_string(img.width) + " x " +
                                std::to_string(img.height) + " pixels, the camera has " +
                                std::to_string(camera.intrinsics.width) + " x " +
                                std::to_string(camera.intrinsics.height));
  DepthImage in;
  in.width = img.width;
  in.height = img.height;
  in.camera = camera;
  in.depth_m.resize(img.pixels.size());
  for (size_t i = 0; i < img.pixels.size(); ++i) in.depth_m[i] = img.pixels[i] * 0.001f;
  return in;
}

}  // namespace posecast
