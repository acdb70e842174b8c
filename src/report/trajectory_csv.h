// Reading a run's trajectory.csv back (columns t, truth_x, truth_y, truth_yaw, est_x, est_y,
// est_yaw, ref_x, ref_y, ref_yaw, cmd_v, cmd_omega, lateral_error, yaw_error; see
// scenario/results.cc). Columns are found by their header names, so added columns do no harm.
#pragma once

#include <cstddef>
#include <map>
#include <string>
#include <vector>

namespace carbench::report {

struct TrajectoryTable {
  std::vector<std::string> columns;  // header order
  std::map<std::string, std::vector<double>> values;
  std::size_t rows = 0;

  bool has(const std::string& column) const { return values.count(column) > 0; }
  // The column's values; throws core::ConfigError naming `source` when it is missing.
  const std::vector<double>& column(const std::string& name) const;
  std::string source;
};

// Throws core::ConfigError naming the file and line on a missing file, an empty file, a row
// with the wrong number of fields or a field that is not a number ("nan"/"inf" are accepted).
TrajectoryTable readTrajectoryCsv(const std::string& file);

}  // namespace carbench::report
