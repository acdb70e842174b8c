// Reading run, suite and sweep folders back.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "batch/results_folder.h"
#include "core/error.h"

namespace carbench::batch {
namespace {

namespace fs = std::filesystem;

fs::path freshDir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("carbench_rf_" + name);
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

void write(const fs::path& p, const std::string& text) { std::ofstream(p) << text; }

const char* kResult = R"({"scenario": "standard_track", "seed": 1, "metrics": {"lateral_rms_m": 0.01}, "pass": true})";

TEST(ResultsFolder, RunFolder) {
  const auto d = freshDir("run");
  write(d / "result.json", kResult);
  const auto f = loadResultsFolder(d.string());
  EXPECT_EQ(f.kind, "run");
  ASSERT_EQ(f.cases.size(), 1u);
  EXPECT_EQ(f.cases[0].id, "standard_track");
  EXPECT_EQ(f.cases[0].result["metrics"]["lateral_rms_m"], 0.01);
}

TEST(ResultsFolder, SuiteFolder) {
  const auto d = freshDir("suite");
  write(d / "suite.json", R"({"suite": "smoke", "scenarios": ["standard_track"]})");
  fs::create_directories(d / "standard_track");
  write(d / "standard_track" / "result.json", kResult);
  const auto f = loadResultsFolder(d.string());
  EXPECT_EQ(f.kind, "suite");
  EXPECT_EQ(f.name, "smoke");
  ASSERT_EQ(f.cases.size(), 1u);
  EXPECT_EQ(f.cases[0].group, "smoke");
  fs::remove_all(d / "standard_track");
  EXPECT_THROW(loadResultsFolder(d.string()), core::ConfigError);
}

TEST(ResultsFolder, SweepFolderIgnoresOnlyATrailingPartialLine) {
  const auto d = freshDir("sweep");
  write(d / "sweep.json", R"({"sweep": "lag_x_lookahead", "cases": []})");
  const std::string line1 = std::string(R"({"id": "c1", "params": {"car.motor.tau_s": 0.08}, "seed": 1, "result": )") + kResult + "}\n";
  write(d / "cases.jsonl", line1 + R"({"id": "c2", "res)");
  const auto f = loadResultsFolder(d.string());
  EXPECT_EQ(f.kind, "sweep");
  ASSERT_EQ(f.cases.size(), 1u);
  EXPECT_EQ(f.cases[0].id, "c1");
  EXPECT_EQ(f.cases[0].params["car.motor.tau_s"], 0.08);
  write(d / "cases.jsonl", std::string(R"({"id": "c2", "res)") + "\n" + line1);
  EXPECT_THROW(loadResultsFolder(d.string()), core::ConfigError) << "a broken line in the middle is an error";
}

TEST(ResultsFolder, NotAResultFolder) {
  const auto d = freshDir("empty");
  EXPECT_THROW(loadResultsFolder(d.string()), core::ConfigError);
  EXPECT_THROW(loadResultsFolder((d / "missing").string()), core::ConfigError);
}

}  // namespace
}  // namespace carbench::batch
