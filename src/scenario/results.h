// The files of one run: result.json, trajectory.csv and config.json, each written to a
// temporary name and renamed, so an interrupted run never leaves a half file that looks whole.
#pragma once

#include <optional>
#include <string>

#include "core/files.h"
#include "core/params.h"
#include "scenario/runner.h"
#include "scenario/scenario.h"

namespace carbench::scenario {

// The version recorded in result.json (a run is a function of scenario, seed and version): the
// CMake project version ("0.1.0"), and the git commit the program was built from
// ("25d3834e1f0a", "...-dirty" with uncommitted changes, "unknown" outside a git checkout),
// refreshed at every build (cmake/write_commit.cmake). Together they identify the code.
const char* version();
const char* commitId();
// "0.1.0 (commit 25d3834e1f0a)", for --version and reports.
std::string versionText();

// SHA-256 of `text`, lowercase hex.
std::string sha256Hex(const std::string& text);

// result.json as JSON (keys other tools depend on: scenario, seed, version, config_sha256,
// status, reason, sim_time_s, wall_time_s, real_time_factor, metrics, criteria, pass).
core::Json resultJson(const Scenario& scenario, const RunResult& result);

// The run status a result.json records under "status" (runStatusName's words); nullopt when the
// key is absent or holds something else. Each reader says what a missing status means to it.
std::optional<RunStatus> runStatusOf(const core::Json& result);

// Writes the three files into `dir` (created if needed).
void writeRunFolder(const std::string& dir, const Scenario& scenario, const RunResult& result);

// Writes DIR/suite.json ({"suite", "version", "scenarios": [names]}), which marks DIR as a suite
// folder whose scenarios are in DIR/<name>/.
void writeSuiteFile(const std::string& dir, const std::string& suite, const std::vector<std::string>& scenarios);

using core::writeFileAtomic;  // core/files.h

}  // namespace carbench::scenario
