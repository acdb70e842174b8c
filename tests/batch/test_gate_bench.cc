// `carbench bench`: merging Google Benchmark JSON, ratios against an older run, Markdown and
// HTML tables. Canned JSON; the programs themselves are not run here.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "batch/bench_report.h"
#include "core/error.h"
#include "scenario/results.h"
#include "support/config_error.h"

namespace carbench::batch {
namespace {

namespace fs = std::filesystem;
using core::Json;

Json entry(const std::string& name, double cpu_time, const std::string& unit, double items_per_second) {
  Json e = {{"name", name},         {"run_name", name}, {"run_type", "iteration"}, {"repetitions", 1},
            {"repetition_index", 0}, {"threads", 1},    {"iterations", 1000},      {"real_time", cpu_time * 1.01},
            {"cpu_time", cpu_time},  {"time_unit", unit}};
  if (items_per_second > 0) e["items_per_second"] = items_per_second;
  return e;
}

Json simRun(double step_ips, double lidar_us) {
  Json lidar = entry("BM_LidarScan/0", lidar_us, "us", 0);
  return {{"context", {{"host_name", "test"}, {"num_cpus", 2}}},
          {"benchmarks", Json::array({entry("BM_PhysicsStep/0", 1e6 / step_ips, "us", step_ips), lidar})}};
}

Json scenarioRun(double rtf) {
  Json e = entry("BM_StandardTrack/pure_pursuit", 1000.0 / rtf, "ms", 40.0 * rtf);
  e["sim_s_per_wall_s"] = rtf;
  e["lateral_rms_m"] = 0.012;
  e["label"] = "pure_pursuit";
  return {{"context", Json::object()}, {"benchmarks", Json::array({e})}};
}

TEST(BenchReport, MergesProgramsAndFindsCounters) {
  const Json m = mergeBenchmarks({{"bench_sim", simRun(90000, 50)}, {"bench_scenario", scenarioRun(30)}});
  EXPECT_EQ(m["carbench_commit"], scenario::commitId());
  ASSERT_EQ(m["programs"].size(), 2u);
  EXPECT_EQ(m["programs"][0]["name"], "bench_sim");
  EXPECT_EQ(m["programs"][0]["context"]["host_name"], "test");
  ASSERT_EQ(m["benchmarks"].size(), 3u);
  EXPECT_EQ(m["benchmarks"][0]["program"], "bench_sim");
  EXPECT_EQ(m["benchmarks"][2]["program"], "bench_scenario");
  const auto counters = benchCounters(m["benchmarks"][2]);
  ASSERT_EQ(counters.size(), 2u);
  EXPECT_EQ(counters[0].first, "lateral_rms_m");
  EXPECT_EQ(counters[1].first, "sim_s_per_wall_s");
  EXPECT_TRUE(benchCounters(m["benchmarks"][0]).empty());
}

TEST(BenchReport, CompareGivesRatiosNotTimes) {
  Json now = mergeBenchmarks({{"bench_sim", simRun(100000, 40)}, {"bench_scenario", scenarioRun(30)}});
  const Json old = mergeBenchmarks({{"bench_sim", simRun(80000, 50)}});
  compareBenchmarks(now, old, "old/bench.json");
  const auto& b = now["benchmarks"];
  EXPECT_DOUBLE_EQ(b[0]["ratio"].get<double>(), 100000.0 / 80000.0);  // new/old items per second
  EXPECT_EQ(b[0]["ratio_basis"], "items_per_second");
  EXPECT_DOUBLE_EQ(b[1]["ratio"].get<double>(), 50.0 / 40.0);  // old/new time: faster is above 1
  EXPECT_EQ(b[1]["ratio_basis"], "cpu_time");
  EXPECT_FALSE(b[2].contains("ratio")) << "only in the new run";
  EXPECT_EQ(now["compare"]["against"], "old/bench.json");
  EXPECT_EQ(now["compare"]["matched"], 2);
  EXPECT_EQ(now["compare"]["only_new"], Json::array({"BM_StandardTrack/pure_pursuit"}));
  EXPECT_TRUE(now["compare"]["only_old"].empty());

  // A plain Google Benchmark file (no "program") matches by name; units may differ.
  Json plain = simRun(80000, 0.05);
  plain["benchmarks"][1]["time_unit"] = "ms";
  Json again = mergeBenchmarks({{"bench_sim", simRun(100000, 40)}});
  compareBenchmarks(again, plain, "plain.json");
  EXPECT_DOUBLE_EQ(again["benchmarks"][1]["ratio"].get<double>(), 50.0 / 40.0);
}

TEST(BenchReport, MarkdownAndHtmlHaveATablePerProgram) {
  Json m = mergeBenchmarks({{"bench_sim", simRun(90000, 50)}, {"bench_scenario", scenarioRun(30)}});
  std::string md = benchMarkdown(m);
  EXPECT_NE(md.find("## bench_sim"), std::string::npos) << md;
  EXPECT_NE(md.find("## bench_scenario"), std::string::npos);
  EXPECT_NE(md.find("| name | time | cpu | iterations | items/s | counters |"), std::string::npos);
  EXPECT_NE(md.find("| BM_PhysicsStep/0 |"), std::string::npos);
  EXPECT_NE(md.find("90k/s"), std::string::npos) << md;
  EXPECT_NE(md.find("sim_s_per_wall_s=30"), std::string::npos) << md;
  EXPECT_EQ(md.find("| ratio |"), std::string::npos);
  compareBenchmarks(m, mergeBenchmarks({{"bench_sim", simRun(45000, 50)}}), "old.json");
  md = benchMarkdown(m);
  EXPECT_NE(md.find("| ratio |"), std::string::npos);
  EXPECT_NE(md.find("2.000x"), std::string::npos) << md;

  m["benchmarks"][0]["name"] = "BM_<odd>&";
  const std::string html = benchHtml(m);
  EXPECT_EQ(html.rfind("<!DOCTYPE html>", 0), 0u);
  std::size_t tables = 0;
  for (auto p = html.find("<table>"); p != std::string::npos; p = html.find("<table>", p + 1)) ++tables;
  EXPECT_EQ(tables, 2u);
  EXPECT_NE(html.find("BM_&lt;odd&gt;&amp;"), std::string::npos);
  EXPECT_NE(html.find("class=\"n faster\""), std::string::npos);
  EXPECT_NE(html.find("</html>"), std::string::npos);
}

TEST(BenchReport, RejectsFilesThatAreNotBenchmarkOutput) {
  EXPECT_THROW(mergeBenchmarks({{"bench_sim", Json::parse(R"({"foo": 1})")}}), core::ConfigError);
  Json m = mergeBenchmarks({{"bench_sim", simRun(1, 1)}});
  const std::string e = test_support::errorOf([&] { compareBenchmarks(m, Json::parse(R"({"rows": []})"), "gate.json"); });
  EXPECT_NE(e.find("gate.json"), std::string::npos) << e;
}

TEST(BenchReport, RunBenchNeedsThePrograms) {
  BenchOptions o;
  o.bench_dir = (fs::temp_directory_path() / "carbench_no_bench_here").string();
  o.out = (fs::temp_directory_path() / "carbench_bench_out").string();
  const std::string e = test_support::errorOf([&] { runBench(o); });
  EXPECT_NE(e.find("bench_sim"), std::string::npos) << e;
}

}  // namespace
}  // namespace carbench::batch
