#include "posecast/datasets/shards.h"

#include <algorithm>
#include <charconv>
#include <chrono>
#include <filesystem>
#include <map>
#include <sstream>

#include <nlohmann/json.hpp>

#include "durable.h"
#include "frame_journal.h"
#include "posecast/datasets/generator.h"
#include "posecast/datasets/itop_reader.h"
#include "posecast/datasets/itop_writer.h"
#include "posecast/datasets/occlusion_summary.h"
#include "shard_manifest.h"

namespace posecast {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

constexpr uint64_t kMaxManifestBytes = uint64_t{64} << 20;
constexpr uint64_t kMaxJournalBytes = uint64_t{4} << 30;
// ITOP rows copied per read: a block of SR4000 frames is a few MB
constexpr int64_t kItopBlock = 256;
// the file in a merge's working folder that marks it as the merge's own
constexpr const char* kMergeMarker = ".posecast-merge";

json OutputsJson(const SequenceWriterOptions& o) {
  return {{"depth_png", o.depth_png},        {"labels_png", o.labels_png},
          {"cloud_pcd", o.cloud_pcd},        {"joints_csv", o.joints_csv},
          {"camera_json", o.camera_json},    {"meta_json", o.meta_json},
          {"occlusion_png", o.occlusion_png}};
}

SequenceWriterOptions OutputsFromJson(const json& j) {
  SequenceWriterOptions o;
  o.depth_png = j.at("depth_png").get<bool>();
  o.labels_png = j.at("labels_png").get<bool>();
  o.cloud_pcd = j.at("cloud_pcd").get<bool>();
  o.joints_csv = j.at("joints_csv").get<bool>();
  o.camera_json = j.at("camera_json").get<bool>();
  o.meta_json = j.at("meta_json").get<bool>();
  o.occlusion_png = j.at("occlusion_png").get<bool>();
  return o;
}

// the run's settings, which every part of one run shares
json RunKey(const ShardManifest& m) {
  json sequences = json::array();
  for (const auto& [name, frames] : m.sequences) sequences.push_back({name, frames});
  return {{"scenario_hash", m.scenario_hash},  {"seed", m.seed},
          {"shards", m.shard.count},           {"sequences", sequences},
          {"outputs", OutputsJson(m.outputs)}, {"itop_h5", m.itop_h5},
          {"posecast", m.posecast_version},    {"occlusion_summary", m.occlusion_summary}};
}

// the occlusion summary of the assembled sequences, from their journals in run order (as the
// generator adds every frame of each finished sequence)
StatusOr<std::string> SummaryOf(const fs::path& dir, const ShardManifest& first) {
  OcclusionSummary summary;
  for (const auto& [name, frames] : first.sequences) {
    const std::string path = (dir / name / "frames.jsonl").string();
    POSECAST_ASSIGN_OR_RETURN(std::string text, ReadFileCapped(path, kMaxJournalBytes));
    std::istringstream lines(text);
    std::string line;
    try {
      while (std::getline(lines, line)) summary.Add(MetaFromJson(json::parse(line)).occlusion);
    } catch (const std::exception& e) {
      return InvalidArgumentError(path + ": unreadable record (" + e.what() + ")");
    }
  }
  return summary.ToJson();
}

}  // namespace

MergeFolder::MergeFolder(const std::string& out) : out_(out), path_(out + ".merging") {}

MergeFolder::~MergeFolder() {
  // only a folder this object created: never one that Create() refused
  if (created_ && !done_) Remove();
}

void MergeFolder::Remove() {
  std::error_code ec;
  fs::remove_all(path_, ec);
}

Status MergeFolder::Create() {
  std::error_code ec;
  if (fs::exists(out_, ec) && (!fs::is_directory(out_, ec) || !fs::is_empty(out_, ec)))
    return InvalidArgumentError(out_ +
                                ": exists and is not an empty folder; merge into a new folder");
  if (fs::exists(path_, ec)) {
    // what an interrupted merge left behind, recognised by its marker
    if (!fs::exists(fs::path(path_) / kMergeMarker, ec))
      return InvalidArgumentError(path_ +
                                  ": exists and is not a merge's working folder; move it away");
    Remove();
  }
  fs::create_directories(path_, ec);
  if (ec) return IoError(path_ + ": cannot create (" + ec.message() + ")");
  created_ = true;
  return WriteAllDurably((fs::path(path_) / kMergeMarker).string(), "", false);
}

Status MergeFolder::Commit(bool sync) {
  std::error_code ec;
  fs::remove(fs::path(path_) / kMergeMarker, ec);
  if (sync) {
    POSECAST_RETURN_IF_ERROR(SyncFileSystemOf(path_));
    POSECAST_RETURN_IF_ERROR(FsyncPath(path_));
  }
  if (fs::exists(out_, ec)) fs::remove(out_, ec);  // empty: Create() checked
  fs::rename(path_, out_, ec);
  if (ec)
    return IoError(out_ + ": cannot rename the merged folder into place (" + ec.message() + ")");
  done_ = true;
  const fs::path parent = fs::absolute(out_).parent_path();
  return sync ? FsyncPath(parent.string()) : Status::Ok();
}

std::string ShardText(int index, int count) {
  return std::to_string(index) + "/" + std::to_string(count);
}

Status CheckEveryShard(const std::set<int>& given, int count, const std::string& remedy) {
  std::string missing;
  int missing_count = 0;
  for (int i = 0; i < count; ++i)
    if (!given.count(i) && ++missing_count <= 10)
      missing += (missing.empty() ? "" : ", ") + ShardText(i, count);
  if (missing_count == 0) return Status::Ok();
  return InvalidArgumentError(std::to_string(missing_count) + " of the run's " +
                              std::to_string(count) + " shards " +
                              (missing_count == 1 ? "is" : "are") + " missing: " + missing +
                              (missing_count > 10 ? ", ..." : "") + " (" + remedy + ")");
}

StatusOr<Shard> ParseShard(std::string_view text) {
  const std::string quoted = "'--shard " + std::string(text) + "'";
  const size_t slash = text.find('/');
  Shard s;
  auto number = [](std::string_view t, int* v) {
    const auto [end, ec] = std::from_chars(t.data(), t.data() + t.size(), *v);
    return ec == std::errc() && end == t.data() + t.size() && !t.empty();
  };
  if (slash == std::string_view::npos || !number(text.substr(0, slash), &s.index) ||
      !number(text.substr(slash + 1), &s.count)) {
    return InvalidArgumentError(quoted + ": expected I/N, shard I (from 0) of N, e.g. 0/4");
  }
  if (s.count < 1 || s.count > kMaxShards)
    return InvalidArgumentError(quoted + ": N must be in [1, " + std::to_string(kMaxShards) + "]");
  if (s.index < 0 || s.index >= s.count)
    return InvalidArgumentError(quoted + ": I must be in [0, " + std::to_string(s.count - 1) +
                                "] (shards are numbered from 0, as Slurm array tasks are)");
  return s;
}

std::vector<ShardRange> ShardRanges(const std::vector<int>& frames, Shard shard) {
  int64_t total = 0;
  for (int f : frames) total += std::max(0, f);
  const int64_t begin = total * shard.index / shard.count;
  const int64_t end = total * (shard.index + 1) / shard.count;
  std::vector<ShardRange> ranges;
  int64_t start = 0;  // the run's index of the sequence's first frame
  for (size_t s = 0; s < frames.size(); ++s) {
    const int64_t n = std::max(0, frames[s]);
    const int64_t a = std::max(begin, start), b = std::min(end, start + n);
    if (a < b) {
      ranges.push_back(
          {static_cast<int>(s), static_cast<int>(a - start), static_cast<int>(b - start)});
    }
    start += n;
  }
  return ranges;
}

double ShardBalance(const std::vector<int>& frames, int count) {
  int64_t total = 0, most = 0;
  for (int i = 0; i < count; ++i) {
    int64_t n = 0;
    for (const ShardRange& r : ShardRanges(frames, {i, count})) n += r.frames();
    most = std::max(most, n);
    total += n;
  }
  return total > 0 ? static_cast<double>(most) * count / static_cast<double>(total) : 1.0;
}

std::string ShardManifest::ToJson() const {
  json j = RunKey(*this);
  j["format"] = "posecast-shard";
  j["version"] = 1;
  j["shard"] = shard.index;
  j["scenario_name"] = scenario_name;
  json ranges = json::array();
  for (const ShardRange& r : this->ranges)
    ranges.push_back({{"sequence", sequences.at(r.sequence).first},
                      {"index", r.sequence},
                      {"first", r.first},
                      {"end", r.end}});
  j["ranges"] = ranges;
  json pairs = json::array();
  for (const ItopFile& f : itop)
    pairs.push_back(
        {{"name", f.name}, {"width", f.width}, {"height", f.height}, {"frames", f.frames}});
  j["itop"] = pairs;
  return j.dump(2) + "\n";
}

StatusOr<ShardManifest> ShardManifest::Read(const std::string& part) {
  const std::string path = (fs::path(part) / kShardManifestFile).string();
  std::error_code ec;
  if (!fs::is_directory(part, ec)) return NotFoundError(part + ": no such part folder");
  if (!fs::exists(path, ec)) {
    return InvalidArgumentError(path +
                                ": missing, so the part is not complete (its shard did not run "
                                "to the end: rerun it with the same posecast generate command)");
  }
  POSECAST_ASSIGN_OR_RETURN(std::string text, ReadFileCapped(path, kMaxManifestBytes));
  const json j = json::parse(text, nullptr, false);
  if (j.is_discarded() || !j.is_object() || j.value("format", "") != "posecast-shard")
    return InvalidArgumentError(path + ": not a posecast shard manifest");
  ShardManifest m;
  const char* key = "";
  try {
    key = "version";
    if (JsonInteger<int>(j.at(key), key) != 1)
      return InvalidArgumentError(path + ": 'version' " + j.at(key).dump() + " is not 1");
    key = "shard";
    m.shard.index = JsonInteger<int>(j.at(key), key);
    key = "shards";
    m.shard.count = JsonInteger<int>(j.at(key), key);
    if (m.shard.count < 1 || m.shard.count > kMaxShards || m.shard.index < 0 ||
        m.shard.index >= m.shard.count)
      return InvalidArgumentError(path + ": 'shard' " + ShardText(m.shard.index, m.shard.count) +
                                  " is no shard I/N with 0 <= I < N");
    key = "scenario_name";
    m.scenario_name = j.at(key).get<std::string>();
    key = "scenario_hash";
    m.scenario_hash = j.at(key).get<std::string>();
    key = "seed";
    m.seed = JsonInteger<uint64_t>(j.at(key), key);
    key = "posecast";
    m.posecast_version = j.at(key).get<std::string>();
    key = "sequences";
    for (const json& s : j.at(key)) {
      m.sequences.emplace_back(s.at(0).get<std::string>(), JsonInteger<int>(s.at(1), key));
      if (m.sequences.back().second < 0 || m.sequences.back().first.empty() ||
          m.sequences.back().first.find('/') != std::string::npos)
        return InvalidArgumentError(path + ": 'sequences': " + s.dump() +
                                    " is no [folder name, frames >= 0]");
    }
    key = "outputs";
    m.outputs = OutputsFromJson(j.at(key));
    key = "itop_h5";
    m.itop_h5 = j.at(key).get<bool>();
    key = "occlusion_summary";
    m.occlusion_summary = j.at(key).get<bool>();
    key = "ranges";
    for (const json& r : j.at(key)) {
      m.ranges.push_back({JsonInteger<int>(r.at("index"), "index"),
                          JsonInteger<int>(r.at("first"), "first"),
                          JsonInteger<int>(r.at("end"), "end")});
    }
    key = "itop";
    for (const json& f : j.at(key)) {
      m.itop.push_back({f.at("name").get<std::string>(), JsonInteger<int>(f.at("width"), "width"),
                        JsonInteger<int>(f.at("height"), "height"),
                        JsonInteger<int64_t>(f.at("frames"), "frames")});
      if (m.itop.back().name.empty() || m.itop.back().name.find('/') != std::string::npos)
        return InvalidArgumentError(path + ": 'itop': '" + m.itop.back().name +
                                    "' is no file stem");
    }
  } catch (const std::exception& e) {
    return InvalidArgumentError(path + ": '" + key + "' is missing or malformed (" + e.what() +
                                ")");
  }
  // the ranges must be the partition's, which also keeps every index in range
  std::vector<int> frames;
  for (const auto& [name, n] : m.sequences) frames.push_back(n);
  if (m.ranges != ShardRanges(frames, m.shard))
    return InvalidArgumentError(path + ": its 'ranges' are not shard " +
                                ShardText(m.shard.index, m.shard.count) + "'s of the run");
  return m;
}

StatusOr<MergeReport> MergeShards(const std::vector<std::string>& parts, const std::string& out_dir,
                                  const MergeOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  if (parts.empty()) return InvalidArgumentError("no part folders given");
  if (out_dir.empty()) return InvalidArgumentError("'--out' must name a folder");
  std::error_code ec;
  if (fs::exists(out_dir, ec) && (!fs::is_directory(out_dir, ec) || !fs::is_empty(out_dir, ec)))
    return InvalidArgumentError(out_dir +
                                ": exists and is not an empty folder; merge into a new folder");
  // the parts, checked to be the shards of one run, each once
  std::vector<ShardManifest> manifests;
  std::map<int, std::string> by_index;
  for (const std::string& part : parts) {
    POSECAST_ASSIGN_OR_RETURN(ShardManifest m, ShardManifest::Read(part));
    if (!manifests.empty() && RunKey(m) != RunKey(manifests.front())) {
      return InvalidArgumentError(
          part + ": belongs to another run than " + parts.front() + " (scenario hash " +
          m.scenario_hash + " vs " + manifests.front().scenario_hash + ", " +
          std::to_string(m.shard.count) + " vs " + std::to_string(manifests.front().shard.count) +
          " shards; or other frames, outputs or posecast version)");
    }
    const auto [it, fresh] = by_index.emplace(m.shard.index, part);
    if (!fresh) {
      return InvalidArgumentError("shard " + ShardText(m.shard.index, m.shard.count) +
                                  " is given twice: " + it->second + " and " + part);
    }
    manifests.push_back(std::move(m));
  }
  const ShardManifest& first = manifests.front();
  const int count = first.shard.count;
  std::set<int> given;
  for (const auto& [index, part] : by_index) given.insert(index);
  POSECAST_RETURN_IF_ERROR(CheckEveryShard(
      given, count, "run posecast generate with --shard I/N for each, then merge again"));
  std::sort(manifests.begin(), manifests.end(), [](const ShardManifest& a, const ShardManifest& b) {
    return a.shard.index < b.shard.index;
  });

  MergeFolder folder(out_dir);
  POSECAST_RETURN_IF_ERROR(folder.Create());
  const fs::path dir = folder.path();
  MergeReport report;
  report.shards = count;
  // every sequence from the parts that hold its ranges, in shard order
  SequenceWriterOptions outputs = first.outputs;
  outputs.fsync = false;  // the whole folder is synced once before its rename
  for (size_t s = 0; s < first.sequences.size(); ++s) {
    const std::string& name = first.sequences[s].first;
    if (first.sequences[s].second == 0) continue;
    std::vector<std::string> sequence_parts;
    for (size_t i = 0; i < manifests.size(); ++i)
      for (const ShardRange& r : manifests[i].ranges)
        if (r.sequence == static_cast<int>(s))
          sequence_parts.push_back((fs::path(by_index[static_cast<int>(i)]) / name).string());
    POSECAST_RETURN_IF_ERROR(
        SequenceWriter::Assemble(sequence_parts, (dir / name).string(), outputs));
    ++report.sequences;
    report.frames += first.sequences[s].second;
  }
  // one ITOP pair per resolution, the shards' rows in shard order
  if (first.itop_h5) {
    std::vector<std::string> names;
    for (const ShardManifest& m : manifests)
      for (const ShardManifest::ItopFile& f : m.itop)
        if (std::find(names.begin(), names.end(), f.name) == names.end()) names.push_back(f.name);
    fs::create_directories(dir / "itop", ec);
    if (ec) return IoError((dir / "itop").string() + ": cannot create (" + ec.message() + ")");
    for (const std::string& name : names) {
      std::unique_ptr<ItopWriter> writer;
      for (const ShardManifest& m : manifests) {
        for (const ShardManifest::ItopFile& f : m.itop) {
          if (f.name != name) continue;
          const fs::path part = fs::path(by_index[m.shard.index]) / "itop";
          const std::string depth = (part / (name + "_depth_map.h5")).string();
          const std::string labels = (part / (name + "_labels.h5")).string();
          if (!writer) {
            // the merged pair records the parts' camera (its rows are already resampled)
            POSECAST_ASSIGN_OR_RETURN(ItopPair head, ReadItopPairRows(depth, labels, 0, 0));
            ItopWriterOptions wo;
            wo.fsync = false;
            wo.camera = head.camera;
            POSECAST_ASSIGN_OR_RETURN(
                writer, ItopWriter::Create((dir / "itop").string(), name, f.width, f.height, wo));
          }
          for (int64_t row = 0; row < f.frames; row += kItopBlock) {
            POSECAST_ASSIGN_OR_RETURN(
                ItopPair block,
                ReadItopPairRows(depth, labels, row, std::min(kItopBlock, f.frames - row)));
            for (int r = 0; r < block.frames; ++r)
              POSECAST_RETURN_IF_ERROR(writer->AppendFrom(block, r).WithContext(depth));
          }
        }
      }
      if (writer) POSECAST_RETURN_IF_ERROR(writer->Close());
      ++report.itop_pairs;
    }
  }
  if (first.occlusion_summary) {
    POSECAST_ASSIGN_OR_RETURN(std::string summary, SummaryOf(dir, first));
    POSECAST_RETURN_IF_ERROR(
        WriteAllDurably((dir / kOcclusionSummaryFile).string(), summary, false));
    report.occlusion_summary = (fs::path(out_dir) / kOcclusionSummaryFile).string();
  }
  POSECAST_RETURN_IF_ERROR(folder.Commit(options.fsync));
  report.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return report;
}

}  // namespace posecast
