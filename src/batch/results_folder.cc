#include "batch/results_folder.h"

#include <filesystem>
#include <fstream>

#include <fmt/format.h>

#include "core/error.h"
#include "core/files.h"

namespace carbench::batch {

namespace fs = std::filesystem;
using core::Json;

namespace {

CaseRecord runRecord(const fs::path& dir, const std::string& group) {
  const Json result = core::loadJsonFile((dir / "result.json").string());
  if (!result.is_object() || !result.contains("scenario") || !result.contains("metrics")) {
    throw core::ConfigError(fmt::format("{}: not a carbench result (no scenario/metrics)", (dir / "result.json").string()));
  }
  CaseRecord r;
  r.id = result["scenario"].get<std::string>();
  r.group = group.empty() ? r.id : group;
  r.seed = result.value("seed", std::int64_t{0});
  r.result = result;
  r.folder = dir.string();
  return r;
}

}  // namespace

std::vector<CaseRecord> readCasesJsonl(const std::string& file, const std::string& group) {
  std::vector<CaseRecord> out;
  std::ifstream in(file);
  if (!in) throw core::ConfigError(fmt::format("{}: cannot open", file));
  std::string line;
  std::vector<std::string> lines;
  while (std::getline(in, line)) lines.push_back(line);
  // A line without its newline at the very end was being written when the sweep stopped.
  in.clear();
  in.seekg(0, std::ios::end);
  bool ends_with_newline = true;
  if (in.tellg() > 0) {
    in.seekg(-1, std::ios::end);
    char c = 0;
    in.get(c);
    ends_with_newline = c == '\n';
  }
  for (std::size_t i = 0; i < lines.size(); ++i) {
    if (lines[i].empty()) continue;
    Json j;
    try {
      j = Json::parse(lines[i]);
    } catch (const Json::parse_error& e) {
      if (i + 1 == lines.size() && !ends_with_newline) break;  // partial last line
      throw core::ConfigError(fmt::format("{}:{}: malformed case line: {}", file, i + 1, e.what()));
    }
    if (!j.is_object() || !j.contains("id") || !j.contains("result")) {
      throw core::ConfigError(fmt::format("{}:{}: a case line needs \"id\" and \"result\"", file, i + 1));
    }
    CaseRecord r;
    r.id = j["id"].get<std::string>();
    r.group = group;
    r.params = j.value("params", Json::object());
    r.seed = j.value("seed", std::int64_t{0});
    r.result = j["result"];
    out.push_back(std::move(r));
  }
  return out;
}

ResultsFolder loadResultsFolder(const std::string& dir) {
  const fs::path p(dir);
  if (!core::isFolder(p)) throw core::ConfigError(fmt::format("{}: no such folder", dir));
  ResultsFolder f;
  f.path = dir;
  if (core::isFile(p / "sweep.json")) {
    f.kind = "sweep";
    f.meta = core::loadJsonFile((p / "sweep.json").string());
    f.name = f.meta.value("sweep", p.filename().string());
    if (core::isFile(p / "cases.jsonl")) f.cases = readCasesJsonl((p / "cases.jsonl").string(), f.name);
    return f;
  }
  if (core::isFile(p / "suite.json")) {
    f.kind = "suite";
    f.meta = core::loadJsonFile((p / "suite.json").string());
    f.name = f.meta.value("suite", p.filename().string());
    if (!f.meta.contains("scenarios") || !f.meta["scenarios"].is_array()) {
      throw core::ConfigError(fmt::format("{}: suite.json has no scenarios list", dir));
    }
    for (const auto& s : f.meta["scenarios"]) {
      const fs::path sub = p / s.get<std::string>();
      if (!core::isFile(sub / "result.json")) {
        throw core::ConfigError(fmt::format("{}: scenario {} has no result.json", dir, s.get<std::string>()));
      }
      f.cases.push_back(runRecord(sub, f.name));
    }
    return f;
  }
  if (core::isFile(p / "result.json")) {
    f.kind = "run";
    f.cases.push_back(runRecord(p, ""));
    f.name = f.cases.front().id;
    return f;
  }
  throw core::ConfigError(fmt::format("{}: not a result folder (no result.json, suite.json or sweep.json)", dir));
}

}  // namespace carbench::batch
