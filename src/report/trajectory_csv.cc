#include "report/trajectory_csv.h"

#include <cerrno>
#include <cstdlib>
#include <fstream>

#include <fmt/format.h>

#include "core/error.h"

namespace carbench::report {

namespace {

std::vector<std::string> splitCsv(const std::string& line) {
  std::vector<std::string> out;
  std::string field;
  for (char c : line) {
    if (c == ',') {
      out.push_back(field);
      field.clear();
    } else if (c != '\r') {
      field += c;
    }
  }
  out.push_back(field);
  return out;
}

}  // namespace

const std::vector<double>& TrajectoryTable::column(const std::string& name) const {
  auto it = values.find(name);
  if (it == values.end()) throw core::ConfigError(fmt::format("{}: no column '{}'", source, name));
  return it->second;
}

TrajectoryTable readTrajectoryCsv(const std::string& file) {
  std::ifstream in(file);
  if (!in) throw core::ConfigError(fmt::format("{}: cannot open", file));
  TrajectoryTable t;
  t.source = file;
  std::string line;
  if (!std::getline(in, line) || line.empty()) throw core::ConfigError(fmt::format("{}: empty file (no header)", file));
  t.columns = splitCsv(line);
  std::vector<std::vector<double>*> cols;
  for (const auto& c : t.columns) {
    if (c.empty() || t.values.count(c) > 0) throw core::ConfigError(fmt::format("{}:1: empty or repeated column name '{}'", file, c));
    cols.push_back(&t.values[c]);
  }
  std::size_t line_no = 1;
  while (std::getline(in, line)) {
    ++line_no;
    if (line.empty() || line == "\r") continue;
    const auto fields = splitCsv(line);
    if (fields.size() != cols.size()) {
      throw core::ConfigError(fmt::format("{}:{}: {} fields, the header has {}", file, line_no, fields.size(), cols.size()));
    }
    for (std::size_t i = 0; i < fields.size(); ++i) {
      const char* begin = fields[i].c_str();
      char* end = nullptr;
      errno = 0;
      const double v = std::strtod(begin, &end);
      if (end == begin || *end != '\0') {
        throw core::ConfigError(fmt::format("{}:{}: column {}: '{}' is not a number", file, line_no, t.columns[i], fields[i]));
      }
      cols[i]->push_back(v);
    }
    ++t.rows;
  }
  return t;
}

}  // namespace carbench::report
