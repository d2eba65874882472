#include "posecast/estimators/score.h"

#include <hdf5.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>

namespace posecast {
namespace {

namespace fs = std::filesystem;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

std::vector<std::string> SplitCsv(const std::string& line) {
  std::vector<std::string> out;
  std::string cell;
  std::istringstream in(line);
  while (std::getline(in, cell, ',')) out.push_back(cell);
  if (!line.empty() && line.back() == ',') out.emplace_back();
  for (std::string& c : out) {
    while (!c.empty() && (c.back() == '\r' || c.back() == ' ')) c.pop_back();
    while (!c.empty() && c.front() == ' ') c.erase(0, 1);
  }
  return out;
}

// a CSV with a header row, columns looked up by name
struct Csv {
  std::string path;
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
  std::vector<int> lines;

  int Column(const std::string& name) const {
    auto it = std::find(header.begin(), header.end(), name);
    return it == header.end() ? -1 : static_cast<int>(it - header.begin());
  }
};

StatusOr<Csv> ReadCsv(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return NotFoundError(path + ": cannot open");
  Csv csv;
  csv.path = path;
  std::string line;
  int n = 0;
  while (std::getline(in, line)) {
    ++n;
    if (line.empty() || line == "\r") continue;
    if (csv.header.empty()) {
      csv.header = SplitCsv(line);
      continue;
    }
    csv.rows.push_back(SplitCsv(line));
    csv.lines.push_back(n);
    if (csv.rows.back().size() != csv.header.size()) {
      return InvalidArgumentError(path + ":" + std::to_string(n) + ": expected " +
                                  std::to_string(csv.header.size()) + " columns, found " +
                                  std::to_string(csv.rows.back().size()));
    }
  }
  if (csv.header.empty()) return InvalidArgumentError(path + ": empty file, expected a header row");
  return csv;
}

Status Require(const Csv& csv, const std::vector<std::string>& names) {
  for (const std::string& n : names)
    if (csv.Column(n) < 0)
      return InvalidArgumentError(csv.path + ":1: missing column '" + n + "' in the header");
  return Status::Ok();
}

StatusOr<int> ParseInt(const Csv& csv, size_t r, int col) {
  const std::string& s = csv.rows[r][col];
  char* end = nullptr;
  const long v = std::strtol(s.c_str(), &end, 10);
  if (s.empty() || *end != '\0')
    return InvalidArgumentError(csv.path + ":" + std::to_string(csv.lines[r]) + ": column '" +
                                csv.header[col] + "': expected an integer, got '" + s + "'");
  return static_cast<int>(v);
}

// empty -> NaN (no value); anything else must be a number
StatusOr<double> ParseReal(const Csv& csv, size_t r, int col) {
  const std::string& s = csv.rows[r][col];
  if (s.empty()) return kNaN;
  char* end = nullptr;
  const double v = std::strtod(s.c_str(), &end);
  if (*end != '\0')
    return InvalidArgumentError(csv.path + ":" + std::to_string(csv.lines[r]) + ": column '" +
                                csv.header[col] + "': expected a number, got '" + s + "'");
  return v;
}

StatusOr<int> ParseJoint(const Csv& csv, size_t r, int col) {
  auto j = JointFromName(csv.rows[r][col]);
  if (!j)
    return InvalidArgumentError(csv.path + ":" + std::to_string(csv.lines[r]) +
                                ": unknown joint '" + csv.rows[r][col] + "' (expected one of the " +
                                "15 ITOP joints, e.g. 'head', 'left_wrist')");
  return static_cast<int>(*j);
}

StatusOr<Eigen::Vector3d> ParseXyz(const Csv& csv, size_t r, const std::string& prefix) {
  Eigen::Vector3d p;
  const char* axes[3] = {"x", "y", "z"};
  for (int k = 0; k < 3; ++k) {
    const int col = csv.Column(prefix + axes[k]);
    if (col < 0) {
      p[k] = kNaN;
      continue;
    }
    POSECAST_ASSIGN_OR_RETURN(p[k], ParseReal(csv, r, col));
  }
  return p;
}

StatusOr<TruthSequence> LoadTruthSequence(const fs::path& dir) {
  TruthSequence t;
  t.name = dir.filename().string();
  if (t.name.empty()) t.name = dir.parent_path().filename().string();
  t.path = (dir / "joints.csv").string();
  POSECAST_ASSIGN_OR_RETURN(Csv csv, ReadCsv(t.path));
  POSECAST_RETURN_IF_ERROR(Require(csv, {"frame", "joint", "world_x", "world_y", "world_z"}));
  const int fcol = csv.Column("frame"), jcol = csv.Column("joint");
  std::map<int, size_t> slot;
  std::map<std::pair<int, int>, int> seen;
  Pose15 nan_pose;
  for (auto& j : nan_pose) j.setConstant(kNaN);
  for (size_t r = 0; r < csv.rows.size(); ++r) {
    POSECAST_ASSIGN_OR_RETURN(int frame, ParseInt(csv, r, fcol));
    POSECAST_ASSIGN_OR_RETURN(int joint, ParseJoint(csv, r, jcol));
    if (!seen.emplace(std::make_pair(frame, joint), csv.lines[r]).second)
      return InvalidArgumentError(t.path + ":" + std::to_string(csv.lines[r]) + ": frame " +
                                  std::to_string(frame) + " joint '" + csv.rows[r][jcol] +
                                  "' appears twice");
    auto [it, added] = slot.emplace(frame, t.frames.size());
    if (added) {
      t.frames.push_back(frame);
      t.world.push_back(nan_pose);
      t.camera.push_back(nan_pose);
    }
    POSECAST_ASSIGN_OR_RETURN(t.world[it->second][joint], ParseXyz(csv, r, "world_"));
    POSECAST_ASSIGN_OR_RETURN(t.camera[it->second][joint], ParseXyz(csv, r, "camera_"));
  }
  if (t.frames.empty()) return InvalidArgumentError(t.path + ": no frames");
  // frames ascending
  std::vector<size_t> order(t.frames.size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::sort(order.begin(), order.end(), [&](size_t a, size_t b) { return t.frames[a] < t.frames[b]; });
  TruthSequence s;
  s.name = t.name;
  s.path = t.path;
  for (size_t i : order) {
    s.frames.push_back(t.frames[i]);
    s.world.push_back(t.world[i]);
    s.camera.push_back(t.camera[i]);
    std::array<bool, kJointCount> wv, cv;
    for (int j = 0; j < kJointCount; ++j) {
      wv[j] = t.world[i][j].allFinite();
      cv[j] = t.camera[i][j].allFinite();
    }
    s.world_valid.push_back(wv);
    s.camera_valid.push_back(cv);
  }
  return s;
}

bool IsHdf5(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  char sig[8] = {0};
  in.read(sig, 8);
  return in.gcount() == 8 && std::string(sig, 8) == std::string("\x89HDF\r\n\x1a\n", 8);
}

StatusOr<std::vector<Pose15>> ReadItopRows(const std::string& path) {
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);  // errors come back as statuses, not printouts
  const hid_t file = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  if (file < 0) return InvalidArgumentError(path + ": HDF5 cannot open the file");
  std::vector<Pose15> rows;
  Status status;
  const hid_t ds = H5Dopen2(file, "real_world_coordinates", H5P_DEFAULT);
  if (ds < 0) {
    status = InvalidArgumentError(path + ": no dataset 'real_world_coordinates' (ITOP labels)");
  } else {
    const hid_t space = H5Dget_space(ds);
    hsize_t dims[3] = {0, 0, 0};
    const int rank = H5Sget_simple_extent_ndims(space);
    if (rank != 3 || H5Sget_simple_extent_dims(space, dims, nullptr) != 3 || dims[1] != 15 ||
        dims[2] != 3) {
      status = InvalidArgumentError(path + ": 'real_world_coordinates' must be N x 15 x 3, got " +
                                    (rank == 3 ? std::to_string(dims[0]) + " x " +
                                                     std::to_string(dims[1]) + " x " +
                                                     std::to_string(dims[2])
                                               : "rank " + std::to_string(rank)));
    } else {
      std::vector<float> v(dims[0] * 45);
      if (dims[0] > 0 &&
          H5Dread(ds, H5T_NATIVE_FLOAT, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data()) < 0) {
        status = InvalidArgumentError(path + ": cannot read 'real_world_coordinates' as float");
      } else {
        rows.resize(dims[0]);
        for (size_t r = 0; r < rows.size(); ++r)
          for (int j = 0; j < kJointCount; ++j)
            for (int k = 0; k < 3; ++k) rows[r][j][k] = v[r * 45 + j * 3 + k];
      }
    }
    H5Sclose(space);
    H5Dclose(ds);
  }
  H5Fclose(file);
  if (!status.ok()) return status;
  return rows;
}

std::string Listed(const std::vector<std::string>& items) {
  std::string s;
  for (size_t i = 0; i < items.size() && i < 5; ++i) s += (i ? ", " : "") + items[i];
  if (items.size() > 5) s += " and " + std::to_string(items.size() - 5) + " more";
  return s;
}

}  // namespace

StatusOr<std::vector<TruthSequence>> LoadTruth(const std::string& dir) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return NotFoundError(dir + ": not a folder");
  if (fs::exists(fs::path(dir) / "joints.csv", ec)) {
    POSECAST_ASSIGN_OR_RETURN(TruthSequence s, LoadTruthSequence(fs::path(dir)));
    return std::vector<TruthSequence>{std::move(s)};
  }
  std::vector<fs::path> subdirs;
  for (const auto& e : fs::directory_iterator(dir, ec))
    if (e.is_directory() && fs::exists(e.path() / "joints.csv")) subdirs.push_back(e.path());
  if (subdirs.empty())
    return NotFoundError(dir + ": no joints.csv in the folder or in any sub-folder");
  std::sort(subdirs.begin(), subdirs.end());
  std::vector<TruthSequence> out;
  for (const fs::path& p : subdirs) {
    POSECAST_ASSIGN_OR_RETURN(TruthSequence s, LoadTruthSequence(p));
    out.push_back(std::move(s));
  }
  return out;
}

StatusOr<Predictions> LoadPredictions(const std::string& path) {
  Predictions p;
  p.path = path;
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) return NotFoundError(path + ": no such file");
  if (IsHdf5(path)) {
    p.itop = true;
    POSECAST_ASSIGN_OR_RETURN(p.rows, ReadItopRows(path));
    return p;
  }
  POSECAST_ASSIGN_OR_RETURN(Csv csv, ReadCsv(path));
  POSECAST_RETURN_IF_ERROR(Require(csv, {"frame", "joint", "world_x", "world_y", "world_z"}));
  const int fcol = csv.Column("frame"), jcol = csv.Column("joint"), scol = csv.Column("sequence");
  for (size_t r = 0; r < csv.rows.size(); ++r) {
    POSECAST_ASSIGN_OR_RETURN(int frame, ParseInt(csv, r, fcol));
    POSECAST_ASSIGN_OR_RETURN(int joint, ParseJoint(csv, r, jcol));
    POSECAST_ASSIGN_OR_RETURN(Eigen::Vector3d xyz, ParseXyz(csv, r, "world_"));
    const std::string where = path + ":" + std::to_string(csv.lines[r]);
    if (!xyz.allFinite())
      return InvalidArgumentError(where + ": world_x/y/z must be finite numbers");
    auto& entry = p.csv[{scol >= 0 ? csv.rows[r][scol] : std::string(), frame}];
    if (entry.second[joint])
      return InvalidArgumentError(where + ": frame " + std::to_string(frame) + " joint '" +
                                  csv.rows[r][jcol] + "' appears twice");
    entry.first[joint] = xyz;
    entry.second[joint] = true;
  }
  if (p.csv.empty()) return InvalidArgumentError(path + ": no prediction rows");
  return p;
}

StatusOr<std::vector<ScoredFrame>> MatchPredictions(const std::vector<TruthSequence>& truth,
                                                    const Predictions& pred) {
  std::vector<ScoredFrame> out;
  std::vector<std::string> missing;
  if (pred.itop) {
    size_t total = 0;
    for (const TruthSequence& s : truth) total += s.frames.size();
    if (pred.rows.size() != total)
      return InvalidArgumentError(pred.path + ": " + std::to_string(pred.rows.size()) +
                                  " rows in real_world_coordinates, the truth has " +
                                  std::to_string(total) + " frames");
    size_t r = 0;
    for (const TruthSequence& s : truth)
      for (size_t i = 0; i < s.frames.size(); ++i, ++r) {
        ScoredFrame f;
        f.sequence = s.name;
        f.frame = s.frames[i];
        f.truth_valid = s.camera_valid[i];
        for (int j = 0; j < kJointCount; ++j) {
          // ITOP's y points up, posecast's camera y down
          f.truth[j] = s.camera[i][j].cwiseProduct(Eigen::Vector3d(1, -1, 1));
          f.estimate[j] = pred.rows[r][j];
          if (f.truth_valid[j] && !f.estimate[j].allFinite())
            return InvalidArgumentError(pred.path + ": row " + std::to_string(r) + " joint '" +
                                        std::string(kJointNames[j]) + "' is not finite");
        }
        out.push_back(std::move(f));
      }
    return out;
  }
  bool has_sequence = false;
  for (const auto& [key, value] : pred.csv) has_sequence |= !key.first.empty();
  if (!has_sequence && truth.size() > 1)
    return InvalidArgumentError(pred.path + ": no 'sequence' column, but the truth holds " +
                                std::to_string(truth.size()) + " sequences");
  size_t matched = 0;
  for (const TruthSequence& s : truth) {
    const std::string key = has_sequence ? s.name : std::string();
    for (size_t i = 0; i < s.frames.size(); ++i) {
      ScoredFrame f;
      f.sequence = s.name;
      f.frame = s.frames[i];
      f.truth = s.world[i];
      f.truth_valid = s.world_valid[i];
      auto it = pred.csv.find({key, s.frames[i]});
      const bool any_truth =
          std::find(f.truth_valid.begin(), f.truth_valid.end(), true) != f.truth_valid.end();
      if (it == pred.csv.end()) {
        if (any_truth) missing.push_back(s.name + " frame " + std::to_string(s.frames[i]));
        continue;
      }
      ++matched;
      for (int j = 0; j < kJointCount; ++j) {
        if (it->second.second[j]) {
          f.estimate[j] = it->second.first[j];
        } else {
          f.estimate[j].setConstant(kNaN);
          if (f.truth_valid[j])
            missing.push_back(s.name + " frame " + std::to_string(s.frames[i]) + " joint '" +
                              std::string(kJointNames[j]) + "'");
        }
      }
      out.push_back(std::move(f));
    }
  }
  if (!missing.empty())
    return InvalidArgumentError(pred.path + ": missing predictions for " +
                                std::to_string(missing.size()) + " item(s): " + Listed(missing));
  if (matched != pred.csv.size()) {
    std::vector<std::string> extra;
    for (const auto& [key, value] : pred.csv) {
      bool found = false;
      for (const TruthSequence& s : truth)
        if ((!has_sequence || s.name == key.first) &&
            std::binary_search(s.frames.begin(), s.frames.end(), key.second))
          found = true;
      if (!found)
        extra.push_back((key.first.empty() ? "" : key.first + " ") + "frame " +
                        std::to_string(key.second));
    }
    return InvalidArgumentError(pred.path + ": predictions for frames the truth does not have: " +
                                Listed(extra));
  }
  return out;
}

StatusOr<PoseErrorReport> ScorePredictions(const std::string& truth_dir,
                                           const std::string& predictions_path) {
  POSECAST_ASSIGN_OR_RETURN(auto truth, LoadTruth(truth_dir));
  POSECAST_ASSIGN_OR_RETURN(Predictions pred, LoadPredictions(predictions_path));
  POSECAST_ASSIGN_OR_RETURN(auto frames, MatchPredictions(truth, pred));
  return EvaluatePoses(frames);
}

}  // namespace posecast
