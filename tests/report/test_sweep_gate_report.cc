// Sweep and gate reports from hand-made folders.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <set>

#include <fmt/format.h>

#include "core/error.h"
#include "core/params.h"
#include "report/report.h"
#include "report/report_fixture.h"
#include "report/svg_plot.h"

namespace carbench::report {
namespace {

namespace fs = std::filesystem;
using core::Json;
using testing::attr;
using testing::count;
using testing::elements;
using testing::openTags;

// lateral_rms_m of a hand-made case: lower with lower lag and a higher gain, a little per seed.
double lateral(double tau, double gain, int seed) { return 0.1 * tau + 0.01 * (1.0 - gain) + 0.001 * seed; }

// A 3 (tau) x 2 (gain) grid, seeds 1 and 2; case c_0.12_0.3_2 failed outright.
fs::path makeSweep(const std::string& name) {
  const fs::path d = testing::freshDir(name);
  const std::vector<double> taus = {0.04, 0.08, 0.12}, gains = {0.3, 0.5};
  Json meta = {{"sweep", "lag_x_gain"},
               {"base", "scenarios/standard_track.json"},
               {"version", "0.1.0"},
               {"axes", Json::array({{{"key", "car.motor.tau_s"}, {"kind", "grid"}, {"values", taus}},
                                     {{"key", "controller.lookahead_gain"}, {"kind", "grid"}, {"values", gains}}})},
               {"cases", Json::array()},
               {"total", 12}};
  std::string lines;
  for (double tau : taus) {
    for (double gain : gains) {
      for (int seed : {1, 2}) {
        const std::string id = fmt::format("c_{}_{}_{}", tau, gain, seed);
        const bool failed = tau == 0.12 && gain == 0.3 && seed == 2;
        const double lat = lateral(tau, gain, seed);
        Json result = {{"scenario", "standard_track"},
                       {"seed", seed},
                       {"status", failed ? "failed" : "ok"},
                       {"reason", failed ? "the car left the world" : ""},
                       {"metrics", {{"lateral_rms_m", failed ? 9.0 : lat}, {"yaw_rms_rad", 2 * lat}, {"completed", 1.0}}},
                       {"criteria", Json::array({{{"metric", "lateral_rms_m"}, {"op", "<="}, {"expected", 0.02}, {"actual", lat}, {"pass", lat <= 0.02}}})},
                       {"pass", !failed && lat <= 0.02}};
        const Json params = {{"car.motor.tau_s", tau}, {"controller.lookahead_gain", gain}};
        meta["cases"].push_back({{"id", id}, {"params", params}, {"seed", seed}});
        lines += Json{{"id", id}, {"params", params}, {"seed", seed}, {"scenario", "standard_track"}, {"result", result}}.dump() + "\n";
      }
    }
  }
  testing::writeFile(d / "sweep.json", meta.dump(2));
  testing::writeFile(d / "cases.jsonl", lines);
  return d;
}

std::vector<std::string> heatmapsFor(const std::string& html, const std::string& metric) {
  std::vector<std::string> out;
  for (const auto& svg : elements(html, "svg")) {
    const bool named = svg.find("<title>" + metric + " ") != std::string::npos || svg.find("<title>" + metric + "<") != std::string::npos;
    if (attr(openTags(svg, "svg").at(0), "class") == "heatmap" && named) {
      out.push_back(svg);
    }
  }
  return out;
}

TEST(SweepReport, HeatMapPerMetricAveragedOverSeeds) {
  const Report rep = buildReport(makeSweep("sweep").string());
  EXPECT_EQ(rep.kind, "sweep");
  // lateral_rms_m and yaw_rms_rad vary; completed is constant (listed, not mapped).
  EXPECT_EQ(count(rep.html, "class=\"heatmap\""), 2u);
  EXPECT_NE(rep.html.find("completed = 1"), std::string::npos);
  const auto maps = heatmapsFor(rep.html, "lateral_rms_m");
  ASSERT_EQ(maps.size(), 1u);
  const auto root = openTags(maps[0], "svg").at(0);
  EXPECT_EQ(attr(root, "data-rows"), "2") << "gain up";
  EXPECT_EQ(attr(root, "data-cols"), "3") << "tau across";
  const auto cells = openTags(maps[0], "rect", "class=\"cell\"");
  ASSERT_EQ(cells.size(), 6u);
  const std::vector<double> taus = {0.04, 0.08, 0.12}, gains = {0.3, 0.5};
  for (const auto& c : cells) {
    const int r = std::stoi(attr(c, "data-row")), col = std::stoi(attr(c, "data-col"));
    const double tau = taus[col], gain = gains[r];
    // The mean over both seeds, except where seed 2 failed: then seed 1 alone.
    const double expected = tau == 0.12 && gain == 0.3 ? lateral(tau, gain, 1)
                                                       : (lateral(tau, gain, 1) + lateral(tau, gain, 2)) / 2;
    EXPECT_NEAR(std::stod(attr(c, "data-value")), expected, 1e-9) << "tau " << tau << " gain " << gain;
  }
  EXPECT_NE(maps[0].find("1 failed"), std::string::npos) << "the failed run is counted in its cell's tooltip";
  EXPECT_NE(maps[0].find(">car.motor.tau_s<"), std::string::npos);
  EXPECT_NE(maps[0].find(">↑ controller.lookahead_gain<"), std::string::npos) << "the rows' name, above the grid";
  EXPECT_NE(maps[0].find("class=\"colorbar\""), std::string::npos);
}

TEST(SweepReport, TablesAreSortedByTheChosenMetric) {
  const fs::path dir = makeSweep("sweep_sort");
  Report rep = buildReport(dir.string());
  const auto tables = elements(rep.html, "table");
  ASSERT_EQ(tables.size(), 3u) << "axes, best combinations, all cases";
  // Best combination: the lowest mean lateral_rms_m is tau 0.04, gain 0.5.
  const auto best_rows = elements(tables[1], "tr");
  ASSERT_GE(best_rows.size(), 2u);
  EXPECT_NE(best_rows[1].find("<td class=\"num\">0.04</td><td class=\"num\">0.5</td>"), std::string::npos) << best_rows[1];
  // All cases, lowest first; the failed run (no usable value... it has 9.0) last.
  const auto rows = elements(tables[2], "tr");
  ASSERT_EQ(rows.size(), 13u);
  EXPECT_NE(rows[1].find(">c_0.04_0.5_1<"), std::string::npos);
  EXPECT_NE(rows[12].find(">c_0.12_0.3_2<"), std::string::npos);
  EXPECT_NE(rows[12].find("run failed"), std::string::npos);
  EXPECT_NE(tables[2].find("class=\"cases sortable\""), std::string::npos);
  // Markdown: the same order and the grid of the sort metric.
  EXPECT_LT(rep.markdown.find("c_0.04_0.5_1"), rep.markdown.find("c_0.12_0.3_1"));
  EXPECT_NE(rep.markdown.find("## lateral_rms_m (mean over seeds)"), std::string::npos);

  ReportOptions o;
  o.sort_metric = "completed";  // higher is better: ties keep the file order
  rep = buildReport(dir.string(), o);
  EXPECT_NE(rep.html.find("All cases, sorted by completed"), std::string::npos);
  o.sort_metric = "no_such_metric";
  EXPECT_THROW(buildReport(dir.string(), o), core::ConfigError);
}

TEST(SweepReport, AxesOption) {
  const fs::path dir = makeSweep("sweep_axes");
  ReportOptions o;
  o.axes = {"controller.lookahead_gain", "car.motor.tau_s"};
  Report rep = buildReport(dir.string(), o);
  auto maps = heatmapsFor(rep.html, "lateral_rms_m");
  ASSERT_EQ(maps.size(), 1u);
  EXPECT_EQ(attr(openTags(maps[0], "svg").at(0), "data-rows"), "3");
  EXPECT_EQ(attr(openTags(maps[0], "svg").at(0), "data-cols"), "2");
  EXPECT_EQ(count(maps[0], "class=\"cell\""), 6u);

  // One axis: line plots of the mean over the seeds and the other axis.
  o.axes = {"car.motor.tau_s"};
  rep = buildReport(dir.string(), o);
  EXPECT_EQ(count(rep.html, "class=\"heatmap\""), 0u);
  bool found = false;
  for (const auto& svg : elements(rep.html, "svg")) {
    if (svg.find("<title>lateral_rms_m") == std::string::npos) continue;
    found = true;
    const auto mean = openTags(svg, "polyline", "data-label=\"mean\"");
    ASSERT_EQ(mean.size(), 1u);
    EXPECT_EQ(attr(mean[0], "data-points"), "3");
    EXPECT_NE(svg.find(">car.motor.tau_s<"), std::string::npos);
  }
  EXPECT_TRUE(found);
  EXPECT_NE(rep.html.find("the mean over seeds and controller.lookahead_gain"), std::string::npos);

  o.axes = {"car.motor.tau"};
  EXPECT_THROW(buildReport(dir.string(), o), core::ConfigError);
  o.axes = {"car.motor.tau_s", "car.motor.tau_s"};
  EXPECT_THROW(buildReport(dir.string(), o), core::ConfigError);
}

TEST(SweepReport, PartialSweepShowsEmptyCells) {
  const fs::path dir = makeSweep("sweep_partial");
  // Keep only the cases with tau 0.04 and 0.08 (a shard still running): tau 0.12 is declared.
  std::ifstream in(dir / "cases.jsonl");
  std::string line, kept;
  while (std::getline(in, line)) {
    if (line.find("c_0.12") == std::string::npos) kept += line + "\n";
  }
  in.close();
  testing::writeFile(dir / "cases.jsonl", kept + R"({"id": "c_partial", "par)");
  const Report rep = buildReport(dir.string());
  const auto maps = heatmapsFor(rep.html, "lateral_rms_m");
  ASSERT_EQ(maps.size(), 1u);
  EXPECT_EQ(count(maps[0], "data-value=\"nan\""), 2u) << "tau 0.12 has no case yet";
  EXPECT_NE(rep.html.find("8 of 12 cases"), std::string::npos);
}

TEST(SweepReport, SweepOverASuiteTreatsTheScenarioAsAnAxis) {
  const fs::path d = testing::freshDir("sweep_suite");
  testing::writeFile(d / "sweep.json", R"({"sweep": "suite_lag", "base_kind": "suite",
      "axes": [{"key": "car.motor.tau_s", "kind": "grid", "values": [0.04, 0.08, 0.12]}]})");
  std::string lines;
  for (const char* sc : {"standard_track", "figure_eight"}) {
    for (double tau : {0.04, 0.08, 0.12}) {
      const double lat = (sc[0] == 'f' ? 0.02 : 0.01) + tau;
      lines += Json{{"id", fmt::format("{}_{}", sc, tau)},
                    {"params", {{"car.motor.tau_s", tau}}},
                    {"seed", 1},
                    {"result", {{"scenario", sc}, {"status", "ok"}, {"metrics", {{"lateral_rms_m", lat}}}, {"pass", true}}}}
                   .dump() +
               "\n";
    }
  }
  testing::writeFile(d / "cases.jsonl", lines);
  const Report rep = buildReport(d.string());
  const auto maps = heatmapsFor(rep.html, "lateral_rms_m");
  ASSERT_EQ(maps.size(), 1u) << "tau across, the base scenario up: scenarios are never averaged together";
  EXPECT_EQ(attr(openTags(maps[0], "svg").at(0), "data-rows"), "2");
  EXPECT_EQ(attr(openTags(maps[0], "svg").at(0), "data-cols"), "3");
  EXPECT_NE(maps[0].find(">figure_eight<"), std::string::npos);
  EXPECT_NE(rep.html.find("base scenario"), std::string::npos);
  for (const auto& c : openTags(maps[0], "rect", "class=\"cell\"")) {
    const int r = std::stoi(attr(c, "data-row")), col = std::stoi(attr(c, "data-col"));
    // Rows sorted by name: figure_eight, then standard_track.
    EXPECT_NEAR(std::stod(attr(c, "data-value")), (r == 0 ? 0.02 : 0.01) + 0.04 * (col + 1), 1e-9);
  }
}

// A grid sweep over controller.type (across) and `y_key` (up), two seeds, with the metrics and
// the verdict of each case from `make(controller, y, seed)`.
struct CaseSpec {
  Json metrics;
  bool pass = true;
};
fs::path makeGrid(const std::string& name, const std::vector<std::string>& controllers, const std::vector<double>& ys,
                  const std::function<CaseSpec(std::size_t, std::size_t, int)>& make) {
  const fs::path d = testing::freshDir(name);
  Json meta = {{"sweep", name},
               {"axes", Json::array({{{"key", "controller.type"}, {"kind", "grid"}, {"values", controllers}},
                                     {{"key", "driver.transport_latency_s"}, {"kind", "grid"}, {"values", ys}}})}};
  std::string lines;
  for (std::size_t c = 0; c < controllers.size(); ++c) {
    for (std::size_t y = 0; y < ys.size(); ++y) {
      for (int seed : {1, 2}) {
        const CaseSpec cs = make(c, y, seed);
        const Json params = {{"controller.type", controllers[c]}, {"driver.transport_latency_s", ys[y]}};
        lines += Json{{"id", fmt::format("{}_{}_{}", controllers[c], ys[y], seed)},
                      {"params", params},
                      {"seed", seed},
                      {"result", {{"scenario", "t"}, {"status", "ok"}, {"metrics", cs.metrics}, {"pass", cs.pass}}}}
                     .dump() +
                 "\n";
      }
    }
  }
  testing::writeFile(d / "sweep.json", meta.dump(2));
  testing::writeFile(d / "cases.jsonl", lines);
  return d;
}

std::map<std::string, std::string> fillsByValue(const std::string& svg) {
  std::map<std::string, std::string> out;
  for (const auto& c : openTags(svg, "rect", "class=\"cell\"")) out[attr(c, "data-value")] = attr(c, "fill");
  return out;
}

// cmd_dropped_fraction 0.398 .. 0.399 between cells (the gate's tolerance for it is 0.02): noise,
// not a gradient; nothing is "best".
TEST(SweepReport, DifferencesWithinTheToleranceGetOneColourAndNoBest) {
  const auto d = makeGrid("sweep_flat", {"a", "b"}, {0.0, 0.1}, [](std::size_t c, std::size_t y, int seed) {
    return CaseSpec{{{"cmd_dropped_fraction", 0.398 + 0.0004 * c + 0.0003 * y + 0.0001 * seed}, {"lateral_rms_m", 0.01 * (1 + c + y)}}};
  });
  const Report rep = buildReport(d.string());
  const auto maps = heatmapsFor(rep.html, "cmd_dropped_fraction");
  ASSERT_EQ(maps.size(), 1u);
  std::set<std::string> fills;
  for (const auto& [v, f] : fillsByValue(maps[0])) fills.insert(f);
  EXPECT_EQ(fills.size(), 1u) << "differences of 0.001 against a tolerance of 0.02 are coloured apart";
  EXPECT_EQ(count(maps[0], "class=\"best\""), 0u) << "a best cell among ties";
  // lateral_rms_m differs by 0.01 .. 0.03 (tolerance 0.002): a real scale with one best.
  const auto lat = heatmapsFor(rep.html, "lateral_rms_m");
  ASSERT_EQ(lat.size(), 1u);
  EXPECT_EQ(count(lat[0], "class=\"best\""), 1u);
}

// Cells within the tolerance of the best share its colour and are all outlined.
TEST(SweepReport, CellsTiedWithTheBestAreAllMarkedBest) {
  const auto d = makeGrid("sweep_ties", {"a", "b", "c"}, {0.0}, [](std::size_t c, std::size_t, int) {
    const double lat[3] = {0.0100, 0.0105, 0.0300};  // a and b within 0.002 of each other
    return CaseSpec{{{"lateral_rms_m", lat[c]}}};
  });
  const Report rep = buildReport(d.string());
  const auto maps = heatmapsFor(rep.html, "lateral_rms_m");
  ASSERT_EQ(maps.size(), 1u);
  const auto fills = fillsByValue(maps[0]);
  EXPECT_EQ(fills.at("0.01"), fills.at("0.0105")) << "a difference within the gate tolerance is coloured";
  EXPECT_NE(fills.at("0.01"), fills.at("0.03"));
  EXPECT_EQ(count(maps[0], "class=\"best\""), 2u) << "both tied cells are best";
}

// A combination that passed 0 of its 2 cases is no "best combination", however low its mean.
TEST(SweepReport, BestCombinationsRankOnlyCombinationsThatPassed) {
  const auto d = makeGrid("sweep_rank", {"pure_pursuit", "stanley"}, {0.0, 0.1}, [](std::size_t c, std::size_t y, int) {
    const bool bad = c == 1 && y == 1;  // stanley at 0.1 s: lowest lateral RMS, but failed its criteria
    return CaseSpec{{{"lateral_rms_m", bad ? 0.001 : 0.01 + 0.01 * c + 0.005 * y}}, !bad};
  });
  const Report rep = buildReport(d.string());
  const auto start = rep.html.find("Best parameter combinations");
  ASSERT_NE(start, std::string::npos);
  const std::string best = rep.html.substr(start, rep.html.find("All cases", start) - start);
  EXPECT_EQ(best.find("0 of 2"), std::string::npos) << "a combination that passed 0 of 2 is ranked";
  EXPECT_EQ(count(best, "<tr"), 1u + 3u) << "the header and the three combinations that passed";
  EXPECT_NE(best.find("1 of 4 combinations"), std::string::npos) << "the page says what was left out";
}

// Long category names (controller types) are written whole under a heat map.
TEST(SweepReport, ColumnLabelsAreNotCut) {
  const std::vector<std::string> ctl = {"pure_pursuit", "regulated_pure_pursuit", "sliding_mode", "stanley", "pid", "mpc"};
  const auto d = makeGrid("sweep_labels", ctl, {0.0, 0.1}, [](std::size_t c, std::size_t y, int) {
    return CaseSpec{{{"lateral_rms_m", 0.01 + 0.01 * c + 0.02 * y}}};
  });
  const Report rep = buildReport(d.string());
  const auto maps = heatmapsFor(rep.html, "lateral_rms_m");
  ASSERT_EQ(maps.size(), 1u);
  const auto axis = elements(maps[0], "g").at(1);  // the cells, then the x axis
  ASSERT_NE(axis.find("class=\"axis x\""), std::string::npos);
  for (const auto& name : ctl) EXPECT_NE(axis.find(">" + name + "<"), std::string::npos) << name << " is cut";
  EXPECT_EQ(axis.find("…"), std::string::npos);
  // One plotted axis: a line plot over the controllers, its category ticks whole too.
  ReportOptions one;
  one.axes = {"controller.type"};
  const Report line = buildReport(d.string(), one);
  std::string xaxis;
  for (const auto& svg : elements(line.html, "svg")) {
    if (svg.find("<title>lateral_rms_m ") == std::string::npos) continue;
    for (const auto& g : elements(svg, "g")) {
      if (g.find("class=\"axis x\"") != std::string::npos) xaxis = g;
    }
  }
  ASSERT_FALSE(xaxis.empty());
  for (const auto& name : ctl) EXPECT_NE(xaxis.find(">" + name + "<"), std::string::npos) << name << " is cut in the line plot";
}

// A suite sweep: one scenario's values are 100 times the other's. On one scale the small row is
// uniformly dark; on its own scale its worst cell is at the bright end and its best is marked.
TEST(SweepReport, EachScenarioRowHasItsOwnColourScale) {
  const fs::path d = testing::freshDir("sweep_rows");
  testing::writeFile(d / "sweep.json", R"({"sweep": "rows", "base_kind": "suite",
      "axes": [{"key": "controller.type", "kind": "grid", "values": ["a", "b", "c"]}]})");
  std::string lines;
  for (const char* sc : {"big", "small"}) {
    for (int c = 0; c < 3; ++c) {
      const double lat = sc[0] == 'b' ? 1.0 + 0.5 * c : 0.01 + 0.01 * c;
      lines += Json{{"id", fmt::format("{}_{}", sc, c)},
                    {"params", {{"controller.type", std::string(1, static_cast<char>('a' + c))}}},
                    {"seed", 1},
                    {"result", {{"scenario", sc}, {"status", "ok"}, {"metrics", {{"lateral_rms_m", lat}}}, {"pass", true}}}}
                   .dump() +
               "\n";
    }
  }
  testing::writeFile(d / "cases.jsonl", lines);
  const auto maps = heatmapsFor(buildReport(d.string()).html, "lateral_rms_m");
  ASSERT_EQ(maps.size(), 1u);
  const auto fills = fillsByValue(maps[0]);
  EXPECT_EQ(fills.at("0.03"), viridis(1.0)) << "the small row's worst cell is not at the bright end of a scale";
  EXPECT_EQ(fills.at("0.01"), viridis(0.0));
  // Each row's best is outlined: 1 (big) and 0.01 (small).
  EXPECT_EQ(count(maps[0], "class=\"best\""), 2u);
}

// Evaluations are counted: the search plot's evaluation axis has whole-number ticks only.
TEST(TuneReport, EvaluationAxisHasIntegerTicks) {
  const fs::path d = testing::freshDir("tune_ticks");
  Json evals = Json::array();
  for (int i = 0; i < 7; ++i) {
    evals.push_back({{"index", i}, {"params", {{"controller.lookahead_gain", 0.3 + 0.05 * i}}}, {"objective", 0.05 - 0.001 * i},
                     {"lateral_rms_m", 0.04}, {"cmd_jitter_std_rad_s", 0.1}, {"failed_criteria", 0}, {"failed_runs", 0}});
  }
  const Json tune = {{"params", Json::array({{{"key", "controller.lookahead_gain"}, {"lo", 0.1}, {"hi", 1.0}, {"start", 0.3}, {"unit", ""}}})},
                     {"evaluations", evals}, {"best", evals[6]}, {"start", evals[0]}, {"cases", Json::array({"standard_track"})},
                     {"stop_reason", "budget"}};
  testing::writeFile(d / "tune.json", tune.dump(2));
  const Report rep = buildReport(d.string());
  ASSERT_EQ(rep.kind, "tune");
  std::string plot;
  for (const auto& svg : elements(rep.html, "svg")) {
    if (svg.find("evaluation<") != std::string::npos) plot = svg;
  }
  ASSERT_FALSE(plot.empty());
  const auto axis = elements(plot, "g");
  std::string xaxis;
  for (const auto& g : axis) {
    if (g.find("class=\"axis x\"") != std::string::npos) xaxis = g;
  }
  ASSERT_FALSE(xaxis.empty());
  int ticks = 0;
  for (const auto& t : elements(xaxis, "text")) {
    if (t.find("class=\"tick\"") == std::string::npos) continue;
    const std::string label = t.substr(t.find('>') + 1, t.rfind('<') - t.find('>') - 1);
    EXPECT_EQ(label.find('.'), std::string::npos) << "a fractional evaluation tick: " << label;
    ++ticks;
  }
  EXPECT_GE(ticks, 4);
}

TEST(GateReport, RegressionsComeFirst) {
  const fs::path dir = testing::freshDir("gate");
  const Json gate = {
      {"baseline", "results/baselines/smoke"},
      {"current", "results/smoke"},
      {"pass", false},
      {"warnings", {"case standard_track: version differs from the baseline's: 0.1.0 -> 0.2.0"}},
      {"rows",
       Json::array({
           {{"case", "figure_eight"}, {"metric", "lateral_rms_m"}, {"baseline", 0.02}, {"current", 0.0201}, {"delta", 0.0001},
            {"tolerance", {{"abs", 0.003}, {"rel", 0.1}, {"direction", "lower_is_better"}, {"limit", 0.023}}}, {"verdict", "ok"}},
           {{"case", "standard_track"}, {"metric", "cmd_jitter_std_rad_s"}, {"baseline", 0.08}, {"current", 0.05}, {"delta", -0.03},
            {"tolerance", {{"abs", 0.01}, {"rel", 0.1}, {"direction", "lower_is_better"}, {"limit", 0.09}}}, {"verdict", "improved"}},
           {{"case", "standard_track"}, {"metric", "lateral_rms_m"}, {"baseline", 0.021}, {"current", 0.035}, {"delta", 0.014},
            {"tolerance", {{"abs", 0.003}, {"rel", 0.1}, {"direction", "lower_is_better"}, {"limit", 0.0241}}}, {"verdict", "regressed"},
            {"message", "lateral_rms_m rose from 0.021 to 0.035 (limit 0.0241)"}},
           {{"case", "queue_drop"}, {"metric", "*"}, {"baseline", nullptr}, {"current", nullptr}, {"delta", nullptr},
            {"tolerance", nullptr}, {"verdict", "missing"}},
           {{"case", "delay_stress"}, {"metric", "criteria"}, {"baseline", 1}, {"current", 0}, {"delta", -1},
            {"tolerance", nullptr}, {"verdict", "criteria_failed"}, {"message", "lateral_rms_m <= 0.03: actual 0.04 <script>"}},
       })}};
  testing::writeFile(dir / "gate.json", gate.dump(2));
  Report rep = buildReport(dir.string());
  EXPECT_EQ(rep.kind, "gate");
  EXPECT_NE(rep.html.find("GATE FAILED"), std::string::npos);
  EXPECT_NE(rep.html.find("version differs"), std::string::npos);
  // Order: regressed, criteria_failed, missing, then improved, then ok.
  const auto rows = openTags(rep.html, "tr", "class=\"v-");
  ASSERT_EQ(rows.size(), 5u);
  EXPECT_EQ(attr(rows[0], "class"), "v-regressed");
  EXPECT_EQ(attr(rows[1], "class"), "v-criteria_failed");
  EXPECT_EQ(attr(rows[2], "class"), "v-missing");
  EXPECT_EQ(attr(rows[3], "class"), "v-improved");
  EXPECT_EQ(attr(rows[4], "class"), "v-ok");
  EXPECT_LT(rep.html.find("Regressions, failed criteria"), rep.html.find("Improvements"));
  EXPECT_LT(rep.html.find("Improvements"), rep.html.find("Within tolerance"));
  EXPECT_NE(rep.html.find("+0.014 (+66.7%)"), std::string::npos);
  EXPECT_NE(rep.html.find("&lt;= 0.0241"), std::string::npos);
  EXPECT_EQ(rep.html.find("0.04 <script>"), std::string::npos) << "messages are escaped";
  EXPECT_LT(rep.markdown.find("**regressed**"), rep.markdown.find("| improved |"));
  EXPECT_LT(rep.markdown.find("| improved |"), rep.markdown.find("| ok |"));
  EXPECT_NE(rep.markdown.find("GATE FAILED"), std::string::npos);

  // gate.json is read whichever way it is named; a malformed one is a ConfigError.
  EXPECT_EQ(buildReport((dir / "gate.json").string()).kind, "gate");
  testing::writeFile(dir / "gate.json", R"({"pass": true})");
  EXPECT_THROW(buildReport(dir.string()), core::ConfigError);
  testing::writeFile(dir / "gate.json", R"({"pass": tr)");
  EXPECT_THROW(buildReport(dir.string()), core::ConfigError);
}

}  // namespace
}  // namespace carbench::report
