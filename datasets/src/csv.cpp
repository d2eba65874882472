#include "posecast/datasets/csv.h"

#include <algorithm>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <sstream>

#include "posecast/core/file_read.h"
#include "posecast/core/joints.h"

namespace posecast {
namespace {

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

}  // namespace

int CsvTable::Column(const std::string& name) const {
  auto it = std::find(header.begin(), header.end(), name);
  return it == header.end() ? -1 : static_cast<int>(it - header.begin());
}

Status CsvTable::Require(const std::vector<std::string>& names) const {
  for (const std::string& n : names)
    if (Column(n) < 0)
      return InvalidArgumentError(path + ":1: missing column '" + n + "' in the header");
  return Status::Ok();
}

StatusOr<int> CsvTable::Int(size_t r, int col) const {
  const std::string& s = rows[r][col];
  char* end = nullptr;
  const long v = std::strtol(s.c_str(), &end, 10);
  if (s.empty() || *end != '\0')
    return InvalidArgumentError(path + ":" + std::to_string(lines[r]) + ": column '" + header[col] +
                                "': expected an integer, got '" + s + "'");
  return static_cast<int>(v);
}

StatusOr<double> CsvTable::Real(size_t r, int col) const {
  const std::string& s = rows[r][col];
  if (s.empty()) return kNaN;
  char* end = nullptr;
  const double v = std::strtod(s.c_str(), &end);
  if (*end != '\0')
    return InvalidArgumentError(path + ":" + std::to_string(lines[r]) + ": column '" + header[col] +
                                "': expected a number, got '" + s + "'");
  return v;
}

StatusOr<int> CsvTable::Joint(size_t r, int col) const {
  auto j = JointFromName(rows[r][col]);
  if (!j)
    return InvalidArgumentError(path + ":" + std::to_string(lines[r]) + ": unknown joint '" +
                                rows[r][col] + "' (expected one of the " +
                                "15 ITOP joints, e.g. 'head', 'left_wrist')");
  return static_cast<int>(*j);
}

StatusOr<Eigen::Vector3d> CsvTable::Xyz(size_t r, const std::string& prefix) const {
  Eigen::Vector3d p;
  const char* axes[3] = {"x", "y", "z"};
  for (int k = 0; k < 3; ++k) {
    const int col = Column(prefix + axes[k]);
    if (col < 0) {
      p[k] = kNaN;
      continue;
    }
    POSECAST_ASSIGN_OR_RETURN(p[k], Real(r, col));
  }
  return p;
}

StatusOr<CsvTable> ReadCsv(const std::string& path) {
  // joints and predictions of a few million frames fit in 1 GiB
  constexpr uint64_t kMaxCsvBytes = uint64_t{1} << 30;
  POSECAST_ASSIGN_OR_RETURN(const std::string text, ReadInputFile(path, kMaxCsvBytes, "CSV"));
  std::istringstream in(text);
  CsvTable csv;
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

}  // namespace posecast
