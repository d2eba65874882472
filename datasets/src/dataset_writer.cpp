#include "posecast/datasets/dataset_writer.h"

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <optional>
#include <regex>
#include <sstream>

#include <nlohmann/json.hpp>

#include "durable.h"
#include "frame_journal.h"
#include "posecast/core/atomic_file.h"
#include "posecast/core/data_paths.h"
#include "posecast/renderer/png_io.h"
#include "posecast/scenarios/simulation.h"

namespace posecast {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

constexpr const char* kProgressFile = "progress.json";
constexpr const char* kJournalFile = "frames.jsonl";

std::string FrameName(int frame, const char* ext) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%06d.%s", frame, ext);
  return buf;
}

json IntrinsicsJson(const CameraIntrinsics& k) {
  return {{"width", k.width}, {"height", k.height}, {"fx", k.fx},    {"fy", k.fy},
          {"cx", k.cx},       {"cy", k.cy},         {"skew", k.skew}};
}

CameraIntrinsics IntrinsicsFromJson(const json& j) {
  CameraIntrinsics k;
  k.width = j.at("width").get<int>();
  k.height = j.at("height").get<int>();
  k.fx = j.at("fx").get<double>();
  k.fy = j.at("fy").get<double>();
  k.cx = j.at("cx").get<double>();
  k.cy = j.at("cy").get<double>();
  k.skew = j.at("skew").get<double>();
  return k;
}

bool SameIntrinsics(const CameraIntrinsics& a, const CameraIntrinsics& b) {
  return a.width == b.width && a.height == b.height && a.fx == b.fx && a.fy == b.fy &&
         a.cx == b.cx && a.cy == b.cy && a.skew == b.skew;
}

// the frame files of an earlier run, for --force
void RemoveFrameFiles(const fs::path& dir, const char* ext) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return;
  const std::regex name(std::string("[0-9]{6}\\.") + ext);
  std::vector<fs::path> doomed;
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    if (std::regex_match(e.path().filename().string(), name)) doomed.push_back(e.path());
  }
  for (const auto& p : doomed) fs::remove(p, ec);
}

}  // namespace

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

struct SequenceWriter::Impl {
  fs::path folder;
  std::string folder_name;
  SequenceInfo info;
  SequenceWriterOptions options;
  std::optional<CameraIntrinsics> intrinsics;
  std::vector<FrameMeta> frames;
  uint64_t journal_bytes = 0;
  bool resumed = false;
  bool finished = false;
  // reused from frame to frame
  std::optional<PngEncoder> png;
  std::vector<uint8_t> no_labels;
  std::vector<float> cloud_xyz;
  // frame files were written since the last Finish(), which syncs them
  bool unsynced = false;

  std::string Path(const std::string& name) const { return (folder / name).string(); }

  Status WriteProgress() const {
    json j = {{"format", "posecast-sequence-progress"}, {"version", 1},
              {"scenario_name", info.scenario_name},    {"scenario_hash", info.scenario_hash},
              {"sequence_name", info.sequence_name},    {"frames_done", frames.size()},
              {"journal_bytes", journal_bytes},         {"finished", finished}};
    j["intrinsics"] = intrinsics ? IntrinsicsJson(*intrinsics) : json(nullptr);
    // per frame it is not synced; the finished record is (see the top of dataset_writer.h)
    return WriteAllDurably(Path(kProgressFile), j.dump(2) + "\n", finished && options.fsync);
  }

  // reads progress.json and the journal it vouches for; returns false when there is none
  StatusOr<bool> Resume() {
    const std::string progress_path = Path(kProgressFile);
    std::error_code ec;
    if (!fs::exists(progress_path, ec)) return false;
    std::ifstream in(progress_path);
    json p = json::parse(in, nullptr, false);
    if (p.is_discarded() || !p.is_object() || !p.contains("scenario_hash")) {
      return InvalidArgumentError(progress_path +
                                  ": not a posecast progress record (use --force to start over)");
    }
    const std::string hash =
        p["scenario_hash"].is_string() ? p["scenario_hash"].get<std::string>() : std::string();
    if (hash != info.scenario_hash) {
      if (options.force) return false;
      return InvalidArgumentError(progress_path + ": 'scenario_hash' is " + hash +
                                  " but this scenario's is " + info.scenario_hash +
                                  "; the folder holds another scenario's frames (use --force to "
                                  "overwrite them)");
    }
    try {
      const size_t done = p.at("frames_done").get<size_t>();
      journal_bytes = p.at("journal_bytes").get<uint64_t>();
      if (!p.at("intrinsics").is_null()) intrinsics = IntrinsicsFromJson(p.at("intrinsics"));
      const std::string journal = Path(kJournalFile);
      if (done > 0 && fs::file_size(journal, ec) < journal_bytes) {
        return InvalidArgumentError(journal + ": shorter than progress.json records (" +
                                    std::to_string(journal_bytes) + " bytes)");
      }
      // a crash between the journal append and the progress write leaves extra bytes
      if (fs::exists(journal, ec)) fs::resize_file(journal, journal_bytes);
      std::ifstream jin(journal);
      std::string line;
      while (frames.size() < done && std::getline(jin, line)) {
        frames.push_back(MetaFromJson(json::parse(line)));
      }
      if (frames.size() != done) {
        return InvalidArgumentError(journal + ": holds " + std::to_string(frames.size()) +
                                    " frame records, progress.json says " + std::to_string(done));
      }
      for (size_t i = 0; i < frames.size(); ++i) {
        if (frames[i].frame != static_cast<int>(i)) {
          return InvalidArgumentError(journal + ": record " + std::to_string(i) + " is of frame " +
                                      std::to_string(frames[i].frame));
        }
      }
    } catch (const std::exception& e) {
      return InvalidArgumentError(progress_path + ": unreadable resume record (" + e.what() +
                                  "); use --force to start over");
    }
    return true;
  }

  // the frame files, their folders and the journal reach the disk before the records that
  // vouch for them are replaced: one sync of the file system, not one fsync per file
  Status SyncFrames() {
    if (!unsynced) return Status::Ok();
    POSECAST_RETURN_IF_ERROR(SyncFileSystemOf(folder.string()));
    unsynced = false;
    return Status::Ok();
  }

  void StartOver() {
    std::error_code ec;
    for (const char* f : {kProgressFile, kJournalFile, "joints.csv", "camera.json", "meta.json"}) {
      fs::remove(folder / f, ec);
    }
    RemoveFrameFiles(folder / "depth", "png");
    RemoveFrameFiles(folder / "labels", "png");
    RemoveFrameFiles(folder / "cloud", "pcd");
    RemoveFrameFiles(folder / "occlusion", "png");
    RemoveFrameFiles(folder / "amodal_labels", "png");
    frames.clear();
    intrinsics.reset();
    journal_bytes = 0;
  }

  Status AppendJournal(const FrameMeta& m) {
    const std::string line = MetaToJson(m).dump() + "\n";
    const std::string path = Path(kJournalFile);
    std::FILE* f = std::fopen(path.c_str(), "ab");
    if (!f) return IoError(path + ": cannot append (" + std::strerror(errno) + ")");
    const bool ok = std::fwrite(line.data(), 1, line.size(), f) == line.size();
    const bool closed = std::fclose(f) == 0;
    if (!ok || !closed) {
      // cut a partly written record off again, or the next append would follow it
      std::error_code ec;
      fs::resize_file(path, journal_bytes, ec);
      return IoError(path + ": append failed");
    }
    journal_bytes += line.size();
    return Status::Ok();
  }

  Status WriteJointsCsv() const {
    return WriteAllDurably(Path("joints.csv"), JointsCsvText(*intrinsics, frames), options.fsync);
  }

  Status WriteCameraJson() const {
    json frames_json = json::array();
    for (const FrameMeta& m : frames) {
      frames_json.push_back({{"frame", m.frame},
                             {"time_s", m.time_s},
                             {"R", RowMajor(m.pose.R)},
                             {"centre", Vec3(m.pose.centre)}});
    }
    json j = {{"format", "posecast-camera"},
              {"version", 1},
              {"convention",
               "x_image ~ K R (X - C); world Z up, metres; camera x right, y down, z forward; R "
               "rows are the camera axes in world; pixel (0, 0) is the centre of the upper-left "
               "pixel"},
              {"intrinsics", IntrinsicsJson(*intrinsics)},
              {"frames", frames_json}};
    return WriteAllDurably(Path("camera.json"), j.dump(2) + "\n", options.fsync);
  }

  Status WriteMetaJson() const {
    json j = {{"format", "posecast-sequence"},
              {"version", 1},
              {"posecast_version", PosecastVersion()},
              {"scenario", {{"name", info.scenario_name}, {"text_hash", info.scenario_hash}}},
              {"seed", info.seed},
              {"sequence", info.sequence_name},
              {"sensor_preset", info.sensor_preset},
              {"action", info.action},
              {"noise", info.noise},
              {"occlusion", OcclusionBlockJson(info.occlusion)},
              {"frame_count", frames.size()}};
    AddFrameLists(frames, &j);
    return WriteAllDurably(Path("meta.json"), j.dump(2) + "\n", options.fsync);
  }
};

SequenceWriter::SequenceWriter(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
SequenceWriter::~SequenceWriter() = default;

StatusOr<std::unique_ptr<SequenceWriter>> SequenceWriter::Open(
    const std::string& folder, const SequenceInfo& info, const SequenceWriterOptions& options) {
  if (info.scenario_hash.empty()) {
    return InvalidArgumentError(folder + ": 'scenario_hash' must not be empty");
  }
  auto impl = std::make_unique<Impl>();
  impl->folder = folder;
  impl->folder_name = folder;
  impl->info = info;
  impl->options = options;
  std::error_code ec;
  fs::create_directories(impl->folder, ec);
  if (ec) return IoError(folder + ": cannot create the folder (" + ec.message() + ")");
  try {
    POSECAST_ASSIGN_OR_RETURN(impl->resumed, impl->Resume());
  } catch (const std::exception& e) {
    return IoError(folder + ": " + e.what());
  }
  POSECAST_ASSIGN_OR_RETURN(PngEncoder png, PngEncoder::Create(options.png));
  impl->png.emplace(std::move(png));
  if (!impl->resumed) impl->StartOver();
  const std::vector<std::pair<bool, const char*>> dirs = {{options.depth_png, "depth"},
                                                          {options.labels_png, "labels"},
                                                          {options.cloud_pcd, "cloud"},
                                                          {options.occlusion_png, "occlusion"},
                                                          {options.occlusion_png, "amodal_labels"}};
  for (const auto& [wanted, name] : dirs) {
    if (!wanted) continue;
    fs::create_directories(impl->folder / name, ec);
    if (ec) return IoError(impl->Path(name) + ": cannot create the folder (" + ec.message() + ")");
  }
  return std::unique_ptr<SequenceWriter>(new SequenceWriter(std::move(impl)));
}

int SequenceWriter::frames_done() const { return static_cast<int>(impl_->frames.size()); }
bool SequenceWriter::resumed() const { return impl_->resumed; }
const std::string& SequenceWriter::folder() const { return impl_->folder_name; }

Status SequenceWriter::WriteFrame(const FrameRecord& frame) {
  POSECAST_RETURN_IF_ERROR(frame.Validate().WithContext(impl_->folder.string()));
  if (impl_->intrinsics && !SameIntrinsics(*impl_->intrinsics, frame.camera.intrinsics)) {
    return InvalidArgumentError(impl_->folder.string() +
                                ": camera intrinsics differ from the sequence's first frame");
  }
  const int index = frames_done();
  Impl& im = *impl_;
  const SequenceWriterOptions& o = im.options;
  if (o.depth_png) {
    const std::string path = im.Path("depth/" + FrameName(index, "png"));
    POSECAST_ASSIGN_OR_RETURN(Gray16Image mm,
                              DepthToMillimetres(frame.width, frame.height, frame.depth_m));
    POSECAST_RETURN_IF_ERROR(
        im.png->EncodeGray16(frame.width, frame.height, mm.pixels).WithContext(path));
    POSECAST_RETURN_IF_ERROR(im.png->WriteFile(path));
  }
  if (o.labels_png) {
    const std::string path = im.Path("labels/" + FrameName(index, "png"));
    if (frame.labels.empty()) im.no_labels.assign(frame.depth_m.size(), 0);
    POSECAST_RETURN_IF_ERROR(im.png
                                 ->EncodeGray8(frame.width, frame.height,
                                               frame.labels.empty() ? im.no_labels : frame.labels)
                                 .WithContext(path));
    POSECAST_RETURN_IF_ERROR(im.png->WriteFile(path));
  }
  if (o.cloud_pcd) {
    const std::string path = im.Path("cloud/" + FrameName(index, "pcd"));
    POSECAST_RETURN_IF_ERROR(WriteDepthPcd(path, frame, &im.cloud_xyz));
  }
  if (o.occlusion_png) {
    for (const auto& [pixels, sub] : {std::make_pair(&frame.occlusion_mask, "occlusion/"),
                                      std::make_pair(&frame.amodal_labels, "amodal_labels/")}) {
      const std::string path = im.Path(sub + FrameName(index, "png"));
      if (pixels->empty())
        return InvalidArgumentError(
            path + ": the frame carries no " +
            (pixels == &frame.occlusion_mask ? "occlusion mask" : "amodal labels") +
            " (the occlusion outputs need the occlusion ground truth)");
      POSECAST_RETURN_IF_ERROR(
          im.png->EncodeGray8(frame.width, frame.height, *pixels).WithContext(path));
      POSECAST_RETURN_IF_ERROR(im.png->WriteFile(path));
    }
  }
  FrameMeta m;
  m.frame = index;
  m.time_s = frame.time_s;
  m.pose = frame.camera.pose;
  m.joints_world = frame.joints_world;
  for (int j = 0; j < kJointCount; ++j) m.visible[j] = frame.JointVisible(j);
  m.occlusion = frame.Occlusion();
  im.unsynced = true;
  POSECAST_RETURN_IF_ERROR(impl_->AppendJournal(m));
  impl_->frames.push_back(m);
  if (!impl_->intrinsics) impl_->intrinsics = frame.camera.intrinsics;
  impl_->finished = false;
  return impl_->WriteProgress();
}

Status SequenceWriter::Finish() {
  if (impl_->frames.empty() || !impl_->intrinsics) {
    return InvalidArgumentError(impl_->folder.string() + ": no frames to finish");
  }
  const SequenceWriterOptions& o = impl_->options;
  if (o.fsync) POSECAST_RETURN_IF_ERROR(impl_->SyncFrames());
  if (o.joints_csv) POSECAST_RETURN_IF_ERROR(impl_->WriteJointsCsv());
  if (o.camera_json) POSECAST_RETURN_IF_ERROR(impl_->WriteCameraJson());
  if (o.meta_json) POSECAST_RETURN_IF_ERROR(impl_->WriteMetaJson());
  impl_->finished = true;
  return impl_->WriteProgress();
}

std::vector<FrameOcclusion> SequenceWriter::FrameOcclusions() const {
  std::vector<FrameOcclusion> out;
  out.reserve(impl_->frames.size());
  for (const FrameMeta& m : impl_->frames) out.push_back(m.occlusion);
  return out;
}

}  // namespace posecast
