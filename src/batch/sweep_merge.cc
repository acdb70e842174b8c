#include "batch/sweep_merge.h"

#include <algorithm>
#include <filesystem>
#include <map>
#include <set>

#include <fmt/format.h>

#include "batch/results_folder.h"
#include "batch/sweep.h"
#include "batch/sweep_files.h"
#include "core/error.h"
#include "core/files.h"
#include "scenario/results.h"

namespace carbench::batch {

namespace fs = std::filesystem;
using core::Json;

namespace {

using CaseRecords = std::map<std::string, std::pair<CaseRecord, std::string>>;  // id -> record, its folder

// The input folders, checked to be sweep folders of one and the same sweep.
std::vector<ResultsFolder> loadMergeInputs(const std::vector<std::string>& dirs) {
  std::vector<ResultsFolder> inputs;
  for (const auto& d : dirs) {
    ResultsFolder f = loadResultsFolder(d);
    if (f.kind != "sweep") throw core::ConfigError(fmt::format("{}: is a {} folder, not a sweep folder", d, f.kind));
    if (!f.meta.contains("sweep_sha256") || !f.meta["sweep_sha256"].is_string() || !f.meta.contains("cases") ||
        !f.meta["cases"].is_array()) {
      throw core::ConfigError(fmt::format("{}: sweep.json has no sweep_sha256 or cases list", d));
    }
    if (!inputs.empty() && f.meta["sweep_sha256"] != inputs.front().meta["sweep_sha256"]) {
      throw core::ConfigError(fmt::format(
          "{} and {} are not of the same sweep ({} sweep_sha256 {}, {} sweep_sha256 {}); nothing was written", dirs.front(), d,
          inputs.front().name, inputs.front().meta["sweep_sha256"].get<std::string>().substr(0, 12), f.name,
          f.meta["sweep_sha256"].get<std::string>().substr(0, 12)));
    }
    inputs.push_back(std::move(f));
  }
  return inputs;
}

// What the inputs were meant to hold: id -> the case's sweep.json entry.
std::map<std::string, Json> listedCases(const std::vector<ResultsFolder>& inputs, const std::vector<std::string>& dirs) {
  std::map<std::string, Json> listed;
  for (std::size_t i = 0; i < inputs.size(); ++i) {
    for (const auto& c : inputs[i].meta["cases"]) {
      if (!c.is_object() || !c.contains("id") || !c["id"].is_string()) {
        throw core::ConfigError(fmt::format("{}: sweep.json: a case without an id", dirs[i]));
      }
      const auto [it, fresh] = listed.emplace(c["id"].get<std::string>(), c);
      if (!fresh && it->second != c) {
        throw core::ConfigError(fmt::format("{}: sweep.json lists case {} with other parameters than {}", dirs[i],
                                            it->first, dirs.front()));
      }
    }
  }
  return listed;
}

// Results, one per id; a case in two inputs must have the same result.
CaseRecords mergeRecords(const std::vector<ResultsFolder>& inputs, const std::vector<std::string>& dirs, MergeReport& report) {
  CaseRecords records;
  for (std::size_t i = 0; i < inputs.size(); ++i) {
    std::set<std::string> own;
    for (const auto& c : inputs[i].meta["cases"]) own.insert(c["id"].get<std::string>());
    for (const auto& r : inputs[i].cases) {
      if (!own.count(r.id)) {
        throw core::ConfigError(fmt::format("{}: cases.jsonl has case {}, which its sweep.json does not list", dirs[i], r.id));
      }
      const auto it = records.find(r.id);
      if (it == records.end()) {
        records.emplace(r.id, std::make_pair(r, dirs[i]));
      } else if (withoutWallClock(caseLine(it->second.first)) == withoutWallClock(caseLine(r))) {
        ++report.duplicates;
      } else {
        throw core::ConfigError(fmt::format(
            "case {} has different results in {} and {} (the same sweep run twice should agree); nothing was written", r.id,
            it->second.second, dirs[i]));
      }
    }
  }
  return records;
}

// Shards not given (none when an input is a whole sweep or nothing is missing).
std::vector<std::string> missingShards(const std::vector<ResultsFolder>& inputs, const MergeReport& report) {
  std::map<int, std::set<int>> shards;  // N -> K seen
  bool whole = false;
  for (const auto& f : inputs) {
    const Json s = f.meta.value("shard", Json());
    if (!s.is_string()) {
      whole = true;
      continue;
    }
    const Shard sh = parseShard(s.get<std::string>());
    shards[sh.count].insert(sh.index);
  }
  std::vector<std::string> missing;
  if (whole || report.listed >= report.sweep_total) return missing;
  for (const auto& [n, ks] : shards) {
    for (int k = 0; k < n; ++k) {
      if (!ks.count(k)) missing.push_back(Shard{k, n}.text());
    }
  }
  return missing;
}

// The merged sweep.json: the first input's, with every listed case and the summed timing.
Json mergedMeta(const std::vector<ResultsFolder>& inputs, const std::map<std::string, Json>& listed, const MergeReport& report) {
  Json cases = Json::array();
  for (const auto& [id, c] : listed) cases.push_back(c);
  double wall = 0.0;
  std::size_t ran = 0;
  int jobs = 0;
  for (const auto& f : inputs) {
    const Json t = f.meta.value("timing", Json());
    if (!t.is_object()) continue;
    wall += t.value("wall_s", 0.0);
    ran += t.value("cases_run", std::size_t{0});
    jobs = std::max(jobs, t.value("jobs", 0));
  }
  Json meta = inputs.front().meta;
  meta["cases"] = cases;
  meta["total"] = listed.size();
  meta["sweep_total"] = report.sweep_total;
  meta["shard"] = nullptr;
  meta["timing"] = Json{{"wall_s", wall},
                        {"cases_per_minute", wall > 0 ? static_cast<double>(ran) * 60.0 / wall : 0.0},
                        {"jobs", jobs},
                        {"cases_run", ran},
                        {"merged_from", inputs.size()}};
  return meta;
}

// Whether `out` holds the output of an earlier merge and nothing else, and is none of `dirs`.
bool holdsEarlierMerge(const std::string& out, const std::vector<std::string>& dirs) {
  if (!core::isFile((fs::path(out) / "sweep.json").string())) return false;
  std::error_code ec;
  for (const auto& d : dirs) {
    if (fs::equivalent(d, out, ec)) throw core::ConfigError(fmt::format("merge --out {}: is one of the folders merged", out));
  }
  const std::set<std::string> own{"sweep.json", "cases.jsonl", "summary.csv"};
  for (const auto& e : fs::directory_iterator(out, ec)) {
    if (!own.count(e.path().filename().string())) return false;
  }
  if (ec) return false;
  try {
    return core::loadJsonFile((fs::path(out) / "sweep.json").string()).value("shard", core::Json(0)).is_null();
  } catch (const core::ConfigError&) {
    return false;
  }
}

// cases.jsonl and summary.csv, then sweep.json (which marks the folder as a sweep).
void writeMerged(const std::string& out, const CaseRecords& records, const Json& meta) {
  std::vector<CaseRecord> rows;
  std::string lines;
  for (const auto& [id, r] : records) {
    rows.push_back(r.first);
    lines += caseLine(r.first).dump() + "\n";
  }
  std::error_code ec;
  fs::create_directories(out, ec);
  if (!core::isFolder(out)) throw core::ConfigError(fmt::format("{}: cannot create the output folder", out));
  const fs::path dir(out);
  scenario::writeFileAtomic((dir / "cases.jsonl").string(), lines);
  scenario::writeFileAtomic((dir / "summary.csv").string(), summaryCsv(rows));
  scenario::writeFileAtomic((dir / "sweep.json").string(), meta.dump(2) + "\n");
}

}  // namespace

MergeReport mergeSweepFolders(const std::vector<std::string>& dirs, const std::string& out, bool replace) {
  if (dirs.empty()) throw core::ConfigError("merge: no folders to merge");
  if (!(replace && holdsEarlierMerge(out, dirs))) checkOutputFolder(out, false);
  const std::vector<ResultsFolder> inputs = loadMergeInputs(dirs);

  MergeReport report;
  report.out = out;
  report.inputs = inputs.size();
  const Json& first = inputs.front().meta;
  report.sweep_total = first.value("sweep_total", first.value("total", std::size_t{0}));
  const std::map<std::string, Json> listed = listedCases(inputs, dirs);
  report.listed = listed.size();
  const CaseRecords records = mergeRecords(inputs, dirs, report);
  report.recorded = records.size();
  report.missing_shards = missingShards(inputs, report);
  for (const auto& [id, c] : listed) {
    if (!records.count(id)) report.missing.push_back(id);
  }
  for (const auto& [id, r] : records) report.failed += r.first.result.value("pass", false) ? 0 : 1;
  writeMerged(out, records, mergedMeta(inputs, listed, report));
  return report;
}

}  // namespace carbench::batch
