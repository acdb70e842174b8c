// The league table of a sweep whose axes include controller.type (scenarios/suites/league.json):
// per controller the mean and the worst of each metric over every case, then per scenario and
// setting (the other axes) which controller tracks best.
#include <algorithm>
#include <cmath>
#include <map>
#include <set>

#include <fmt/format.h>

#include "report/html.h"
#include "report/sections.h"
#include "scenario/metrics.h"

namespace carbench::report {
namespace {

using core::Json;

const char* const kControllerAxis = "controller.type";

// The metrics of the league, in this order, where the cases have them.
const std::vector<std::string>& leagueMetrics() {
  static const std::vector<std::string> m = {"lateral_rms_m", "lateral_max_m", "yaw_rms_rad", "cmd_jitter_std_rad_s",
                                             "cmd_jitter_excess_rad_s", "cmd_rate_rms_rad_s2", "duration_s"};
  return m;
}

std::string text(const Json& v) { return v.is_string() ? v.get<std::string>() : v.dump(); }

double metric(const batch::CaseRecord& c, const std::string& m) {
  if (!c.result.contains("metrics") || !c.result["metrics"].contains(m) || !c.result["metrics"][m].is_number()) return NAN;
  return c.result["metrics"][m].get<double>();
}

bool ok(const batch::CaseRecord& c) { return c.result.value("status", std::string("ok")) == "ok"; }
bool pass(const batch::CaseRecord& c) { return c.result.value("pass", false); }

std::string fmt4(double v) { return std::isfinite(v) ? fmt::format("{:.4g}", v) : "-"; }

struct Stats {
  double sum = 0.0, worst = NAN;
  int n = 0;
  void add(double v, bool higher_is_better) {
    if (!std::isfinite(v)) return;
    sum += v;
    ++n;
    worst = !std::isfinite(worst) ? v : higher_is_better ? std::min(worst, v) : std::max(worst, v);
  }
  double mean() const { return n > 0 ? sum / n : NAN; }
};

}  // namespace

bool hasLeagueAxis(const batch::ResultsFolder& f) {
  return std::any_of(f.cases.begin(), f.cases.end(), [](const batch::CaseRecord& c) {
    return c.params.is_object() && c.params.contains(kControllerAxis);
  });
}

Section leagueSections(const batch::ResultsFolder& f) {
  Section s;
  std::vector<std::string> controllers;
  std::map<std::string, std::vector<const batch::CaseRecord*>> by_controller;
  for (const auto& c : f.cases) {
    if (!c.params.is_object() || !c.params.contains(kControllerAxis)) continue;
    const std::string ctl = text(c.params[kControllerAxis]);
    if (!by_controller.count(ctl)) controllers.push_back(ctl);
    by_controller[ctl].push_back(&c);
  }
  std::vector<std::string> metrics;
  for (const auto& m : leagueMetrics()) {
    const bool any = std::any_of(f.cases.begin(), f.cases.end(), [&](const auto& c) { return std::isfinite(metric(c, m)); });
    if (any) metrics.push_back(m);
  }

  // 1. Mean and worst per controller, ranked by mean lateral RMS.
  struct Row {
    std::string controller;
    int cases = 0, passed = 0, failed_runs = 0;
    std::vector<Stats> stats;
  };
  std::vector<Row> rows;
  for (const auto& ctl : controllers) {
    Row r{ctl, 0, 0, 0, std::vector<Stats>(metrics.size())};
    for (const auto* c : by_controller[ctl]) {
      ++r.cases;
      r.passed += pass(*c) ? 1 : 0;
      r.failed_runs += ok(*c) ? 0 : 1;
      if (!ok(*c)) continue;
      for (std::size_t i = 0; i < metrics.size(); ++i) r.stats[i].add(metric(*c, metrics[i]), metricInfo(metrics[i]).higher_is_better);
    }
    rows.push_back(std::move(r));
  }
  std::stable_sort(rows.begin(), rows.end(), [](const Row& a, const Row& b) {
    const double ma = a.stats.empty() ? NAN : a.stats[0].mean(), mb = b.stats.empty() ? NAN : b.stats[0].mean();
    if (a.cases - a.passed != b.cases - b.passed) return a.cases - a.passed < b.cases - b.passed;
    return std::isfinite(ma) && (!std::isfinite(mb) || ma < mb);
  });
  controllers.clear();  // from here on in the league's order
  for (const auto& r : rows) controllers.push_back(r.controller);
  std::vector<std::string> headers{"controller", "cases", "failed criteria"};
  for (const auto& m : metrics) {
    headers.push_back(m + " mean");
    headers.push_back(m + " worst");
  }
  Table t;
  t.headers = headers;
  t.cls = "league";
  t.sortable = true;
  std::vector<std::vector<std::string>> md;
  for (const auto& r : rows) {
    std::vector<std::string> line{r.controller, std::to_string(r.cases),
                                  std::to_string(r.cases - r.passed) + (r.failed_runs > 0 ? fmt::format(" ({} runs failed)", r.failed_runs) : "")};
    for (const auto& st : r.stats) {
      line.push_back(fmt4(st.mean()));
      line.push_back(fmt4(st.worst));
    }
    std::vector<Cell> cells;
    for (const auto& x : line) cells.push_back({x, "", "", "", ""});
    t.rows.push_back(std::move(cells));
    md.push_back(line);
  }
  const std::string intro =
      "Every controller over every case (scenarios, speeds and seeds): the mean and the worst of each metric "
      "(worst = largest; failed runs are counted but not averaged), fewest failed criteria first, then lowest mean lateral RMS.";
  s.html += "<h2>League table</h2>\n<p>" + intro + "</p>\n" + renderHtmlTable(t);
  s.markdown += "## League table\n\n" + intro + "\n\n" + markdownTable(headers, md) + "\n";

  // 2. Who wins where: per scenario and setting, the mean over seeds of lateral RMS and jitter.
  std::set<std::string> other_axes;
  for (const auto& c : f.cases) {
    if (!c.params.is_object()) continue;
    for (const auto& [k, v] : c.params.items()) {
      if (k != kControllerAxis) other_axes.insert(k);
    }
  }
  std::vector<std::string> where_order;
  std::map<std::string, std::map<std::string, std::pair<Stats, Stats>>> where;  // where -> controller -> (lateral, jitter)
  std::map<std::string, std::map<std::string, int>> fails;
  for (const auto& c : f.cases) {
    if (!c.params.is_object() || !c.params.contains(kControllerAxis)) continue;
    std::string key = c.result.value("scenario", std::string("?"));
    for (const auto& a : other_axes) key += fmt::format(" {}={}", a, c.params.contains(a) ? text(c.params[a]) : "-");
    if (!where.count(key)) where_order.push_back(key);
    const std::string ctl = text(c.params[kControllerAxis]);
    auto& cell = where[key][ctl];
    fails[key][ctl] += pass(c) ? 0 : 1;
    if (!ok(c)) continue;
    cell.first.add(metric(c, "lateral_rms_m"), false);
    cell.second.add(metric(c, "cmd_jitter_std_rad_s"), false);
  }
  std::sort(where_order.begin(), where_order.end());
  std::vector<std::string> wh{"scenario and setting", "best (lowest lateral RMS, no failed criterion)"};
  for (const auto& ctl : controllers) wh.push_back(ctl);
  Table w;
  w.headers = wh;
  w.cls = "league-where";
  std::vector<std::vector<std::string>> wmd;
  for (const auto& key : where_order) {
    std::string best = "-";
    double best_v = INFINITY;
    for (const auto& ctl : controllers) {
      if (!where[key].count(ctl) || fails[key][ctl] > 0) continue;
      const double v = where[key][ctl].first.mean();
      if (std::isfinite(v) && v < best_v) {
        best_v = v;
        best = ctl;
      }
    }
    std::vector<std::string> line{key, best};
    for (const auto& ctl : controllers) {
      if (!where[key].count(ctl)) {
        line.push_back("-");
        continue;
      }
      const auto& cell = where[key][ctl];
      line.push_back(fmt::format("{} m / {} rad/s{}", fmt4(cell.first.mean()), fmt4(cell.second.mean()),
                                 fails[key][ctl] > 0 ? fmt::format(" ({} failed)", fails[key][ctl]) : ""));
    }
    std::vector<Cell> cells;
    for (const auto& x : line) cells.push_back({x, "", "", "", ""});
    w.rows.push_back(std::move(cells));
    wmd.push_back(line);
  }
  const std::string wintro = "Mean over seeds of lateral_rms_m / cmd_jitter_std_rad_s for each controller; "
                             "\"failed\" counts cases with a failed criterion.";
  s.html += "<h2>Who wins where</h2>\n<p>" + wintro + "</p>\n" + renderHtmlTable(w);
  s.markdown += "## Who wins where\n\n" + wintro + "\n\n" + markdownTable(wh, wmd) + "\n";
  return s;
}

}  // namespace carbench::report
