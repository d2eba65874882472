#include "posecast/experiments/score.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>

#include "posecast/datasets/csv.h"
#include "posecast/datasets/itop_reader.h"

namespace posecast {
namespace {

namespace fs = std::filesystem;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

std::string Listed(const std::vector<std::string>& items) {
  std::string s;
  for (size_t i = 0; i < items.size() && i < 5; ++i) s += (i ? ", " : "") + items[i];
  if (items.size() > 5) s += " and " + std::to_string(items.size() - 5) + " more";
  return s;
}

}  // namespace

StatusOr<Predictions> LoadPredictions(const std::string& path) {
  Predictions p;
  p.path = path;
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) return NotFoundError(path + ": no such file");
  if (IsHdf5File(path)) {
    p.itop = true;
    POSECAST_ASSIGN_OR_RETURN(std::vector<JointPositions15> rows, ReadItopJointRows(path));
    p.rows.assign(rows.begin(), rows.end());
    return p;
  }
  POSECAST_ASSIGN_OR_RETURN(CsvTable csv, ReadCsv(path));
  POSECAST_RETURN_IF_ERROR(csv.Require({"frame", "joint", "world_x", "world_y", "world_z"}));
  const int fcol = csv.Column("frame"), jcol = csv.Column("joint"), scol = csv.Column("sequence");
  const int status_col = csv.Column("status");
  for (size_t r = 0; r < csv.rows.size(); ++r) {
    POSECAST_ASSIGN_OR_RETURN(int frame, csv.Int(r, fcol));
    POSECAST_ASSIGN_OR_RETURN(int joint, csv.Joint(r, jcol));
    const std::string where = path + ":" + std::to_string(csv.lines[r]);
    const std::pair<std::string, int> key(scol >= 0 ? csv.rows[r][scol] : std::string(), frame);
    const std::string status = status_col >= 0 ? csv.rows[r][status_col] : "ok";
    if (status != "ok" && status != "no_person" && status != "error")
      return InvalidArgumentError(
          where + ": column 'status': expected ok, no_person or error, got '" + status + "'");
    const bool given = p.csv.count(key) > 0;
    if (status != "ok") {
      if (given)
        return InvalidArgumentError(where + ": frame " + std::to_string(frame) +
                                    " has joints with status ok and rows with status " + status);
      p.unestimated.insert(key);
      continue;
    }
    if (p.unestimated.count(key))
      return InvalidArgumentError(where + ": frame " + std::to_string(frame) +
                                  " was marked not estimated on an earlier row");
    POSECAST_ASSIGN_OR_RETURN(Eigen::Vector3d xyz, csv.Xyz(r, "world_"));
    if (!xyz.allFinite())
      return InvalidArgumentError(where + ": world_x/y/z must be finite numbers");
    auto& entry = p.csv[{scol >= 0 ? csv.rows[r][scol] : std::string(), frame}];
    if (entry.second[joint])
      return InvalidArgumentError(where + ": frame " + std::to_string(frame) + " joint '" +
                                  csv.rows[r][jcol] + "' appears twice");
    entry.first[joint] = xyz;
    entry.second[joint] = true;
  }
  if (p.csv.empty() && p.unestimated.empty())
    return InvalidArgumentError(path + ": no prediction rows");
  return p;
}

StatusOr<std::vector<ScoredFrame>> MatchPredictions(const Dataset& dataset,
                                                    const Predictions& pred) {
  const std::vector<DatasetSequence>& truth = dataset.sequences();
  std::vector<ScoredFrame> out;
  std::vector<std::string> missing;
  if (pred.itop) {
    size_t total = 0;
    for (const DatasetSequence& s : truth) total += s.frames.size();
    if (pred.rows.size() != total)
      return InvalidArgumentError(pred.path + ": " + std::to_string(pred.rows.size()) +
                                  " rows in real_world_coordinates, the truth has " +
                                  std::to_string(total) + " frames");
    size_t r = 0;
    for (const DatasetSequence& s : truth)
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
        // an ITOP file's joint 8 is ITOP's torso: the truth's is made the same point
        constexpr int kNeck = static_cast<int>(Joint::kNeck);
        f.truth[kItopTorsoIndex] = ItopTorso(f.truth[kNeck], f.truth[kItopTorsoIndex]);
        f.truth_valid[kItopTorsoIndex] = f.truth_valid[kNeck] && f.truth_valid[kItopTorsoIndex];
        out.push_back(std::move(f));
      }
    return out;
  }
  bool has_sequence = false;
  for (const auto& [key, value] : pred.csv) has_sequence |= !key.first.empty();
  for (const auto& key : pred.unestimated) has_sequence |= !key.first.empty();
  if (!has_sequence && truth.size() > 1)
    return InvalidArgumentError(pred.path + ": no 'sequence' column, but the truth holds " +
                                std::to_string(truth.size()) + " sequences");
  size_t matched = 0, unestimated = 0;
  for (const DatasetSequence& s : truth) {
    const std::string key = has_sequence ? s.name : std::string();
    for (size_t i = 0; i < s.frames.size(); ++i) {
      ScoredFrame f;
      f.sequence = s.name;
      f.frame = s.frames[i];
      f.truth = s.world[i];
      f.truth_valid = s.world_valid[i];
      if (pred.unestimated.count({key, s.frames[i]})) {
        f.estimated = false;
        ++unestimated;
        out.push_back(std::move(f));
        continue;
      }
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
  if (matched != pred.csv.size() || unestimated != pred.unestimated.size()) {
    std::vector<std::string> extra;
    std::vector<std::pair<std::string, int>> keys(pred.unestimated.begin(), pred.unestimated.end());
    for (const auto& [key, value] : pred.csv) keys.push_back(key);
    for (const auto& key : keys) {
      bool found = false;
      for (const DatasetSequence& s : truth)
        if ((!has_sequence || s.name == key.first) &&
            std::binary_search(s.frames.begin(), s.frames.end(), key.second))
          found = true;
      if (!found)
        extra.push_back((key.first.empty() ? "" : key.first + " ") + "frame " +
                        std::to_string(key.second));
    }
    return InvalidArgumentError(
        pred.path + ": predictions for frames the truth does not have: " + Listed(extra));
  }
  return out;
}

StatusOr<PoseErrorReport> ScorePredictions(const std::string& truth_dir,
                                           const std::string& predictions_path) {
  POSECAST_ASSIGN_OR_RETURN(Dataset truth, Dataset::Open(truth_dir));
  POSECAST_ASSIGN_OR_RETURN(Predictions pred, LoadPredictions(predictions_path));
  POSECAST_ASSIGN_OR_RETURN(auto frames, MatchPredictions(truth, pred));
  POSECAST_ASSIGN_OR_RETURN(PoseErrorReport report, EvaluatePoses(frames));
  // ITOP predictions are compared at ITOP's torso, not posecast's hip centre
  if (pred.itop) report.joint_labels[kItopTorsoIndex] = "torso (ITOP)";
  return report;
}

}  // namespace posecast
