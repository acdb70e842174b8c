// The run section (also used once per scenario of a suite) and the suite summary.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>

#include <fmt/format.h>

#include "core/angles.h"
#include "core/error.h"
#include "planning/trajectory.h"
#include "report/html.h"
#include "report/sections.h"
#include "report/svg_plot.h"
#include "report/trajectory_csv.h"
#include "sim/world.h"

namespace carbench::report {

namespace fs = std::filesystem;
using core::Json;

namespace {

constexpr const char* kTruthColour = "#1f5fbf";
constexpr const char* kEstimateColour = "#e8710a";
constexpr const char* kReferenceColour = "#333333";

struct Bounds {
  double x0 = std::numeric_limits<double>::infinity(), x1 = -std::numeric_limits<double>::infinity();
  double y0 = std::numeric_limits<double>::infinity(), y1 = -std::numeric_limits<double>::infinity();
  void add(double x, double y) {
    if (!std::isfinite(x) || !std::isfinite(y)) return;
    x0 = std::min(x0, x);
    x1 = std::max(x1, x);
    y0 = std::min(y0, y);
    y1 = std::max(y1, y);
  }
  bool empty() const { return !(x0 <= x1); }
  double w() const { return x1 - x0; }
  double h() const { return y1 - y0; }
};

double numberOr(const Json& j, const std::string& key, double fallback) {
  if (!j.is_object() || !j.contains(key) || !j[key].is_number()) return fallback;
  return j[key].get<double>();
}

std::string stringOr(const Json& j, const std::string& key, const std::string& fallback) {
  if (!j.is_object() || !j.contains(key) || !j[key].is_string()) return fallback;
  return j[key].get<std::string>();
}

// Metric -> its criteria, as text ("<= 0.03"), with the verdict.
struct CriterionView {
  std::string text;
  bool pass = false;
  double expected = 0.0;
  std::string op;
};

std::map<std::string, std::vector<CriterionView>> criteriaOf(const Json& result) {
  std::map<std::string, std::vector<CriterionView>> out;
  if (!result.contains("criteria") || !result["criteria"].is_array()) return out;
  for (const auto& c : result["criteria"]) {
    if (!c.is_object()) continue;
    CriterionView v;
    v.op = stringOr(c, "op", "?");
    v.expected = numberOr(c, "expected", std::nan(""));
    v.text = fmt::format("{} {}", v.op, formatSignificant(v.expected, 4));
    v.pass = c.value("pass", false);
    out[stringOr(c, "metric", "?")].push_back(v);
  }
  return out;
}

// The path curvature at each reference point: the nearest path point found by a search that
// follows progress (a figure eight never jumps branches), then interpolated along the nearer
// adjacent segment so that v * kappa has no 5 cm steps.
std::vector<double> referenceCurvature(const core::Path& path, const std::vector<double>& rx, const std::vector<double>& ry) {
  std::vector<double> out;
  std::size_t hint = 0;
  const std::size_t n = path.points.size();
  for (std::size_t i = 0; i < rx.size() && i < ry.size(); ++i) {
    const std::size_t lo = hint > 20 ? hint - 20 : 0;
    const std::size_t hi = std::min(n, hint + 80);
    double best = std::numeric_limits<double>::infinity();
    std::size_t k = hint;
    for (std::size_t j = lo; j < hi; ++j) {
      const double d = std::hypot(path.points[j].x - rx[i], path.points[j].y - ry[i]);
      if (d < best) {
        best = d;
        k = j;
      }
    }
    hint = k;
    double kappa = path.points[k].kappa;
    double best_seg = std::numeric_limits<double>::infinity();
    for (std::size_t a : {k > 0 ? k - 1 : k, k}) {
      if (a + 1 >= n) continue;
      const auto& p0 = path.points[a];
      const auto& p1 = path.points[a + 1];
      const double dx = p1.x - p0.x, dy = p1.y - p0.y, len2 = dx * dx + dy * dy;
      if (len2 <= 0) continue;
      const double u = std::clamp(((rx[i] - p0.x) * dx + (ry[i] - p0.y) * dy) / len2, 0.0, 1.0);
      const double d = std::hypot(p0.x + u * dx - rx[i], p0.y + u * dy - ry[i]);
      if (d < best_seg) {
        best_seg = d;
        kappa = p0.kappa + u * (p1.kappa - p0.kappa);
      }
    }
    out.push_back(kappa);
  }
  return out;
}

std::string figure(const std::string& svg, const std::string& caption) {
  return fmt::format("<figure>{}<figcaption>{}</figcaption></figure>\n", svg, escapeXml(caption));
}

}  // namespace

std::string formatMetric(const Json& value) {
  if (value.is_number()) return formatSignificant(value.get<double>(), 4);
  if (value.is_boolean()) return value.get<bool>() ? "true" : "false";
  if (value.is_string()) return value.get<std::string>();
  return "-";
}

std::string ReportContext::nextId(const std::string& prefix) { return fmt::format("{}-{}", slug(prefix), ++next_id_); }

const std::vector<Footprint>* ReportContext::worldFootprintsFor(const std::string& world, std::string* error) {
  if (auto it = worlds_.find(world); it != worlds_.end()) return &it->second;
  if (auto it = world_errors_.find(world); it != world_errors_.end()) {
    *error = it->second;
    return nullptr;
  }
  try {
    auto fps = worldFootprints(sim::resolveWorldFile(world));
    return &worlds_.emplace(world, std::move(fps)).first->second;
  } catch (const core::ConfigError& e) {
    world_errors_[world] = e.what();
    *error = e.what();
    return nullptr;
  }
}

Section runSection(const batch::CaseRecord& run, ReportContext& ctx, int level) {
  const Json& r = run.result;
  const std::string name = stringOr(r, "scenario", run.id);
  const bool pass = r.value("pass", false);
  const std::string status = stringOr(r, "status", "?");
  const std::string anchor = "run-" + slug(name);
  const std::string h = fmt::format("h{}", level);
  Section s;
  s.html += fmt::format(R"(<section class="run" id="{}">)", escapeXml(anchor));
  s.html += fmt::format("<{0}>{1} {2}</{0}>\n", h, escapeXml(name), badge(pass));
  const double sim_s = numberOr(r, "sim_time_s", 0), wall_s = numberOr(r, "wall_time_s", 0);
  std::string meta = fmt::format("seed {} · status {} · {:.1f} s simulated in {:.2f} s ({:.0f}× real time)", run.seed,
                                 status, sim_s, wall_s, numberOr(r, "real_time_factor", 0));
  if (r.contains("version")) meta += " · carbench " + formatMetric(r["version"]);
  if (r.contains("config_sha256") && r["config_sha256"].is_string()) {
    meta += " · config " + r["config_sha256"].get<std::string>().substr(0, 12);
  }
  if (!run.folder.empty()) meta += " · " + run.folder;
  s.html += fmt::format(R"(<p class="meta">{}</p>)", escapeXml(meta));
  if (status != "ok") {
    s.html += fmt::format(R"(<p class="error">The run failed: {}</p>)", escapeXml(stringOr(r, "reason", "no reason given")));
  }

  // config.json: the world, the components, the path.
  Json config;
  const fs::path folder(run.folder);
  const fs::path config_file = folder / "config.json";
  if (!run.folder.empty() && fs::is_regular_file(config_file)) {
    try {
      config = core::loadJsonFile(config_file.string());
    } catch (const core::ConfigError& e) {
      ctx.warn(e.what());
      s.html += fmt::format(R"(<p class="note">config.json could not be read: {}</p>)", escapeXml(e.what()));
    }
  }
  const std::string world = config.is_object() && config.contains("world") ? stringOr(config["world"], "file", "") : "";
  if (config.is_object()) {
    const std::string description = stringOr(config, "description", "");
    if (!description.empty()) s.html += fmt::format("<p>{}</p>", escapeXml(description));
    std::string comps = fmt::format("world <b>{}</b>", escapeXml(world.empty() ? "?" : world));
    if (config.contains("controller")) comps += fmt::format(" · controller <b>{}</b>", escapeXml(stringOr(config["controller"], "type", "?")));
    if (config.contains("estimator")) comps += fmt::format(" · estimator <b>{}</b>", escapeXml(stringOr(config["estimator"], "type", "?")));
    if (config.contains("path")) {
      const Json& p = config["path"];
      if (p.contains("target_speed_mps")) comps += fmt::format(" · target speed {} m/s", formatMetric(p["target_speed_mps"]));
    }
    if (config.contains("duration_s")) comps += fmt::format(" · duration limit {} s", formatMetric(config["duration_s"]));
    s.html += fmt::format(R"(<p class="meta">{}</p>)", comps);
  }

  // trajectory.csv: the plots.
  TrajectoryTable traj;
  bool have_traj = false;
  const fs::path traj_file = folder / "trajectory.csv";
  if (!run.folder.empty() && fs::is_regular_file(traj_file)) {
    try {
      traj = readTrajectoryCsv(traj_file.string());
      have_traj = traj.rows > 0 && traj.has("t") && traj.has("truth_x") && traj.has("truth_y");
      if (!have_traj) {
        s.html += R"(<p class="note">trajectory.csv has no rows (or lacks t, truth_x, truth_y): no plots.</p>)";
      }
    } catch (const core::ConfigError& e) {
      ctx.warn(e.what());
      s.html += fmt::format(R"(<p class="error">trajectory.csv could not be read: {}</p>)", escapeXml(e.what()));
    }
  } else {
    s.html += R"(<p class="note">No trajectory.csv beside result.json: no plots for this run.</p>)";
  }

  const auto criteria = criteriaOf(r);
  const Json metrics = r.contains("metrics") && r["metrics"].is_object() ? r["metrics"] : Json::object();

  if (have_traj) {
    const auto& t = traj.column("t");
    auto col = [&](const char* c) -> std::vector<double> {
      return traj.has(c) ? traj.column(c) : std::vector<double>(traj.rows, std::numeric_limits<double>::quiet_NaN());
    };
    const auto tx = col("truth_x"), ty = col("truth_y"), tyaw = col("truth_yaw");
    const auto ex = col("est_x"), ey = col("est_y"), eyaw = col("est_yaw");
    const auto rx = col("ref_x"), ry = col("ref_y");

    // The reference path: regenerated from config.json's "path" (the whole path, also the part
    // the car never reached); failing that, the reference points the scorer projected onto.
    core::Path path;
    if (config.is_object() && config.contains("path")) {
      try {
        path = planning::generatePath(planning::readPathSpec(config["path"], config_file.string()));
      } catch (const std::exception& e) {
        ctx.warn(fmt::format("{}: the reference path could not be regenerated ({}); drawing the projected reference points",
                             config_file.string(), e.what()));
        path = {};
      }
    }
    std::vector<double> px, py;
    if (!path.empty()) {
      for (const auto& p : path.points) {
        px.push_back(p.x);
        py.push_back(p.y);
      }
    } else {
      px = rx;
      py = ry;
    }

    Bounds data;
    for (std::size_t i = 0; i < traj.rows; ++i) {
      data.add(tx[i], ty[i]);
      data.add(ex[i], ey[i]);
    }
    for (std::size_t i = 0; i < px.size(); ++i) data.add(px[i], py[i]);

    std::vector<Shape> shapes;
    std::string world_note;
    if (!world.empty()) {
      std::string error;
      if (const auto* fps = ctx.worldFootprintsFor(world, &error)) {
        shapes = footprintShapes(*fps);
      } else {
        ctx.warn(fmt::format("run {}: world '{}' not drawn: {}", name, world, error));
        world_note = fmt::format("The world '{}' could not be loaded, so its obstacles are not drawn: {}", world, error);
      }
    }
    Bounds all = data;
    for (const auto& sh : shapes) {
      if (sh.radius > 0) {
        all.add(sh.centre.x - sh.radius, sh.centre.y - sh.radius);
        all.add(sh.centre.x + sh.radius, sh.centre.y + sh.radius);
      }
      for (const auto& p : sh.polygon) all.add(p.x, p.y);
    }

    auto planSpec = [&](const std::string& title, const std::string& subtitle) {
      PlotSpec p;
      p.id = ctx.nextId(name + "-plan");
      p.title = title;
      p.subtitle = subtitle;
      p.x.label = "x [m] (world frame)";
      p.y.label = "y [m]";
      p.equal_aspect = true;
      p.width = 1040;
      p.max_plot_height = 620;
      p.shapes = shapes;
      p.shapes_label = shapes.empty() ? "" : "walls and obstacles (" + world + ")";
      p.series.push_back({"reference path", px, py, kReferenceColour, 2.2, "7 4", 0.8, false});
      p.series.push_back({"true trajectory", tx, ty, kTruthColour, 1.8, "", 1.0, false});
      p.series.push_back({"estimated trajectory (" + (config.is_object() && config.contains("estimator")
                                                          ? stringOr(config["estimator"], "type", "estimator")
                                                          : std::string("estimator")) + ")",
                          ex, ey, kEstimateColour, 1.4, "3 2", 0.95, false});
      p.markers.push_back({{tx.front(), ty.front()}, "start", "#2e7d32", "circle"});
      p.markers.push_back({{tx.back(), ty.back()}, "end", "#c62828", "square"});
      return p;
    };
    const std::string errs = fmt::format("lateral RMS {} m, max {} m; estimate off by {} m RMS",
                                         metrics.contains("lateral_rms_m") ? formatMetric(metrics["lateral_rms_m"]) : "-",
                                         metrics.contains("lateral_max_m") ? formatMetric(metrics["lateral_max_m"]) : "-",
                                         metrics.contains("est_position_rms_m") ? formatMetric(metrics["est_position_rms_m"]) : "-");
    s.html += figure(renderPlot(planSpec("Plan view: reference path, true and estimated trajectory",
                                         fmt::format("Seen from above, equal axes (a metre is as long in x as in y); {}", errs))),
                     "The whole world and the run. The true trajectory is ground truth from the simulator; the "
                     "estimated one is what the robot's estimator believed.");
    if (!world_note.empty()) s.html += fmt::format(R"(<p class="note">{}</p>)", escapeXml(world_note));
    if (!shapes.empty() && !data.empty() && (all.w() > 1.6 * std::max(data.w(), 0.5) || all.h() > 1.6 * std::max(data.h(), 0.5))) {
      PlotSpec close = planSpec("Plan view, close-up of the run", "Equal axes; the same curves, zoomed to where the car drove");
      const double pad = std::max(0.25, 0.08 * std::max(data.w(), data.h()));
      close.x.has_min = close.x.has_max = close.y.has_min = close.y.has_max = true;
      close.x.min = data.x0 - pad;
      close.x.max = data.x1 + pad;
      close.y.min = data.y0 - pad;
      close.y.max = data.y1 + pad;
      close.max_plot_height = 560;
      s.html += figure(renderPlot(close), "Zoomed so the gap between the reference path and the trajectories is visible.");
    }

    auto timeSpec = [&](const std::string& what, const std::string& title, const std::string& subtitle,
                        const std::string& ylabel) {
      PlotSpec p;
      p.id = ctx.nextId(name + "-" + what);
      p.title = title;
      p.subtitle = subtitle;
      p.x.label = "simulated time [s]";
      p.x.has_min = p.x.has_max = true;
      p.x.min = t.front();
      p.x.max = t.back() > t.front() ? t.back() : t.front() + 1.0;
      p.y.label = ylabel;
      p.y.include_zero = true;
      p.width = 1040;
      p.height = 270;
      return p;
    };

    // Lateral error.
    {
      PlotSpec p = timeSpec("lateral", "Lateral error over time",
                            fmt::format("Signed distance of the true position from the path, positive = left of it; RMS {} m, max |e| {} m",
                                        metrics.contains("lateral_rms_m") ? formatMetric(metrics["lateral_rms_m"]) : "-",
                                        metrics.contains("lateral_max_m") ? formatMetric(metrics["lateral_max_m"]) : "-"),
                            "lateral error [m]");
      p.hlines.push_back({0.0, "", "#888888", ""});
      if (auto it = criteria.find("lateral_max_m"); it != criteria.end()) {
        for (const auto& c : it->second) {
          p.hlines.push_back({c.expected, fmt::format("criterion |e| {}", c.text), "#c62828", "5 4"});
          p.hlines.push_back({-c.expected, "", "#c62828", "5 4"});
        }
      }
      p.series.push_back({"lateral error (truth)", t, col("lateral_error"), kTruthColour, 1.5, "", 1.0, false});
      s.html += figure(renderPlot(p), "The scored part of the run (after the car's start delay).");
    }
    // Yaw error.
    {
      PlotSpec p = timeSpec("yaw", "Yaw error over time",
                            fmt::format("Heading error to the path (RMS {} rad) and the estimator's yaw error (RMS {} rad)",
                                        metrics.contains("yaw_rms_rad") ? formatMetric(metrics["yaw_rms_rad"]) : "-",
                                        metrics.contains("est_yaw_rms_rad") ? formatMetric(metrics["est_yaw_rms_rad"]) : "-"),
                            "angle [rad]");
      std::vector<double> est_err(traj.rows);
      for (std::size_t i = 0; i < traj.rows; ++i) est_err[i] = core::angleDiff(eyaw[i], tyaw[i]);
      p.hlines.push_back({0.0, "", "#888888", ""});
      if (auto it = criteria.find("yaw_max_rad"); it != criteria.end()) {
        for (const auto& c : it->second) p.hlines.push_back({c.expected, fmt::format("criterion {}", c.text), "#c62828", "5 4"});
      }
      p.series.push_back({"heading error to the path (true yaw, >= 0)", t, col("yaw_error"), kTruthColour, 1.5, "", 1.0, false});
      p.series.push_back({"yaw estimation error (estimated - true)", t, est_err, kEstimateColour, 1.3, "", 0.9, false});
      s.html += figure(renderPlot(p), "Angles in radians (0.1 rad = 5.7 degrees).");
    }
    // Commanded yaw rate.
    {
      PlotSpec p = timeSpec("omega", "Commanded yaw rate over time",
                            fmt::format("The controller's omega; std {} rad/s (cmd_jitter_std_rad_s, below 0.15 is healthy), "
                                        "std of omega - v*kappa {} rad/s",
                                        metrics.contains("cmd_jitter_std_rad_s") ? formatMetric(metrics["cmd_jitter_std_rad_s"]) : "-",
                                        metrics.contains("cmd_jitter_excess_rad_s") ? formatMetric(metrics["cmd_jitter_excess_rad_s"]) : "-"),
                            "yaw rate [rad/s]");
      p.hlines.push_back({0.0, "", "#888888", ""});
      if (!path.empty() && traj.has("cmd_v")) {
        const auto kappa = referenceCurvature(path, rx, ry);
        const auto& v = traj.column("cmd_v");
        std::vector<double> feed(traj.rows);
        for (std::size_t i = 0; i < traj.rows; ++i) feed[i] = v[i] * kappa[i];
        p.series.push_back({"v * kappa: the yaw rate the path asks for at the commanded speed", t, feed, "#888888", 1.6,
                            "6 3", 1.0, false});
      }
      p.series.push_back({"commanded omega", t, col("cmd_omega"), kTruthColour, 1.3, "", 1.0, false});
      s.html += figure(renderPlot(p), "Commands as published by the controller (before the driver's queue and the motors).");
    }
  }

  // The metric table: criteria first, then the rest in name order.
  Table table;
  table.headers = {"metric", "value", "unit", "criterion", "verdict", "meaning"};
  table.numeric = {false, true, false, false, false, false};
  table.cls = "metrics";
  std::vector<std::vector<std::string>> md_rows;
  std::vector<std::string> names;
  for (const auto& [k, v] : criteria) {
    if (std::find(names.begin(), names.end(), k) == names.end()) names.push_back(k);
  }
  for (auto it = metrics.begin(); it != metrics.end(); ++it) {
    if (std::find(names.begin(), names.end(), it.key()) == names.end()) names.push_back(it.key());
  }
  for (const auto& k : names) {
    const MetricInfo info = metricInfo(k);
    const std::string value = metrics.contains(k) ? formatMetric(metrics[k]) : "-";
    std::string crit, verdict;
    bool all_pass = true, any = false;
    if (auto it = criteria.find(k); it != criteria.end()) {
      for (const auto& c : it->second) {
        crit += (crit.empty() ? "" : ", ") + c.text;
        all_pass = all_pass && c.pass;
        any = true;
      }
      verdict = all_pass ? "pass" : "FAIL";
    }
    std::vector<Cell> row{{k, "", "", "", ""},
                          {value, "", "", "", ""},
                          {info.unit, "", "", "", ""},
                          {crit, "", "", "", ""},
                          {verdict, "", any ? (all_pass ? "pass" : "fail") : "", "", ""},
                          {info.description, "", "meaning", "", ""}};
    table.rows.push_back(std::move(row));
    table.row_classes.push_back(any ? (all_pass ? "crit-pass" : "crit-fail") : "");
    md_rows.push_back({k, value, info.unit, crit, any ? (all_pass ? "pass" : "**FAIL**") : ""});
  }
  s.html += fmt::format("<{0}>Metrics and criteria</{0}>\n", level == 1 ? "h2" : "h3");
  s.html += renderHtmlTable(table);
  s.html += "</section>\n";

  s.markdown += fmt::format("{} {} (seed {}): {}\n\n", level == 1 ? "#" : "##", name, run.seed, pass ? "PASS" : "FAIL");
  s.markdown += fmt::format("status {}{}; {:.1f} s simulated in {:.2f} s{}\n\n", status,
                            status == "ok" ? "" : " (" + stringOr(r, "reason", "") + ")", sim_s, wall_s,
                            world.empty() ? "" : "; world " + world);
  s.markdown += markdownTable({"metric", "value", "unit", "criterion", "verdict"}, md_rows, {false, true, false, false, false});
  s.markdown += "\n";
  return s;
}

Section suiteSections(const batch::ResultsFolder& suite, ReportContext& ctx) {
  Section s;
  std::size_t passed = 0;
  for (const auto& c : suite.cases) passed += c.result.value("pass", false) ? 1 : 0;
  const bool all = passed == suite.cases.size();
  s.html += fmt::format(R"(<p>{} <b>{} of {}</b> scenarios pass their criteria.</p>)",
                        badge(all, "ALL PASS", "FAILURES"), passed, suite.cases.size());
  const std::vector<std::string> cols = {"lateral_rms_m", "lateral_max_m", "yaw_rms_rad", "cmd_jitter_std_rad_s",
                                         "est_position_rms_m", "completed"};
  Table t;
  t.headers = {"scenario", "result"};
  t.numeric = {false, false};
  for (const auto& c : cols) {
    const auto info = metricInfo(c);
    t.headers.push_back(info.unit.empty() ? c : fmt::format("{} [{}]", c, info.unit));
    t.header_titles.resize(t.headers.size());
    t.header_titles.back() = info.description;
    t.numeric.push_back(true);
  }
  t.headers.push_back("failed criteria / reason");
  t.numeric.push_back(false);
  t.sortable = true;
  t.cls = "summary";
  std::vector<std::vector<std::string>> md;
  std::vector<std::string> md_headers = {"scenario", "result"};
  md_headers.insert(md_headers.end(), cols.begin(), cols.end());
  md_headers.push_back("failed criteria / reason");
  for (const auto& c : suite.cases) {
    const Json& r = c.result;
    const bool pass = r.value("pass", false);
    const std::string name = stringOr(r, "scenario", c.id);
    std::vector<Cell> row;
    row.push_back({name, fmt::format(R"(<a href="#run-{}">{}</a>)", escapeXml(slug(name)), escapeXml(name)), "", name, ""});
    row.push_back({pass ? "pass" : "FAIL", "", pass ? "pass" : "fail", pass ? "1" : "0", ""});
    std::vector<std::string> mdrow = {name, pass ? "pass" : "**FAIL**"};
    const Json metrics = r.contains("metrics") && r["metrics"].is_object() ? r["metrics"] : Json::object();
    for (const auto& m : cols) {
      const bool has = metrics.contains(m) && metrics[m].is_number();
      row.push_back({has ? formatMetric(metrics[m]) : "-", "", "", has ? formatSignificant(metrics[m].get<double>(), 10) : "", ""});
      mdrow.push_back(has ? formatMetric(metrics[m]) : "-");
    }
    std::string failed;
    if (stringOr(r, "status", "ok") != "ok") failed = "run failed: " + stringOr(r, "reason", "");
    for (const auto& [metric, views] : criteriaOf(r)) {
      for (const auto& v : views) {
        if (!v.pass) {
          const std::string actual = metrics.contains(metric) ? formatMetric(metrics[metric]) : "-";
          failed += fmt::format("{}{} {} (actual {})", failed.empty() ? "" : "; ", metric, v.text, actual);
        }
      }
    }
    row.push_back({failed, "", "", "", ""});
    mdrow.push_back(failed);
    t.rows.push_back(std::move(row));
    t.row_classes.push_back(pass ? "" : "v-regressed");
    md.push_back(std::move(mdrow));
  }
  s.html += "<h2>Summary</h2>\n" + renderHtmlTable(t);
  s.markdown += fmt::format("{} of {} scenarios pass their criteria.\n\n", passed, suite.cases.size());
  s.markdown += markdownTable(md_headers, md, {false, false, true, true, true, true, true, true, false}) + "\n";
  for (const auto& c : suite.cases) {
    Section run = runSection(c, ctx, 2);
    s.html += run.html;
    s.markdown += run.markdown;
  }
  return s;
}

}  // namespace carbench::report
