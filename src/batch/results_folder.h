// Reading result folders back: a run folder (result.json), a suite folder (suite.json plus one
// run folder per scenario) or a sweep folder (sweep.json plus cases.jsonl). Gating and reports
// see all three the same way, as a list of cases.
//
// Folder formats (other tools depend on them):
//   run:   DIR/result.json, DIR/trajectory.csv, DIR/config.json            (carbench run)
//   suite: DIR/suite.json {"suite", "version", "scenarios": [names]} and DIR/<scenario>/ run folders
//   sweep: DIR/sweep.json {"sweep", "sweep_sha256", "base", "version", "axes", "cases": [{"id",
//          "params", "seed"}], "total", "shard", "timing"} and DIR/cases.jsonl, one JSON object per
//          line: {"id", "params", "seed", "result": <result.json>}; DIR/summary.csv
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "core/params.h"

namespace carbench::batch {

struct CaseRecord {
  std::string id;      // run: the scenario name; suite: the scenario name; sweep: the case id
  std::string group;   // the suite's or sweep's name; a run's scenario name
  core::Json params = core::Json::object();  // sweep axis values; empty otherwise
  std::int64_t seed = 0;
  core::Json result;   // the result.json object
  std::string folder;  // the run folder with trajectory.csv and config.json, if there is one
};

struct ResultsFolder {
  std::string kind;  // "run" | "suite" | "sweep"
  std::string name;
  std::string path;
  core::Json meta = core::Json::object();  // suite.json or sweep.json
  std::vector<CaseRecord> cases;
};

// Loads any of the three; throws core::ConfigError naming the folder and the file on anything
// malformed or missing. A trailing partial line in cases.jsonl (a sweep killed mid-write) is
// ignored; a malformed line elsewhere is an error.
ResultsFolder loadResultsFolder(const std::string& dir);

// Reads cases.jsonl; returns complete records only (see above).
std::vector<CaseRecord> readCasesJsonl(const std::string& file, const std::string& group);

}  // namespace carbench::batch
