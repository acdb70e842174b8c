// The page of a tuning folder: parameters and bounds, the objective over the evaluations (with
// the best so far), the best parameters against the start, and every evaluation.
#include <cmath>

#include <fmt/format.h>

#include "core/error.h"
#include "report/html.h"
#include "report/sections.h"
#include "report/svg_plot.h"

namespace carbench::report {

using core::Json;

Section tuneSections(const Json& tune, const std::string& file, ReportContext& ctx) {
  if (!tune.is_object() || !tune.contains("evaluations") || !tune["evaluations"].is_array() || !tune.contains("params")) {
    throw core::ConfigError(fmt::format("{}: not a tune.json (no evaluations or params)", file));
  }
  Section s;
  const Json& params = tune["params"];
  const Json& evals = tune["evaluations"];
  const Json& best = tune["best"];
  const Json& start = tune["start"];
  auto num = [](const Json& j, const char* k) { return j.is_object() && j.contains(k) && j[k].is_number() ? j[k].get<double>() : NAN; };

  std::string cases;
  for (const auto& c : tune.value("cases", Json::array())) cases += (cases.empty() ? "" : ", ") + c.get<std::string>();
  const std::string summary = fmt::format(
      "{} evaluations over {} case(s) ({}); stop: {}. Objective {} at the start, {} at the best (evaluation {}).",
      evals.size(), tune.value("cases", Json::array()).size(), cases, tune.value("stop_reason", std::string("?")),
      formatSignificant(num(start, "objective"), 5), formatSignificant(num(best, "objective"), 5),
      best.is_object() ? best.value("index", -1) : -1);
  s.html += "<p>" + escapeXml(summary) + "</p>\n";
  s.markdown += summary + "\n\n";

  // Parameters: bounds, start, best.
  std::vector<std::string> h{"parameter", "unit", "bounds", "from", "start", "best"};
  std::vector<std::vector<std::string>> md;
  Table t;
  t.headers = h;
  for (const auto& p : params) {
    const std::string key = p.value("key", std::string());
    const double b = best.is_object() && best["params"].contains(key) ? best["params"][key].get<double>() : NAN;
    std::vector<std::string> row{key, p.value("unit", std::string()),
                                 fmt::format("[{}, {}]", formatSignificant(num(p, "lo"), 6), formatSignificant(num(p, "hi"), 6)),
                                 p.value("bounds_from", std::string()), formatSignificant(num(p, "start"), 6), formatSignificant(b, 6)};
    std::vector<Cell> cells;
    for (const auto& x : row) cells.push_back({x, "", "", "", ""});
    t.rows.push_back(cells);
    md.push_back(row);
  }
  s.html += "<h2>Parameters</h2>\n" + renderHtmlTable(t);
  s.markdown += "## Parameters\n\n" + markdownTable(h, md) + "\n";

  std::vector<std::string> mh{"", "objective", "lateral_rms_m", "cmd_jitter_std_rad_s", "failed criteria", "failed runs"};
  auto metricsRow = [&](const std::string& label, const Json& e) {
    return std::vector<std::string>{label, formatSignificant(num(e, "objective"), 5), formatSignificant(num(e, "lateral_rms_m"), 4),
                                    formatSignificant(num(e, "cmd_jitter_std_rad_s"), 4),
                                    e.is_object() ? std::to_string(e.value("failed_criteria", 0)) : "-",
                                    e.is_object() ? std::to_string(e.value("failed_runs", 0)) : "-"};
  };
  const std::vector<std::vector<std::string>> cmp{metricsRow("start", start), metricsRow("best", best)};
  Table c;
  c.headers = mh;
  for (const auto& row : cmp) {
    std::vector<Cell> cells;
    for (const auto& x : row) cells.push_back({x, "", "", "", ""});
    c.rows.push_back(cells);
  }
  s.html += "<h2>Start and best</h2>\n" + renderHtmlTable(c);
  s.markdown += "## Start and best\n\n" + markdownTable(mh, cmp) + "\n";

  // The search: objective of every evaluation and the best so far.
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
  plot.y.label = "objective [m]";
  plot.series = {all, so_far};
  s.html += "<h2>Search</h2>\n" + renderPlot(plot);

  // Every evaluation.
  std::vector<std::string> eh{"#"};
  for (const auto& p : params) eh.push_back(p.value("key", std::string()));
  for (std::size_t i = 1; i < mh.size(); ++i) eh.push_back(mh[i]);
  std::vector<std::vector<std::string>> emd;
  Table et;
  et.headers = eh;
  et.sortable = true;
  for (const auto& e : evals) {
    std::vector<std::string> row{std::to_string(e.value("index", 0))};
    for (const auto& p : params) {
      const std::string key = p.value("key", std::string());
      row.push_back(e["params"].contains(key) ? formatSignificant(e["params"][key].get<double>(), 6) : "-");
    }
    const auto m = metricsRow("", e);
    row.insert(row.end(), m.begin() + 1, m.end());
    std::vector<Cell> cells;
    for (const auto& x : row) cells.push_back({x, "", "", "", ""});
    et.rows.push_back(cells);
    emd.push_back(row);
  }
  s.html += "<h2>Every evaluation</h2>\n" + renderHtmlTable(et);
  s.markdown += "## Every evaluation\n\n" + markdownTable(eh, emd) + "\n";
  return s;
}

}  // namespace carbench::report
