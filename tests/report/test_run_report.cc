// Run and suite reports, from a run folder made by actually running a short scenario.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <sstream>

#include <fmt/format.h>

#include "core/error.h"
#include "core/params.h"
#include "report/report.h"
#include "report/report_fixture.h"
#include "report/trajectory_csv.h"
#include "scenario/results.h"

namespace carbench::report {
namespace {

namespace fs = std::filesystem;
using core::Json;
using testing::attr;
using testing::count;
using testing::elements;
using testing::numAttr;
using testing::openTags;
using testing::polylinePoints;

// The <svg> element whose root tag's id contains `id_part`.
std::vector<std::string> svgsWithId(const std::string& html, const std::string& id_part) {
  std::vector<std::string> out;
  for (const auto& svg : elements(html, "svg")) {
    if (attr(openTags(svg, "svg").at(0), "id").find(id_part) != std::string::npos) out.push_back(svg);
  }
  return out;
}

std::string seriesTag(const std::string& svg, const std::string& label_prefix) {
  for (const auto& t : openTags(svg, "polyline", "class=\"series\"")) {
    if (attr(t, "data-label").rfind(label_prefix, 0) == 0) return t;
  }
  return "";
}

struct MinMax {
  double lo = 1e300, hi = -1e300;
};
MinMax minMax(const std::vector<double>& v) {
  MinMax m;
  for (double x : v) {
    m.lo = std::min(m.lo, x);
    m.hi = std::max(m.hi, x);
  }
  return m;
}

fs::path copyRun(const std::string& name) {
  const fs::path dir = testing::freshDir(name) / "standard_track";
  fs::create_directories(dir);
  for (const char* f : {"result.json", "trajectory.csv", "config.json"}) fs::copy_file(testing::runFolder() / f, dir / f);
  return dir;
}

TEST(RunReport, PlanViewHasEveryPointEqualAxesAndTheObstacles) {
  const Report rep = buildReport(testing::runFolder().string());
  EXPECT_EQ(rep.kind, "run");
  EXPECT_TRUE(rep.warnings.empty()) << rep.warnings.front();
  const auto traj = readTrajectoryCsv((testing::runFolder() / "trajectory.csv").string());
  ASSERT_GT(traj.rows, 100u);
  const auto plans = svgsWithId(rep.html, "-plan-");
  ASSERT_EQ(plans.size(), 2u) << "the whole world, and a close-up of a 1 m run in a 12 m hall";
  const auto& tx = traj.column("truth_x");
  const auto& ty = traj.column("truth_y");
  const MinMax xr = minMax(tx), yr = minMax(ty);
  for (const auto& svg : plans) {
    const auto root = openTags(svg, "svg").at(0);
    EXPECT_NEAR(numAttr(root, "data-px-per-x"), numAttr(root, "data-px-per-y"), 1e-6) << "equal axes";
    const std::string truth = seriesTag(svg, "true trajectory");
    ASSERT_FALSE(truth.empty());
    EXPECT_EQ(attr(truth, "data-points"), std::to_string(traj.rows));
    EXPECT_EQ(polylinePoints(truth).size(), traj.rows);
    const std::string est = seriesTag(svg, "estimated trajectory");
    ASSERT_FALSE(est.empty());
    EXPECT_EQ(polylinePoints(est).size(), traj.rows);
    const std::string ref = seriesTag(svg, "reference path");
    ASSERT_FALSE(ref.empty());
    EXPECT_GE(polylinePoints(ref).size(), 20u) << "1 m sampled every 5 cm";
    EXPECT_LE(numAttr(root, "data-x-min"), xr.lo);
    EXPECT_GE(numAttr(root, "data-x-max"), xr.hi);
    EXPECT_LE(numAttr(root, "data-y-min"), yr.lo);
    EXPECT_GE(numAttr(root, "data-y-max"), yr.hi);
    EXPECT_NE(svg.find(">x [m] (world frame)<"), std::string::npos);
    EXPECT_NE(svg.find(">y [m]<"), std::string::npos);
    EXPECT_NE(svg.find(">start<"), std::string::npos);
    // track_hall: 4 walls and 8 pillars (4 of them round).
    EXPECT_EQ(count(svg, "class=\"shape\""), 12u);
    EXPECT_EQ(openTags(svg, "circle", "class=\"shape\"").size(), 4u);
  }
  // The overview shows the whole hall (walls at x = -3.1 and 9.1); the close-up does not.
  const auto overview = openTags(plans[0], "svg").at(0);
  EXPECT_LE(numAttr(overview, "data-x-min"), -3.1);
  EXPECT_GE(numAttr(overview, "data-x-max"), 9.1);
  const auto close = openTags(plans[1], "svg").at(0);
  EXPECT_GT(numAttr(close, "data-x-min"), -1.0);
  EXPECT_LT(numAttr(close, "data-x-max"), 2.5);
}

TEST(RunReport, TimePlotsHaveEveryPointAndTimeAxes) {
  const Report rep = buildReport(testing::runFolder().string());
  const auto traj = readTrajectoryCsv((testing::runFolder() / "trajectory.csv").string());
  const MinMax t = minMax(traj.column("t"));
  struct Expect {
    const char* id;
    const char* series;
    const char* column;
    const char* ylabel;
    const char* title;
  };
  for (const Expect& e : {Expect{"-lateral-", "lateral error", "lateral_error", "lateral error [m]", "Lateral error over time"},
                          Expect{"-yaw-", "heading error", "yaw_error", "angle [rad]", "Yaw error over time"},
                          Expect{"-omega-", "commanded omega", "cmd_omega", "yaw rate [rad/s]", "Commanded yaw rate over time"}}) {
    const auto svgs = svgsWithId(rep.html, e.id);
    ASSERT_EQ(svgs.size(), 1u) << e.id;
    const auto& svg = svgs[0];
    const auto root = openTags(svg, "svg").at(0);
    const std::string line = seriesTag(svg, e.series);
    ASSERT_FALSE(line.empty()) << e.series;
    EXPECT_EQ(polylinePoints(line).size(), traj.rows) << e.series;
    EXPECT_LE(numAttr(root, "data-x-min"), t.lo);
    EXPECT_GE(numAttr(root, "data-x-max"), t.hi);
    const MinMax v = minMax(traj.column(e.column));
    EXPECT_LE(numAttr(root, "data-y-min"), v.lo) << e.column;
    EXPECT_GE(numAttr(root, "data-y-max"), v.hi) << e.column;
    EXPECT_NE(svg.find(">simulated time [s]<"), std::string::npos);
    EXPECT_NE(svg.find(std::string(">") + e.ylabel + "<"), std::string::npos);
    EXPECT_NE(svg.find(std::string(">") + e.title + "<"), std::string::npos);
    EXPECT_GE(count(svg, "class=\"tick\""), 6u);
    // Pixel x grows with time.
    const auto pts = polylinePoints(line);
    EXPECT_LT(pts.front().first, pts.back().first);
  }
  // The omega plot also shows what the path asks for (v * kappa).
  EXPECT_FALSE(seriesTag(svgsWithId(rep.html, "-omega-").at(0), "v * kappa").empty());
}

TEST(RunReport, MetricTableHasTheCriteriaVerdicts) {
  const Report rep = buildReport(testing::runFolder().string());
  const Json result = core::loadJsonFile((testing::runFolder() / "result.json").string());
  ASSERT_FALSE(result["criteria"].empty());
  const auto tables = elements(rep.html, "table");
  ASSERT_EQ(tables.size(), 1u);
  const auto rows = elements(tables[0], "tr");
  EXPECT_EQ(rows.size(), 1 + result["metrics"].size()) << "a header and one row per metric";
  for (const auto& c : result["criteria"]) {
    const std::string metric = c["metric"].get<std::string>();
    auto it = std::find_if(rows.begin(), rows.end(), [&](const std::string& r) { return r.find("<td>" + metric + "</td>") != std::string::npos; });
    ASSERT_NE(it, rows.end()) << metric;
    EXPECT_NE(it->find(c["pass"].get<bool>() ? ">pass<" : ">FAIL<"), std::string::npos) << metric;
    EXPECT_NE(it->find(c["op"].get<std::string>() == "<=" ? "&lt;=" : "&gt;="), std::string::npos);
    // Markdown: the same verdicts.
    EXPECT_NE(rep.markdown.find("| " + metric + " |"), std::string::npos);
  }
  EXPECT_NE(rep.markdown.find("| metric | value | unit | criterion | verdict |"), std::string::npos);
  EXPECT_NE(rep.markdown.find(result["pass"].get<bool>() ? "PASS" : "FAIL"), std::string::npos);
}

TEST(RunReport, MissingWorldOrTrajectoryIsANoteNotAFailure) {
  const fs::path dir = copyRun("noworld");
  Json config = core::loadJsonFile((dir / "config.json").string());
  config["world"]["file"] = "no_such_world";
  testing::writeFile(dir / "config.json", config.dump(2));
  Report rep = buildReport(dir.string());
  ASSERT_FALSE(rep.warnings.empty());
  EXPECT_NE(rep.warnings.front().find("no_such_world"), std::string::npos);
  EXPECT_EQ(count(rep.html, "class=\"shape\""), 0u);
  EXPECT_NE(rep.html.find("could not be loaded"), std::string::npos);
  EXPECT_FALSE(svgsWithId(rep.html, "-plan-").empty()) << "the trajectories are still drawn";

  fs::remove(dir / "trajectory.csv");
  rep = buildReport(dir.string());
  EXPECT_TRUE(elements(rep.html, "svg").empty());
  EXPECT_NE(rep.html.find("No trajectory.csv"), std::string::npos);
  EXPECT_EQ(elements(rep.html, "table").size(), 1u) << "the metric table is still there";

  testing::writeFile(dir / "trajectory.csv", "t,truth_x,truth_y\n0.0,1.0\n");
  EXPECT_NO_THROW(rep = buildReport(dir.string()));
  EXPECT_NE(rep.html.find("trajectory.csv could not be read"), std::string::npos);
}

TEST(RunReport, WritesHtmlAndMarkdownBesideIt) {
  const fs::path dir = copyRun("write");
  ReportFiles files = writeReport(dir.string());
  EXPECT_EQ(files.html, (dir / "report.html").string());
  EXPECT_EQ(files.markdown, (dir / "report.md").string());
  EXPECT_TRUE(fs::is_regular_file(files.html));
  EXPECT_TRUE(fs::is_regular_file(files.markdown));
  for (const auto& e : fs::directory_iterator(dir)) EXPECT_NE(e.path().extension(), ".tmp") << "written atomically";

  const fs::path out = testing::freshDir("write_out") / "my report.html";
  ReportOptions o;
  o.out = out.string();
  o.title = "<b>lag</b> & \"jitter\"";
  Report rep;
  files = writeReport(dir.string(), o, &rep);
  EXPECT_EQ(files.markdown, (out.parent_path() / "my report.md").string());
  const std::string html = testing::readFile(out);
  EXPECT_EQ(html, rep.html);
  EXPECT_NE(html.find("<title>&lt;b&gt;lag&lt;/b&gt; &amp; &quot;jitter&quot;</title>"), std::string::npos);
  EXPECT_EQ(html.find("<b>lag</b>"), std::string::npos);
  EXPECT_EQ(html.rfind("<!DOCTYPE html>", 0), 0u);
  EXPECT_EQ(html.find("http://"), html.find("http://www.w3.org/2000/svg")) << "no network resources";
  EXPECT_EQ(html.find("https://"), std::string::npos);
  EXPECT_EQ(html.find("<img"), std::string::npos);
  EXPECT_EQ(html.find("<link"), std::string::npos);

  o.out = (out.parent_path() / "x.md").string();
  EXPECT_THROW(writeReport(dir.string(), o), core::ConfigError);
  o.out = (out.parent_path() / "missing" / "x.html").string();
  EXPECT_THROW(writeReport(dir.string(), o), core::ConfigError);
  EXPECT_THROW(buildReport(testing::freshDir("empty").string()), core::ConfigError);
  EXPECT_THROW(buildReport((testing::freshDir("empty") / "nope").string()), core::ConfigError);
}

// Rewrites trajectory.csv so that the true (and estimated) position is `gap_m` left of its
// reference point in every row (the run drives +x, so left is +y).
void offsetTrajectory(const fs::path& csv, double gap_m) {
  std::istringstream in(testing::readFile(csv));
  std::string line, out;
  std::getline(in, line);
  out = line + "\n";
  std::vector<std::string> names;
  for (std::size_t a = 0, b; a <= line.size(); a = b + 1) {
    b = std::min(line.find(',', a), line.size());
    names.push_back(line.substr(a, b - a));
  }
  auto col = [&](const char* n) { return static_cast<std::size_t>(std::find(names.begin(), names.end(), n) - names.begin()); };
  while (std::getline(in, line)) {
    std::vector<std::string> v;
    for (std::size_t a = 0, b; a <= line.size(); a = b + 1) {
      b = std::min(line.find(',', a), line.size());
      v.push_back(line.substr(a, b - a));
    }
    for (const char* c : {"truth", "est"}) {
      v[col((std::string(c) + "_x").c_str())] = v[col("ref_x")];
      v[col((std::string(c) + "_y").c_str())] = fmt::format("{:.6f}", std::stod(v[col("ref_y")]) + gap_m);
    }
    for (std::size_t i = 0; i < v.size(); ++i) out += (i > 0 ? "," : "") + v[i];
    out += "\n";
  }
  testing::writeFile(csv, out);
}

double largestPixelGap(const std::string& a, const std::string& b) {
  const auto pa = polylinePoints(a), pb = polylinePoints(b);
  double gap = 0;
  for (std::size_t i = 0; i < pa.size() && i < pb.size(); ++i) {
    gap = std::max(gap, std::hypot(pa[i].first - pb[i].first, pa[i].second - pb[i].second));
  }
  return gap;
}

// A 2.8 mm gap between the path and the trajectory is under two pixels in the plan views; the
// error-magnified view draws it tens of pixels wide.
TEST(RunReport, ErrorMagnifiedViewMakesAMillimetreGapVisible) {
  const fs::path dir = copyRun("run_gap");
  offsetTrajectory(dir / "trajectory.csv", 0.0028);
  const Report rep = buildReport(dir.string());
  const auto plans = svgsWithId(rep.html, "-plan-");
  ASSERT_EQ(plans.size(), 2u);
  const double close_px_per_m = numAttr(openTags(plans[1], "svg").at(0), "data-px-per-x");
  EXPECT_LT(0.0028 * close_px_per_m, 2.5) << "the close-up already shows the gap; the test proves nothing";
  const auto mag = svgsWithId(rep.html, "-error-magnified-");
  ASSERT_EQ(mag.size(), 1u) << "no error-magnified plan view";
  const auto root = openTags(mag[0], "svg").at(0);
  EXPECT_NEAR(numAttr(root, "data-px-per-x"), numAttr(root, "data-px-per-y"), 1e-6) << "equal axes";
  const std::string truth = seriesTag(mag[0], "true trajectory");
  const std::string ref = seriesTag(mag[0], "reference point");
  ASSERT_FALSE(truth.empty());
  ASSERT_FALSE(ref.empty());
  const double gap_px = largestPixelGap(truth, ref);
  EXPECT_GT(gap_px, 15.0) << "the 2.8 mm gap is drawn " << gap_px << " px wide";
  EXPECT_NE(mag[0].find("2.8 mm"), std::string::npos) << "the subtitle names the largest gap";
}

// A navigation run: the navigator (A* and the DWA) drives, not the controller section's path
// tracker, and the tracker's completed = 0 is not shown beside nav_success = 1.
TEST(RunReport, NavigationRunSaysTheNavigatorDrivesAndLeavesOutCompleted) {
  const fs::path dir = copyRun("run_nav");
  Json config = core::loadJsonFile((dir / "config.json").string());
  config["planner"] = {{"type", "navigation"}, {"replan_period_s", 1.0}, {"dwa", {{"sampling", "fan"}}}};
  testing::writeFile(dir / "config.json", config.dump(2));
  Json result = core::loadJsonFile((dir / "result.json").string());
  result["metrics"]["completed"] = 0.0;
  result["metrics"]["nav_success"] = 1.0;
  Json criteria = Json::array();  // a navigation scenario has no "completed" criterion
  for (const auto& c : result["criteria"]) {
    if (c.value("metric", std::string()) != "completed") criteria.push_back(c);
  }
  result["criteria"] = criteria;
  testing::writeFile(dir / "result.json", result.dump(2));
  const Report rep = buildReport(dir.string());
  EXPECT_EQ(rep.html.find("controller <b>pure_pursuit</b>"), std::string::npos) << "the path tracker is named as the driver";
  EXPECT_NE(rep.html.find("<b>DWA</b>"), std::string::npos);
  EXPECT_NE(rep.html.find("<b>navigator</b>"), std::string::npos);
  const auto tables = openTags(rep.html, "table", "metrics");
  ASSERT_EQ(tables.size(), 1u);
  std::string metrics_table;
  for (const auto& t : elements(rep.html, "table")) {
    if (t.find("class=\"metrics") != std::string::npos) metrics_table = t;
  }
  EXPECT_NE(metrics_table.find(">nav_success<"), std::string::npos);
  EXPECT_EQ(metrics_table.find(">completed<"), std::string::npos) << "completed 0 beside nav_success 1";
}

TEST(SuiteReport, OneSectionPerRunAndASummaryTable) {
  const fs::path root = testing::freshDir("suite");
  for (const std::string name : {"standard_track", "standard_track_b"}) {
    fs::create_directories(root / name);
    for (const char* f : {"result.json", "trajectory.csv", "config.json"}) fs::copy_file(testing::runFolder() / f, root / name / f);
  }
  Json b = core::loadJsonFile((root / "standard_track_b" / "result.json").string());
  b["scenario"] = "standard_track_b";
  b["pass"] = false;
  b["criteria"][0]["pass"] = false;
  testing::writeFile(root / "standard_track_b" / "result.json", b.dump(2));
  scenario::writeSuiteFile(root.string(), "smoke", {"standard_track", "standard_track_b"});

  const Report rep = buildReport(root.string());
  EXPECT_EQ(rep.kind, "suite");
  EXPECT_EQ(count(rep.html, "<section class=\"run\""), 2u);
  EXPECT_NE(rep.html.find("id=\"run-standard-track\""), std::string::npos);
  EXPECT_NE(rep.html.find("id=\"run-standard-track-b\""), std::string::npos);
  const auto summary = openTags(rep.html, "table", "summary");
  ASSERT_EQ(summary.size(), 1u);
  const auto table = elements(rep.html, "table").at(0);
  EXPECT_EQ(elements(table, "tr").size(), 3u);
  EXPECT_NE(table.find("href=\"#run-standard-track-b\""), std::string::npos);
  EXPECT_NE(table.find(">FAIL<"), std::string::npos);
  const std::string failed_metric = b["criteria"][0]["metric"].get<std::string>();
  EXPECT_NE(table.find(failed_metric + " "), std::string::npos) << "the failed criterion is named";
  EXPECT_NE(rep.html.find("1 of 2"), std::string::npos);
  EXPECT_EQ(svgsWithId(rep.html, "-plan-").size(), 4u);
  EXPECT_NE(rep.markdown.find("1 of 2 scenarios pass"), std::string::npos);
  EXPECT_NE(rep.markdown.find("## standard_track_b (seed"), std::string::npos);
}

}  // namespace
}  // namespace carbench::report
