#include "posecast/datasets/dataset_writer.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <optional>
#include <regex>
#include <sstream>
#include <tuple>

#include <nlohmann/json.hpp>

#include "durable.h"
#include "frame_journal.h"
#include "posecast/core/atomic_file.h"
#include "posecast/core/data_paths.h"
#include "posecast/core/hash.h"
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
  k.width = JsonInteger<int>(j.at("width"), "width");
  k.height = JsonInteger<int>(j.at("height"), "height");
  k.fx = j.at("fx").get<double>();
  k.fy = j.at("fy").get<double>();
  k.cx = j.at("cx").get<double>();
  k.cy = j.at("cy").get<double>();
  k.skew = j.at("skew").get<double>();
  return k;
}

std::string CrcHex(uint32_t crc) {
  char buf[16];
  std::snprintf(buf, sizeof buf, "%08x", static_cast<unsigned>(crc));
  return buf;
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

struct SequenceWriter::Impl {
  fs::path folder;
  std::string folder_name;
  SequenceInfo info;
  SequenceWriterOptions options;
  std::optional<CameraIntrinsics> intrinsics;
  std::vector<FrameMeta> frames;
  uint64_t journal_bytes = 0;
  // CRC-32 of the journal's first journal_bytes bytes, recorded in progress.json
  uint32_t journal_crc = 0;
  bool resumed = false;
  bool finished = false;
  // reused from frame to frame
  std::optional<PngEncoder> png;
  std::vector<uint8_t> no_labels;
  std::vector<float> cloud_xyz;
  // frame files were written since the last Finish(), which syncs them
  bool unsynced = false;
  // Assemble(): meta.json as the parts wrote it, without the per-frame lists, which
  // WriteMetaJson() fills for the whole sequence
  std::optional<json> meta_base;

  std::string Path(const std::string& name) const { return (folder / name).string(); }

  Status WriteProgress() const {
    json j = {{"format", "posecast-sequence-progress"},
              {"version", 1},
              {"scenario_name", info.scenario_name},
              {"scenario_hash", info.scenario_hash},
              {"sequence_name", info.sequence_name},
              {"frames_done", frames.size()},
              {"journal_bytes", journal_bytes},
              {"journal_crc32", journal_crc},
              {"finished", finished}};
    j["intrinsics"] = intrinsics ? IntrinsicsJson(*intrinsics) : json(nullptr);
    // a shard's part; a whole sequence's record is as it always was
    if (options.first_frame != 0) j["first_frame"] = options.first_frame;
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
    const int first = p.contains("first_frame") && p["first_frame"].is_number_integer()
                          ? p["first_frame"].get<int>()
                          : 0;
    if (first != options.first_frame) {
      if (options.force) return false;
      return InvalidArgumentError(progress_path + ": the folder's frames start at frame " +
                                  std::to_string(first) + ", this run's at frame " +
                                  std::to_string(options.first_frame) +
                                  " (another shard's part; use --force to overwrite it)");
    }
    try {
      const size_t done = JsonInteger<size_t>(p.at("frames_done"), "frames_done");
      journal_bytes = JsonInteger<uint64_t>(p.at("journal_bytes"), "journal_bytes");
      if (!p.at("intrinsics").is_null()) intrinsics = IntrinsicsFromJson(p.at("intrinsics"));
      const std::string journal = Path(kJournalFile);
      // whatever the frame count: the journal is read as long as the record says, and resizing
      // it up to a damaged journal_bytes would read gigabytes of zeros
      const uintmax_t journal_size = fs::exists(journal, ec) ? fs::file_size(journal, ec) : 0;
      if (ec || journal_size < journal_bytes) {
        return InvalidArgumentError(journal + ": shorter than progress.json records (" +
                                    std::to_string(journal_bytes) + " bytes)");
      }
      // a crash between the journal append and the progress write leaves extra bytes
      if (fs::exists(journal, ec)) fs::resize_file(journal, journal_bytes);
      std::string text;
      if (journal_bytes > 0) {
        POSECAST_ASSIGN_OR_RETURN(text, ReadFileCapped(journal, journal_bytes));
      }
      journal_crc = Crc32(text.data(), text.size());
      // an edit that keeps the records parseable is still refused (a record without the key
      // is an older posecast's)
      const std::optional<uint32_t> recorded_crc =
          p.contains("journal_crc32")
              ? std::optional<uint32_t>(JsonInteger<uint32_t>(p["journal_crc32"], "journal_crc32"))
              : std::nullopt;
      if (recorded_crc && *recorded_crc != journal_crc) {
        if (options.force) return false;
        return InvalidArgumentError(
            journal + ": its CRC-32 is " + CrcHex(journal_crc) + " but progress.json records " +
            CrcHex(*recorded_crc) +
            ": the journal was changed after posecast wrote it (use --force to start over)");
      }
      std::istringstream jin(text);
      std::string line;
      while (frames.size() < done && std::getline(jin, line)) {
        frames.push_back(MetaFromJson(json::parse(line)));
      }
      if (frames.size() != done) {
        return InvalidArgumentError(journal + ": holds " + std::to_string(frames.size()) +
                                    " frame records, progress.json says " + std::to_string(done));
      }
      for (size_t i = 0; i < frames.size(); ++i) {
        if (frames[i].frame != options.first_frame + static_cast<int>(i)) {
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
    journal_crc = 0;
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
    journal_crc = Crc32Update(journal_crc, line.data(), line.size());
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
    json j = meta_base ? *meta_base : MetaBase();
    j["frame_count"] = frames.size();
    AddFrameLists(frames, &j);
    return WriteAllDurably(Path("meta.json"), j.dump(2) + "\n", options.fsync);
  }

  // meta.json without the frame count and the per-frame lists
  json MetaBase() const {
    return {{"format", "posecast-sequence"},
            {"version", 1},
            {"posecast_version", PosecastVersion()},
            {"scenario", {{"name", info.scenario_name}, {"text_hash", info.scenario_hash}}},
            {"seed", info.seed},
            {"sequence", info.sequence_name},
            {"sensor_preset", info.sensor_preset},
            {"action", info.action},
            {"noise", info.noise},
            {"occlusion", OcclusionBlockJson(info.occlusion)}};
  }
};

SequenceWriter::SequenceWriter(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
SequenceWriter::~SequenceWriter() = default;

StatusOr<std::unique_ptr<SequenceWriter>> SequenceWriter::Open(
    const std::string& folder, const SequenceInfo& info, const SequenceWriterOptions& options) {
  if (info.scenario_hash.empty()) {
    return InvalidArgumentError(folder + ": 'scenario_hash' must not be empty");
  }
  if (options.first_frame < 0 || options.first_frame > 999999) {
    return InvalidArgumentError(folder + ": 'first_frame' must be in [0, 999999], got " +
                                std::to_string(options.first_frame));
  }
  auto impl = std::make_unique<Impl>();
  impl->folder = folder;
  impl->folder_name = folder;
  impl->info = info;
  impl->options = options;
  std::error_code ec;
  fs::create_directories(impl->folder, ec);
  if (ec) return IoError(folder + ": cannot create the folder (" + ec.message() + ")");
  // what an interrupted run was writing when it was killed: one process writes a folder
  for (const char* sub : {"", "depth", "labels", "cloud", "occlusion", "amodal_labels", "previews"})
    RemoveStaleTemporaries((impl->folder / sub).string());
  // every message about an unusable record says that --force starts over: so it does
  try {
    StatusOr<bool> resumed = impl->Resume();
    if (!resumed.ok() && !options.force) return resumed.status();
    impl->resumed = resumed.ok() && *resumed;
  } catch (const std::exception& e) {
    if (!options.force) return IoError(folder + ": " + e.what());
    impl->resumed = false;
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
  const int index = impl_->options.first_frame + frames_done();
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

namespace {

// records written by the writer itself stay far below these
constexpr uint64_t kMaxRecordBytes = uint64_t{64} << 20;
constexpr uint64_t kMaxJournalBytes = uint64_t{4} << 30;

// the keys of meta.json that hold the sequence's frames rather than its settings
constexpr const char* kMetaFrameKeys[] = {"frame_count",      "time_s",        "occluded_fraction",
                                          "occlusion_target", "occluder_kind", "part_occluded"};

StatusOr<json> ReadJsonRecord(const fs::path& path) {
  POSECAST_ASSIGN_OR_RETURN(std::string text, ReadFileCapped(path.string(), kMaxRecordBytes));
  json j = json::parse(text, nullptr, false);
  if (j.is_discarded() || !j.is_object())
    return InvalidArgumentError(path.string() + ": not a JSON object");
  return j;
}

}  // namespace

Status SequenceWriter::Assemble(const std::vector<std::string>& parts, const std::string& folder,
                                const SequenceWriterOptions& options) {
  if (parts.empty()) return InvalidArgumentError(folder + ": no parts to assemble");
  if (options.first_frame != 0)
    return InvalidArgumentError(folder + ": an assembled sequence starts at frame 0");
  std::error_code ec;
  if (fs::exists(folder, ec))
    return InvalidArgumentError(folder + ": exists already (a sequence is assembled afresh)");
  auto impl = std::make_unique<Impl>();
  Impl& im = *impl;
  im.folder = folder;
  im.folder_name = folder;
  im.options = options;
  fs::create_directories(im.folder, ec);
  if (ec) return IoError(folder + ": cannot create the folder (" + ec.message() + ")");
  const std::vector<std::tuple<bool, const char*, const char*>> files = {
      {options.depth_png, "depth", "png"},
      {options.labels_png, "labels", "png"},
      {options.cloud_pcd, "cloud", "pcd"},
      {options.occlusion_png, "occlusion", "png"},
      {options.occlusion_png, "amodal_labels", "png"}};
  for (const auto& [wanted, sub, ext] : files) {
    if (!wanted) continue;
    fs::create_directories(im.folder / sub, ec);
    if (ec) return IoError(im.Path(sub) + ": cannot create the folder (" + ec.message() + ")");
  }
  std::string journal;
  for (const std::string& part_name : parts) {
    const fs::path part(part_name);
    const size_t part_first = im.frames.size();
    const fs::path progress_path = part / kProgressFile;
    POSECAST_ASSIGN_OR_RETURN(json p, ReadJsonRecord(progress_path));
    const std::string where = progress_path.string() + ": ";
    try {
      if (p.at("format") != "posecast-sequence-progress")
        return InvalidArgumentError(where + "not a posecast progress record");
      if (!p.at("finished").get<bool>())
        return InvalidArgumentError(where + "the sequence is not finished (rerun its shard)");
      const std::string hash = p.at("scenario_hash").get<std::string>();
      const std::string sequence = p.at("sequence_name").get<std::string>();
      if (im.info.scenario_hash.empty()) {
        im.info.scenario_hash = hash;
        im.info.scenario_name = p.at("scenario_name").get<std::string>();
        im.info.sequence_name = sequence;
      } else if (hash != im.info.scenario_hash || sequence != im.info.sequence_name) {
        return InvalidArgumentError(where + "holds sequence '" + sequence + "' of scenario hash " +
                                    hash + ", the first part '" + im.info.sequence_name + "' of " +
                                    im.info.scenario_hash);
      }
      const int first =
          p.contains("first_frame") ? JsonInteger<int>(p.at("first_frame"), "first_frame") : 0;
      if (first != static_cast<int>(im.frames.size()))
        return InvalidArgumentError(where + "starts at frame " + std::to_string(first) +
                                    ", the parts before it end at frame " +
                                    std::to_string(im.frames.size()));
      const CameraIntrinsics k = IntrinsicsFromJson(p.at("intrinsics"));
      if (im.intrinsics && !SameIntrinsics(*im.intrinsics, k))
        return InvalidArgumentError(where + "its intrinsics differ from the first part's");
      im.intrinsics = k;
      const size_t done = JsonInteger<size_t>(p.at("frames_done"), "frames_done");
      const uint64_t bytes = JsonInteger<uint64_t>(p.at("journal_bytes"), "journal_bytes");
      // the journal the record vouches for: its first journal_bytes bytes
      const std::string journal_path = (part / kJournalFile).string();
      POSECAST_ASSIGN_OR_RETURN(std::string text, ReadFileCapped(journal_path, kMaxJournalBytes));
      if (text.size() < bytes)
        return InvalidArgumentError(journal_path + ": shorter than progress.json records (" +
                                    std::to_string(bytes) + " bytes)");
      text.resize(bytes);
      if (p.contains("journal_crc32") &&
          JsonInteger<uint32_t>(p["journal_crc32"], "journal_crc32") !=
              Crc32(text.data(), text.size()))
        return InvalidArgumentError(
            journal_path + ": its CRC-32 is " + CrcHex(Crc32(text.data(), text.size())) +
            " but progress.json records " +
            CrcHex(JsonInteger<uint32_t>(p["journal_crc32"], "journal_crc32")) +
            ": the journal was changed after posecast wrote it");
      std::istringstream lines(text);
      std::string line;
      size_t read = 0;
      while (std::getline(lines, line)) {
        FrameMeta m = MetaFromJson(json::parse(line));
        if (m.frame != first + static_cast<int>(read))
          return InvalidArgumentError(journal_path + ": record " + std::to_string(read) +
                                      " is of frame " + std::to_string(m.frame) + ", expected " +
                                      std::to_string(first + read));
        im.frames.push_back(std::move(m));
        ++read;
      }
      if (read != done)
        return InvalidArgumentError(journal_path + ": holds " + std::to_string(read) +
                                    " frame records, progress.json says " + std::to_string(done));
      journal += text;
      if (options.meta_json) {
        POSECAST_ASSIGN_OR_RETURN(json meta, ReadJsonRecord(part / "meta.json"));
        for (const char* key : kMetaFrameKeys) meta.erase(key);
        if (im.meta_base && *im.meta_base != meta)
          return InvalidArgumentError((part / "meta.json").string() +
                                      ": its settings differ from the first part's meta.json");
        im.meta_base = std::move(meta);
      }
    } catch (const std::exception& e) {
      return InvalidArgumentError(where + "unreadable record (" + e.what() + ")");
    }
    // the part's frame files, and its previews, under the same names
    for (const auto& [wanted, sub, ext] : files) {
      if (!wanted) continue;
      for (size_t f = part_first; f < im.frames.size(); ++f) {
        const std::string name = std::string(sub) + "/" + FrameName(static_cast<int>(f), ext);
        POSECAST_RETURN_IF_ERROR(LinkOrCopy((part / name).string(), im.Path(name)));
      }
    }
    if (fs::is_directory(part / "previews", ec)) {
      fs::create_directories(im.folder / "previews", ec);
      std::vector<fs::path> previews;
      for (const auto& e : fs::directory_iterator(part / "previews", ec))
        if (e.path().extension() == ".png") previews.push_back(e.path());
      std::sort(previews.begin(), previews.end());
      for (const fs::path& from : previews) {
        POSECAST_RETURN_IF_ERROR(
            LinkOrCopy(from.string(), (im.folder / "previews" / from.filename()).string()));
      }
    }
  }
  // the journal as one writer would have appended it, then what Finish() writes
  POSECAST_RETURN_IF_ERROR(WriteAllDurably(im.Path(kJournalFile), journal, false));
  im.journal_bytes = journal.size();
  im.journal_crc = Crc32(journal.data(), journal.size());
  im.unsynced = true;
  SequenceWriter writer(std::move(impl));
  return writer.Finish();
}

std::vector<FrameOcclusion> SequenceWriter::FrameOcclusions() const {
  std::vector<FrameOcclusion> out;
  out.reserve(impl_->frames.size());
  for (const FrameMeta& m : impl_->frames) out.push_back(m.occlusion);
  return out;
}

}  // namespace posecast
