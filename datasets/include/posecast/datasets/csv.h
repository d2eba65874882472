// Reading the CSV files posecast writes and reads (joints.csv, prediction files): a header row
// whose columns are found by name, then one row per line. Cells are trimmed of spaces and a
// trailing CR; empty lines are skipped. Errors name the file, the line and the column.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

#include "posecast/core/status.h"

namespace posecast {

/// A CSV file with a header row.
struct CsvTable {
  std::string path;
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;  ///< every row has header.size() cells
  std::vector<int> lines;                      ///< 1-based line of each row

  /// Index of the column `name`, or -1.
  int Column(const std::string& name) const;
  /// Fails, naming the first one, unless every column of `names` is in the header.
  Status Require(const std::vector<std::string>& names) const;
  /// Cell (row, col) as an integer.
  StatusOr<int> Int(size_t row, int col) const;
  /// Cell (row, col) as a number; an empty cell is NaN (no value).
  StatusOr<double> Real(size_t row, int col) const;
  /// Cell (row, col) as one of the 15 ITOP joints (posecast/core/joints.h), as its index.
  StatusOr<int> Joint(size_t row, int col) const;
  /// Columns <prefix>x, <prefix>y, <prefix>z of a row; a missing column or empty cell is NaN.
  StatusOr<Eigen::Vector3d> Xyz(size_t row, const std::string& prefix) const;
};

/// Reads a CSV file; a row with another number of cells than the header is an error.
StatusOr<CsvTable> ReadCsv(const std::string& path);

}  // namespace posecast
