// The run section (also used once per scenario of a suite) and the suite summary.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>

#include <fmt/format.h>

#include "core/angles.h"
#include "core/error.h"
#include "core/files.h"
#include "planning/trajectory.h"
#include "report/html.h"
#include "report/sections.h"
#include "report/svg_plot.h"
#include "report/trajectory_csv.h"
#include "sim/world.h"
#include "scenario/results.h"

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

// A metric of the run as table text, "-" when the run lacks it.
std::string metricText(const Json& metrics, const char* key) {
  return metrics.contains(key) ? formatMetric(metrics[key]) : "-";
}

// result.json's "metrics" object (an empty one when it has none).
Json metricsOf(const Json& result) {
  return result.contains("metrics") && result["metrics"].is_object() ? result["metrics"] : Json::object();
}

// What the parts of one run's section read: result.json, config.json and what follows from them.
struct RunView {
  const batch::CaseRecord& run;
  std::string name;
  std::string status;
  bool pass = false;
  Json config;                 // null when the folder has none (or it does not load)
  fs::path config_file;
  std::string world;           // config.json's world.file, or empty
  std::map<std::string, std::vector<CriterionView>> criteria;
  Json metrics;                // an object
};

// The run's title with its badge, the line of run facts, and why it failed.
void addRunHeader(const RunView& v, int level, Section& s) {
  const Json& r = v.run.result;
  const std::string h = fmt::format("h{}", level);
  s.html += fmt::format(R"(<section class="run" id="{}">)", escapeXml("run-" + slug(v.name)));
  s.html += fmt::format("<{0}>{1} {2}</{0}>\n", h, escapeXml(v.name), badge(v.pass));
  std::string meta = fmt::format("seed {} · status {} · {:.1f} s simulated in {:.2f} s ({:.0f}× real time)", v.run.seed,
                                 v.status, numberOr(r, "sim_time_s", 0), numberOr(r, "wall_time_s", 0),
                                 numberOr(r, "real_time_factor", 0));
  if (r.contains("version")) meta += " · carbench " + formatMetric(r["version"]);
  if (r.contains("config_sha256") && r["config_sha256"].is_string()) {
    meta += " · config " + r["config_sha256"].get<std::string>().substr(0, 12);
  }
  if (!v.run.folder.empty()) meta += " · " + v.run.folder;
  s.html += fmt::format(R"(<p class="meta">{}</p>)", escapeXml(meta));
  if (v.status != "ok") {
    s.html += fmt::format(R"(<p class="error">The run failed: {}</p>)", escapeXml(stringOr(r, "reason", "no reason given")));
  }
}

// config.json beside result.json: the world, the components, the path. Null when there is
// none; a note in the page when it does not load.
Json loadConfig(const RunView& v, ReportContext& ctx, Section& s) {
  if (v.run.folder.empty() || !core::isFile(v.config_file)) return Json();
  try {
    return core::loadJsonFile(v.config_file.string());
  } catch (const core::ConfigError& e) {
    ctx.warn(e.what());
    s.html += fmt::format(R"(<p class="note">config.json could not be read: {}</p>)", escapeXml(e.what()));
  }
  return Json();
}

// A goal (navigation) run: the planner section says so, or the result has navigation outcomes.
bool isNavigation(const RunView& v) {
  const bool planner = v.config.is_object() && v.config.contains("planner") &&
                       stringOr(v.config["planner"], "type", "") == "navigation";
  return planner || v.metrics.contains("nav_success");
}

// Metrics of path tracking that say nothing about a navigation run: "completed" is whether the
// path tracker finished a path, and in a navigation run no path tracker runs (nav_success is
// the outcome).
bool shownFor(const RunView& v, const std::string& metric) { return !(metric == "completed" && isNavigation(v)); }

// The scenario's description and one line of its world and components.
void addComponents(const RunView& v, Section& s) {
  const Json& config = v.config;
  if (!config.is_object()) return;
  const std::string description = stringOr(config, "description", "");
  if (!description.empty()) s.html += fmt::format("<p>{}</p>", escapeXml(description));
  std::string comps = fmt::format("world <b>{}</b>", escapeXml(v.world.empty() ? "?" : v.world));
  if (isNavigation(v)) {
    // The navigator drives: A* (replanned) to the goal and the DWA on the plan; the
    // controller section's path tracker is not used.
    const Json& planner = config["planner"];
    comps += fmt::format(" · driven by the <b>navigator</b>: A* global planner{}, <b>DWA</b> local planner ({} sampling) to the goal",
                         planner.contains("replan_period_s") ? fmt::format(" replanned every {} s", formatMetric(planner["replan_period_s"])) : "",
                         escapeXml(planner.contains("dwa") ? stringOr(planner["dwa"], "sampling", "?") : "?"));
  } else if (config.contains("controller")) {
    comps += fmt::format(" · controller <b>{}</b>", escapeXml(stringOr(config["controller"], "type", "?")));
  }
  if (config.contains("estimator")) comps += fmt::format(" · estimator <b>{}</b>", escapeXml(stringOr(config["estimator"], "type", "?")));
  if (config.contains("path")) {
    const Json& p = config["path"];
    if (p.contains("target_speed_mps")) comps += fmt::format(" · target speed {} m/s", formatMetric(p["target_speed_mps"]));
  }
  if (config.contains("duration_s")) comps += fmt::format(" · duration limit {} s", formatMetric(config["duration_s"]));
  s.html += fmt::format(R"(<p class="meta">{}</p>)", comps);
}

// trajectory.csv beside result.json; false (with a note in the page) when there is nothing to plot.
bool loadTrajectory(const RunView& v, ReportContext& ctx, TrajectoryTable* traj, Section& s) {
  const fs::path traj_file = fs::path(v.run.folder) / "trajectory.csv";
  if (v.run.folder.empty() || !core::isFile(traj_file)) {
    s.html += R"(<p class="note">No trajectory.csv beside result.json: no plots for this run.</p>)";
    return false;
  }
  try {
    *traj = readTrajectoryCsv(traj_file.string());
    const bool have = traj->rows > 0 && traj->has("t") && traj->has("truth_x") && traj->has("truth_y");
    if (!have) s.html += R"(<p class="note">trajectory.csv has no rows (or lacks t, truth_x, truth_y): no plots.</p>)";
    return have;
  } catch (const core::ConfigError& e) {
    ctx.warn(e.what());
    s.html += fmt::format(R"(<p class="error">trajectory.csv could not be read: {}</p>)", escapeXml(e.what()));
  }
  return false;
}

// What the plots of one run draw: trajectory columns, the reference path, the world.
struct RunPlots {
  const TrajectoryTable& traj;
  std::vector<double> t, tx, ty, tyaw, ex, ey, eyaw, rx, ry;
  core::Path path;          // regenerated from config.json; empty when that failed
  std::vector<double> px, py;  // the reference path as drawn
  std::vector<Shape> shapes;   // the world's walls and obstacles
  std::string world_note;      // why the world is not drawn
  Bounds data;                 // the trajectories and the reference path
  Bounds all;                  // and the world

  // A column; all NaN when trajectory.csv lacks it.
  std::vector<double> col(const char* c) const {
    return traj.has(c) ? traj.column(c) : std::vector<double>(traj.rows, std::numeric_limits<double>::quiet_NaN());
  }
};

// The reference path: regenerated from config.json's "path" (the whole path, also the part the
// car never reached); failing that, the reference points the scorer projected onto.
void setReferencePath(const RunView& v, ReportContext& ctx, RunPlots& p) {
  if (v.config.is_object() && v.config.contains("path")) {
    try {
      p.path = planning::generatePath(planning::readPathSpec(v.config["path"], v.config_file.string()));
    } catch (const std::exception& e) {
      ctx.warn(fmt::format("{}: the reference path could not be regenerated ({}); drawing the projected reference points",
                           v.config_file.string(), e.what()));
      p.path = {};
    }
  }
  if (p.path.empty()) {
    p.px = p.rx;
    p.py = p.ry;
    return;
  }
  for (const auto& q : p.path.points) {
    p.px.push_back(q.x);
    p.py.push_back(q.y);
  }
}

// The world's footprints (a note instead when it does not load) and the bounds of everything.
void setWorld(const RunView& v, ReportContext& ctx, RunPlots& p) {
  for (std::size_t i = 0; i < p.traj.rows; ++i) {
    p.data.add(p.tx[i], p.ty[i]);
    p.data.add(p.ex[i], p.ey[i]);
  }
  for (std::size_t i = 0; i < p.px.size(); ++i) p.data.add(p.px[i], p.py[i]);
  if (!v.world.empty()) {
    std::string error;
    if (const auto* fps = ctx.worldFootprintsFor(v.world, &error)) {
      p.shapes = footprintShapes(*fps);
    } else {
      ctx.warn(fmt::format("run {}: world '{}' not drawn: {}", v.name, v.world, error));
      p.world_note = fmt::format("The world '{}' could not be loaded, so its obstacles are not drawn: {}", v.world, error);
    }
  }
  p.all = p.data;
  for (const auto& sh : p.shapes) {
    if (sh.radius > 0) {
      p.all.add(sh.centre.x - sh.radius, sh.centre.y - sh.radius);
      p.all.add(sh.centre.x + sh.radius, sh.centre.y + sh.radius);
    }
    for (const auto& q : sh.polygon) p.all.add(q.x, q.y);
  }
}

RunPlots runPlots(const RunView& v, const TrajectoryTable& traj, ReportContext& ctx) {
  RunPlots p{traj, traj.column("t"), {}, {}, {}, {}, {}, {}, {}, {}, {}, {}, {}, {}, {}, {}, {}};
  p.tx = p.col("truth_x");
  p.ty = p.col("truth_y");
  p.tyaw = p.col("truth_yaw");
  p.ex = p.col("est_x");
  p.ey = p.col("est_y");
  p.eyaw = p.col("est_yaw");
  p.rx = p.col("ref_x");
  p.ry = p.col("ref_y");
  setReferencePath(v, ctx, p);
  setWorld(v, ctx, p);
  return p;
}

// A plan view (equal axes) of the world, the reference path and both trajectories.
PlotSpec planSpec(const RunView& v, const RunPlots& d, ReportContext& ctx, const std::string& title,
                  const std::string& subtitle) {
  PlotSpec p;
  p.id = ctx.nextId(v.name + "-plan");
  p.title = title;
  p.subtitle = subtitle;
  p.x.label = "x [m] (world frame)";
  p.y.label = "y [m]";
  p.equal_aspect = true;
  p.width = 1040;
  p.max_plot_height = 620;
  p.shapes = d.shapes;
  p.shapes_label = d.shapes.empty() ? "" : "walls and obstacles (" + v.world + ")";
  p.series.push_back({"reference path", d.px, d.py, kReferenceColour, 2.2, "7 4", 0.8, false});
  p.series.push_back({"true trajectory", d.tx, d.ty, kTruthColour, 1.8, "", 1.0, false});
  p.series.push_back({"estimated trajectory (" + (v.config.is_object() && v.config.contains("estimator")
                                                      ? stringOr(v.config["estimator"], "type", "estimator")
                                                      : std::string("estimator")) + ")",
                      d.ex, d.ey, kEstimateColour, 1.4, "3 2", 0.95, false});
  p.markers.push_back({{d.tx.front(), d.ty.front()}, "start", "#2e7d32", "circle"});
  p.markers.push_back({{d.tx.back(), d.ty.back()}, "end", "#c62828", "square"});
  return p;
}

// The whole world, and a close-up when the world is much larger than where the car drove.
void addPlanViews(const RunView& v, const RunPlots& d, ReportContext& ctx, Section& s) {
  const std::string errs = fmt::format("lateral RMS {} m, max {} m; estimate off by {} m RMS",
                                       metricText(v.metrics, "lateral_rms_m"), metricText(v.metrics, "lateral_max_m"),
                                       metricText(v.metrics, "est_position_rms_m"));
  s.html += figure(renderPlot(planSpec(v, d, ctx, "Plan view: reference path, true and estimated trajectory",
                                       fmt::format("Seen from above, equal axes (a metre is as long in x as in y); {}", errs))),
                   "The whole world and the run. The true trajectory is ground truth from the simulator; the "
                   "estimated one is what the robot's estimator believed.");
  if (!d.world_note.empty()) s.html += fmt::format(R"(<p class="note">{}</p>)", escapeXml(d.world_note));
  const Bounds& data = d.data;
  if (d.shapes.empty() || data.empty() ||
      !(d.all.w() > 1.6 * std::max(data.w(), 0.5) || d.all.h() > 1.6 * std::max(data.h(), 0.5))) {
    return;
  }
  PlotSpec close = planSpec(v, d, ctx, "Plan view, close-up of the run", "Equal axes; the same curves, zoomed to where the car drove");
  const double pad = std::max(0.25, 0.08 * std::max(data.w(), data.h()));
  close.x.has_min = close.x.has_max = close.y.has_min = close.y.has_max = true;
  close.x.min = data.x0 - pad;
  close.x.max = data.x1 + pad;
  close.y.min = data.y0 - pad;
  close.y.max = data.y1 + pad;
  close.max_plot_height = 560;
  s.html += figure(renderPlot(close), "Zoomed to where the car drove: centimetre gaps between the reference path and the "
                                      "trajectories show here; millimetre gaps in the error-magnified view below.");
}

// The largest distance of the true and estimated positions from their reference points.
double largestGap(const RunPlots& d) {
  double gap = 0;
  for (std::size_t i = 0; i < d.traj.rows; ++i) {
    const double t = std::hypot(d.tx[i] - d.rx[i], d.ty[i] - d.ry[i]), e = std::hypot(d.ex[i] - d.rx[i], d.ey[i] - d.ry[i]);
    if (std::isfinite(t)) gap = std::max(gap, t);
    if (std::isfinite(e)) gap = std::max(gap, e);
  }
  return gap;
}

// A gain of 1, 2 or 5 times a power of ten, at most `want`.
double niceGain(double want) {
  const double mag = std::pow(10.0, std::floor(std::log10(want)));
  const double f = want / mag;
  return (f >= 5 ? 5.0 : f >= 2 ? 2.0 : 1.0) * mag;
}

// `gain` times the offset of (x, y) from the reference points, added to them.
std::pair<std::vector<double>, std::vector<double>> magnified(const RunPlots& d, const std::vector<double>& x,
                                                              const std::vector<double>& y, double gain) {
  std::vector<double> mx(d.traj.rows), my(d.traj.rows);
  for (std::size_t i = 0; i < d.traj.rows; ++i) {
    mx[i] = d.rx[i] + gain * (x[i] - d.rx[i]);
    my[i] = d.ry[i] + gain * (y[i] - d.ry[i]);
  }
  return {mx, my};
}

// The reference points with the true and estimated positions drawn `gain` times as far from
// them as they were, so that a gap of millimetres shows at the scale of the run (the plain plan
// views draw a 3 mm gap as a fraction of a pixel). Left out when the gap is visible anyway.
void addMagnifiedErrorView(const RunView& v, const RunPlots& d, ReportContext& ctx, Section& s) {
  const double gap = largestGap(d);
  const double extent = std::max({d.data.w(), d.data.h(), 0.5});
  if (!(gap > 0) || d.traj.rows < 2) return;
  const double gain = niceGain(0.08 * extent / gap);  // the largest gap about 8% of the run's extent
  if (gain < 2) return;
  PlotSpec p;
  p.id = ctx.nextId(v.name + "-error-magnified");
  p.title = fmt::format("Tracking error magnified ×{}", formatSignificant(gain, 3));
  p.subtitle = fmt::format("Each true (and estimated) position is drawn {0} times as far from its reference point as it was: "
                           "the largest gap, {1} mm, shows as {2} m. Equal axes; walls left out (the magnified curves are not "
                           "where the car was).",
                           formatSignificant(gain, 3), formatSignificant(1e3 * gap, 3), formatSignificant(gain * gap, 3));
  p.x.label = "x [m] (world frame; offsets magnified)";
  p.y.label = "y [m]";
  p.equal_aspect = true;
  p.max_plot_height = 560;
  const auto [tx, ty] = magnified(d, d.tx, d.ty, gain);
  const auto [ex, ey] = magnified(d, d.ex, d.ey, gain);
  p.series.push_back({"reference point of each sample", d.rx, d.ry, kReferenceColour, 2.0, "7 4", 0.8, false});
  p.series.push_back({fmt::format("true trajectory (error ×{})", formatSignificant(gain, 3)), tx, ty, kTruthColour, 1.8, "", 1.0, false});
  p.series.push_back({fmt::format("estimated trajectory (error ×{})", formatSignificant(gain, 3)), ex, ey, kEstimateColour, 1.4,
                      "3 2", 0.95, false});
  s.html += figure(renderPlot(p), fmt::format("Error-magnified plan view: offsets from the path ×{}, positions along it true to scale.",
                                              formatSignificant(gain, 3)));
}

// A plot over the run's simulated time, y axis including zero, with a zero line.
PlotSpec timeSpec(const RunView& v, const RunPlots& d, ReportContext& ctx, const std::string& what,
                  const std::string& title, const std::string& subtitle, const std::string& ylabel) {
  PlotSpec p;
  p.id = ctx.nextId(v.name + "-" + what);
  p.title = title;
  p.subtitle = subtitle;
  p.x.label = "simulated time [s]";
  p.x.has_min = p.x.has_max = true;
  p.x.min = d.t.front();
  p.x.max = d.t.back() > d.t.front() ? d.t.back() : d.t.front() + 1.0;
  p.y.label = ylabel;
  p.y.include_zero = true;
  p.width = 1040;
  p.height = 270;
  p.hlines.push_back({0.0, "", "#888888", ""});
  return p;
}

void addLateralPlot(const RunView& v, const RunPlots& d, ReportContext& ctx, Section& s) {
  PlotSpec p = timeSpec(v, d, ctx, "lateral", "Lateral error over time",
                        fmt::format("Signed distance of the true position from the path, positive = left of it; RMS {} m, max |e| {} m",
                                    metricText(v.metrics, "lateral_rms_m"), metricText(v.metrics, "lateral_max_m")),
                        "lateral error [m]");
  if (auto it = v.criteria.find("lateral_max_m"); it != v.criteria.end()) {
    for (const auto& c : it->second) {
      p.hlines.push_back({c.expected, fmt::format("criterion |e| {}", c.text), "#c62828", "5 4"});
      p.hlines.push_back({-c.expected, "", "#c62828", "5 4"});
    }
  }
  p.series.push_back({"lateral error (truth)", d.t, d.col("lateral_error"), kTruthColour, 1.5, "", 1.0, false});
  s.html += figure(renderPlot(p), "The scored part of the run (after the car's start delay).");
}

void addYawPlot(const RunView& v, const RunPlots& d, ReportContext& ctx, Section& s) {
  PlotSpec p = timeSpec(v, d, ctx, "yaw", "Yaw error over time",
                        fmt::format("Heading error to the path (RMS {} rad) and the estimator's yaw error (RMS {} rad)",
                                    metricText(v.metrics, "yaw_rms_rad"), metricText(v.metrics, "est_yaw_rms_rad")),
                        "angle [rad]");
  std::vector<double> est_err(d.traj.rows);
  for (std::size_t i = 0; i < d.traj.rows; ++i) est_err[i] = core::angleDiff(d.eyaw[i], d.tyaw[i]);
  if (auto it = v.criteria.find("yaw_max_rad"); it != v.criteria.end()) {
    for (const auto& c : it->second) p.hlines.push_back({c.expected, fmt::format("criterion {}", c.text), "#c62828", "5 4"});
  }
  p.series.push_back({"heading error to the path (true yaw, >= 0)", d.t, d.col("yaw_error"), kTruthColour, 1.5, "", 1.0, false});
  p.series.push_back({"yaw estimation error (estimated - true)", d.t, est_err, kEstimateColour, 1.3, "", 0.9, false});
  s.html += figure(renderPlot(p), "Angles in radians (0.1 rad = 5.7 degrees).");
}

void addOmegaPlot(const RunView& v, const RunPlots& d, ReportContext& ctx, Section& s) {
  PlotSpec p = timeSpec(v, d, ctx, "omega", "Commanded yaw rate over time",
                        fmt::format("The controller's omega; std {} rad/s (cmd_jitter_std_rad_s, which counts the yaw rate the path "
                                    "asks for), std of omega - v*kappa {} rad/s (cmd_jitter_excess_rad_s: what the controller adds; "
                                    "the shipped criteria bound it at 0.15)",
                                    metricText(v.metrics, "cmd_jitter_std_rad_s"), metricText(v.metrics, "cmd_jitter_excess_rad_s")),
                        "yaw rate [rad/s]");
  if (!d.path.empty() && d.traj.has("cmd_v")) {
    const auto kappa = referenceCurvature(d.path, d.rx, d.ry);
    const auto& cmd_v = d.traj.column("cmd_v");
    std::vector<double> feed(d.traj.rows);
    for (std::size_t i = 0; i < d.traj.rows; ++i) feed[i] = cmd_v[i] * kappa[i];
    p.series.push_back({"v * kappa: the yaw rate the path asks for at the commanded speed", d.t, feed, "#888888", 1.6,
                        "6 3", 1.0, false});
  }
  p.series.push_back({"commanded omega", d.t, d.col("cmd_omega"), kTruthColour, 1.3, "", 1.0, false});
  s.html += figure(renderPlot(p), "Commands as published by the controller (before the driver's queue and the motors).");
}

// The metric table: criteria first, then the rest in name order.
void addMetricTable(const RunView& v, int level, Section& s) {
  Table table;
  table.headers = {"metric", "value", "unit", "criterion", "verdict", "meaning"};
  table.numeric = {false, true, false, false, false, false};
  table.cls = "metrics";
  std::vector<std::vector<std::string>> md_rows;
  std::vector<std::string> names;
  for (const auto& [k, c] : v.criteria) {
    if (std::find(names.begin(), names.end(), k) == names.end()) names.push_back(k);
  }
  for (auto it = v.metrics.begin(); it != v.metrics.end(); ++it) {
    if (std::find(names.begin(), names.end(), it.key()) == names.end()) names.push_back(it.key());
  }
  names.erase(std::remove_if(names.begin(), names.end(), [&](const std::string& k) { return !shownFor(v, k) && v.criteria.count(k) == 0; }),
              names.end());
  for (const auto& k : names) {
    const MetricInfo info = metricInfo(k);
    const std::string value = metricText(v.metrics, k.c_str());
    std::vector<std::string> crits;
    bool all_pass = true, any = false;
    if (auto it = v.criteria.find(k); it != v.criteria.end()) {
      for (const auto& c : it->second) {
        crits.push_back(c.text);
        all_pass = all_pass && c.pass;
        any = true;
      }
    }
    const std::string crit = joinList(crits);
    const std::string verdict = v.criteria.count(k) > 0 ? (all_pass ? "pass" : "FAIL") : "";
    std::vector<Cell> row = textCells({k, value, info.unit, crit, verdict, info.description});
    row[4].cls = any ? (all_pass ? "pass" : "fail") : "";
    row[5].cls = "meaning";
    table.rows.push_back(std::move(row));
    table.row_classes.push_back(any ? (all_pass ? "crit-pass" : "crit-fail") : "");
    md_rows.push_back({k, value, info.unit, crit, any ? (all_pass ? "pass" : "**FAIL**") : ""});
  }
  s.html += fmt::format("<{0}>Metrics and criteria</{0}>\n", level == 1 ? "h2" : "h3");
  if (isNavigation(v) && v.metrics.contains("completed")) {
    s.html += R"(<p class="note">A navigation run: the outcome is nav_success, nav_collision or nav_timeout, as BARN decides )"
              R"(it; nav_stuck and nav_no_path say why a navigator gave up. The path tracker's <code>completed</code> is )"
              R"(left out: no path tracker drives here.</p>)";
  }
  s.html += renderHtmlTable(table);
  s.markdown += markdownTable({"metric", "value", "unit", "criterion", "verdict"}, md_rows, {false, true, false, false, false});
  s.markdown += "\n";
}

// The metric columns of the suite summary.
const std::vector<std::string>& summaryMetrics() {
  static const std::vector<std::string> m = {"lateral_rms_m", "lateral_max_m", "yaw_rms_rad", "cmd_jitter_std_rad_s",
                                             "est_position_rms_m", "completed"};
  return m;
}

// Why a scenario of a suite failed: the run's failure, then every failed criterion.
std::string failedText(const Json& r, const Json& metrics) {
  std::string failed;
  if (scenario::runStatusOf(r).value_or(scenario::RunStatus::kOk) != scenario::RunStatus::kOk) failed = "run failed: " + stringOr(r, "reason", "");
  for (const auto& [metric, views] : criteriaOf(r)) {
    for (const auto& c : views) {
      if (!c.pass) {
        failed += fmt::format("{}{} {} (actual {})", failed.empty() ? "" : "; ", metric, c.text, metricText(metrics, metric.c_str()));
      }
    }
  }
  return failed;
}

// One table row per scenario: verdict, the summary metrics, why it failed.
void addSuiteSummary(const batch::ResultsFolder& suite, Section& s) {
  const std::vector<std::string>& cols = summaryMetrics();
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
  for (const auto& c : suite.cases) {
    const bool pass = casePass(c);
    const std::string name = stringOr(c.result, "scenario", c.id);
    std::vector<Cell> row;
    row.push_back({name, fmt::format(R"(<a href="#run-{}">{}</a>)", escapeXml(slug(name)), escapeXml(name)), "", name, ""});
    row.push_back({pass ? "pass" : "FAIL", "", pass ? "pass" : "fail", pass ? "1" : "0", ""});
    std::vector<std::string> mdrow = {name, pass ? "pass" : "**FAIL**"};
    const Json metrics = metricsOf(c.result);
    const bool nav = metrics.contains("nav_success");  // no path tracker: "completed" says nothing
    for (const auto& m : cols) {
      const bool has = metrics.contains(m) && metrics[m].is_number() && !(nav && m == "completed");
      row.push_back({has ? formatMetric(metrics[m]) : "-", "", "", has ? formatSignificant(metrics[m].get<double>(), 10) : "", ""});
      mdrow.push_back(has ? formatMetric(metrics[m]) : "-");
    }
    const std::string failed = failedText(c.result, metrics);
    row.push_back({failed, "", "", "", ""});
    mdrow.push_back(failed);
    t.rows.push_back(std::move(row));
    t.row_classes.push_back(pass ? "" : "v-regressed");
    md.push_back(std::move(mdrow));
  }
  std::vector<std::string> md_headers = {"scenario", "result"};
  md_headers.insert(md_headers.end(), cols.begin(), cols.end());
  md_headers.push_back("failed criteria / reason");
  s.html += "<h2>Summary</h2>\n" + renderHtmlTable(t);
  s.markdown += markdownTable(md_headers, md, {false, false, true, true, true, true, true, true, false}) + "\n";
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

double numberOr(const Json& j, const std::string& key, double fallback) {
  if (!j.is_object() || !j.contains(key) || !j[key].is_number()) return fallback;
  return j[key].get<double>();
}

std::string stringOr(const Json& j, const std::string& key, const std::string& fallback) {
  if (!j.is_object() || !j.contains(key) || !j[key].is_string()) return fallback;
  return j[key].get<std::string>();
}

Section runSection(const batch::CaseRecord& run, ReportContext& ctx, int level) {
  const Json& r = run.result;
  RunView v{run, stringOr(r, "scenario", run.id), stringOr(r, "status", "?"), r.value("pass", false), Json(),
            fs::path(run.folder) / "config.json", "", criteriaOf(r),
            metricsOf(r)};
  Section s;
  addRunHeader(v, level, s);
  v.config = loadConfig(v, ctx, s);
  v.world = v.config.is_object() && v.config.contains("world") ? stringOr(v.config["world"], "file", "") : "";
  addComponents(v, s);
  TrajectoryTable traj;
  if (loadTrajectory(v, ctx, &traj, s)) {
    const RunPlots plots = runPlots(v, traj, ctx);
    addPlanViews(v, plots, ctx, s);
    addMagnifiedErrorView(v, plots, ctx, s);
    addLateralPlot(v, plots, ctx, s);
    addYawPlot(v, plots, ctx, s);
    addOmegaPlot(v, plots, ctx, s);
  }
  Section table;
  addMetricTable(v, level, table);
  s.html += table.html + "</section>\n";
  s.markdown += fmt::format("{} {} (seed {}): {}\n\n", level == 1 ? "#" : "##", v.name, run.seed, v.pass ? "PASS" : "FAIL");
  s.markdown += fmt::format("status {}{}; {:.1f} s simulated in {:.2f} s{}\n\n", v.status,
                            v.status == "ok" ? "" : " (" + stringOr(r, "reason", "") + ")", numberOr(r, "sim_time_s", 0),
                            numberOr(r, "wall_time_s", 0), v.world.empty() ? "" : "; world " + v.world);
  s.markdown += table.markdown;
  return s;
}

Section suiteSections(const batch::ResultsFolder& suite, ReportContext& ctx) {
  Section s;
  std::size_t passed = 0;
  for (const auto& c : suite.cases) passed += casePass(c) ? 1 : 0;
  s.html += fmt::format(R"(<p>{} <b>{} of {}</b> scenarios pass their criteria.</p>)",
                        badge(passed == suite.cases.size(), "ALL PASS", "FAILURES"), passed, suite.cases.size());
  s.markdown += fmt::format("{} of {} scenarios pass their criteria.\n\n", passed, suite.cases.size());
  addSuiteSummary(suite, s);
  for (const auto& c : suite.cases) {
    Section run = runSection(c, ctx, 2);
    s.html += run.html;
    s.markdown += run.markdown;
  }
  return s;
}

}  // namespace carbench::report
