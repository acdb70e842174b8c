// The page of a tuning folder: parameters and bounds, the objective over the evaluations (with
// the best so far), the best parameters against the start, and every evaluation.
#include <algorithm>
#include <cmath>

#include <fmt/format.h>

#include "core/error.h"
#include "report/html.h"
#include "report/sections.h"
#include "report/svg_plot.h"

namespace carbench::report {

using core::Json;

namespace {

double num(const Json& j, const char* key) { return numberOr(j, key, NAN); }

// A plain text table in HTML and in Markdown.
void addTable(const std::string& title, const std::vector<std::string>& headers,
              const std::vector<std::vector<std::string>>& rows, bool sortable, Section& s) {
  Table t;
  t.headers = headers;
  t.sortable = sortable;
  for (const auto& row : rows) t.rows.push_back(textCells(row));
  s.html += "<h2>" + title + "</h2>\n" + renderHtmlTable(t);
  s.markdown += "## " + title + "\n\n" + markdownTable(headers, rows) + "\n";
}

void addSummary(const Json& tune, Section& s) {
  const Json& best = tune["best"];
  std::vector<std::string> cases;
  for (const auto& c : tune.value("cases", Json::array())) cases.push_back(c.get<std::string>());
  const std::string summary = fmt::format(
      "{} evaluations over {} case(s) ({}); stop: {}. Objective {} at the start, {} at the best (evaluation {}).",
      tune["evaluations"].size(), tune.value("cases", Json::array()).size(), joinList(cases),
      tune.value("stop_reason", std::string("?")), formatSignificant(num(tune["start"], "objective"), 5),
      formatSignificant(num(best, "objective"), 5), best.is_object() ? best.value("index", -1) : -1);
  s.html += "<p>" + escapeXml(summary) + "</p>\n";
  s.markdown += summary + "\n\n";
}

// Parameters: bounds, start, best.
void addParameters(const Json& tune, Section& s) {
  const Json& best = tune["best"];
  std::vector<std::vector<std::string>> rows;
  for (const auto& p : tune["params"]) {
    const std::string key = p.value("key", std::string());
    const double b = best.is_object() && best["params"].contains(key) ? best["params"][key].get<double>() : NAN;
    rows.push_back({key, p.value("unit", std::string()),
                    fmt::format("[{}, {}]", formatSignificant(num(p, "lo"), 6), formatSignificant(num(p, "hi"), 6)),
                    p.value("bounds_from", std::string()), formatSignificant(num(p, "start"), 6), formatSignificant(b, 6)});
  }
  addTable("Parameters", {"parameter", "unit", "bounds", "from", "start", "best"}, rows, false, s);
}

// The columns every evaluation has, after its label.
const std::vector<std::string>& metricHeaders() {
  static const std::vector<std::string> h{"", "objective", "lateral_rms_m", "cmd_jitter_std_rad_s", "failed criteria",
                                          "failed runs"};
  return h;
}

std::vector<std::string> metricsRow(const std::string& label, const Json& e) {
  return {label, formatSignificant(num(e, "objective"), 5), formatSignificant(num(e, "lateral_rms_m"), 4),
          formatSignificant(num(e, "cmd_jitter_std_rad_s"), 4),
          e.is_object() ? std::to_string(e.value("failed_criteria", 0)) : "-",
          e.is_object() ? std::to_string(e.value("failed_runs", 0)) : "-"};
}

// The search: objective of every evaluation and the best so far.
void addSearchPlot(const Json& evals, ReportContext& ctx, Section& s) {
  Series all{"objective", {}, {}, "#1f77b4", 1.2, "", 0.8, true};
  Series so_far{"best so far", {}, {}, "#d62728", 2.0, "", 1.0, false};
  double b = INFINITY;
  for (const auto& e : evals) {
    const double f = num(e, "objective");
    all.x.push_back(num(e, "index"));
    all.y.push_back(f);
    if (std::isfinite(f)) b = std::min(b, f);
    so_far.x.push_back(num(e, "index"));
    so_far.y.push_back(b);
  }
  PlotSpec plot;
  plot.id = ctx.nextId("tune");
  plot.title = "Objective over the search";
  plot.x.label = "evaluation";
  plot.x.integer = true;  // evaluations are counted
  plot.y.label = "objective [m]";
  plot.series = {all, so_far};
  s.html += "<h2>Search</h2>\n" + renderPlot(plot);
}

void addEvaluations(const Json& tune, Section& s) {
  const Json& params = tune["params"];
  std::vector<std::string> headers{"#"};
  for (const auto& p : params) headers.push_back(p.value("key", std::string()));
  headers.insert(headers.end(), metricHeaders().begin() + 1, metricHeaders().end());
  std::vector<std::vector<std::string>> rows;
  for (const auto& e : tune["evaluations"]) {
    std::vector<std::string> row{std::to_string(e.value("index", 0))};
    for (const auto& p : params) {
      const std::string key = p.value("key", std::string());
      row.push_back(e["params"].contains(key) ? formatSignificant(e["params"][key].get<double>(), 6) : "-");
    }
    const auto m = metricsRow("", e);
    row.insert(row.end(), m.begin() + 1, m.end());
    rows.push_back(std::move(row));
  }
  addTable("Every evaluation", headers, rows, true, s);
}

}  // namespace

Section tuneSections(const Json& tune, const std::string& file, ReportContext& ctx) {
  if (!tune.is_object() || !tune.contains("evaluations") || !tune["evaluations"].is_array() || !tune.contains("params")) {
    throw core::ConfigError(fmt::format("{}: not a tune.json (no evaluations or params)", file));
  }
  Section s;
  addSummary(tune, s);
  addParameters(tune, s);
  addTable("Start and best", metricHeaders(), {metricsRow("start", tune["start"]), metricsRow("best", tune["best"])}, false, s);
  addSearchPlot(tune["evaluations"], ctx, s);
  addEvaluations(tune, s);
  return s;
}

}  // namespace carbench::report
