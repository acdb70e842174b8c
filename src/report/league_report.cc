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
#include "scenario/results.h"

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

bool ok(const batch::CaseRecord& c) { return scenario::runStatusOf(c.result).value_or(scenario::RunStatus::kOk) == scenario::RunStatus::kOk; }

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

// One row of the league table: a controller's counts and the statistics of each league metric.
struct Row {
  std::string controller;
  int cases = 0, passed = 0, failed_runs = 0;
  std::vector<Stats> stats;
};

// The league metrics at least one case has.
std::vector<std::string> presentMetrics(const batch::ResultsFolder& f) {
  std::vector<std::string> metrics;
  for (const auto& m : leagueMetrics()) {
    const bool any = std::any_of(f.cases.begin(), f.cases.end(), [&](const auto& c) { return std::isfinite(caseMetric(c, m)); });
    if (any) metrics.push_back(m);
  }
  return metrics;
}

// Per controller (in the order they first appear) the statistics over its cases, fewest failed
// criteria first, then lowest mean of the first metric.
std::vector<Row> controllerRows(const batch::ResultsFolder& f, const std::vector<std::string>& metrics) {
  std::vector<Row> rows;
  std::map<std::string, std::size_t> row_of;
  for (const auto& c : f.cases) {
    if (!c.params.is_object() || !c.params.contains(kControllerAxis)) continue;
    const std::string ctl = text(c.params[kControllerAxis]);
    auto [it, fresh] = row_of.emplace(ctl, rows.size());
    if (fresh) rows.push_back({ctl, 0, 0, 0, std::vector<Stats>(metrics.size())});
    Row& r = rows[it->second];
    ++r.cases;
    r.passed += casePass(c) ? 1 : 0;
    r.failed_runs += ok(c) ? 0 : 1;
    if (!ok(c)) continue;
    for (std::size_t i = 0; i < metrics.size(); ++i) r.stats[i].add(caseMetric(c, metrics[i]), metricInfo(metrics[i]).higher_is_better);
  }
  std::stable_sort(rows.begin(), rows.end(), [](const Row& a, const Row& b) {
    const double ma = a.stats.empty() ? NAN : a.stats[0].mean(), mb = b.stats.empty() ? NAN : b.stats[0].mean();
    if (a.cases - a.passed != b.cases - b.passed) return a.cases - a.passed < b.cases - b.passed;
    return std::isfinite(ma) && (!std::isfinite(mb) || ma < mb);
  });
  return rows;
}

// A plain text table under a heading and an introduction, in HTML and in Markdown.
void addTable(const std::string& title, const std::string& intro, const std::string& cls,
              const std::vector<std::string>& headers, const std::vector<std::vector<std::string>>& lines, bool sortable,
              Section& s) {
  Table t;
  t.headers = headers;
  t.cls = cls;
  t.sortable = sortable;
  for (const auto& line : lines) t.rows.push_back(textCells(line));
  s.html += "<h2>" + title + "</h2>\n<p>" + intro + "</p>\n" + renderHtmlTable(t);
  s.markdown += "## " + title + "\n\n" + intro + "\n\n" + markdownTable(headers, lines) + "\n";
}

// 1. Mean and worst per controller.
void addLeagueTable(const std::vector<Row>& rows, const std::vector<std::string>& metrics, Section& s) {
  std::vector<std::string> headers{"controller", "cases", "failed criteria"};
  for (const auto& m : metrics) {
    headers.push_back(m + " mean");
    headers.push_back(m + " worst");
  }
  std::vector<std::vector<std::string>> lines;
  for (const auto& r : rows) {
    std::vector<std::string> line{r.controller, std::to_string(r.cases),
                                  std::to_string(r.cases - r.passed) + (r.failed_runs > 0 ? fmt::format(" ({} runs failed)", r.failed_runs) : "")};
    for (const auto& st : r.stats) {
      line.push_back(fmt4(st.mean()));
      line.push_back(fmt4(st.worst));
    }
    lines.push_back(std::move(line));
  }
  addTable("League table",
           "Every controller over every case (scenarios, speeds and seeds): the mean and the worst of each metric "
           "(worst = largest; failed runs are counted but not averaged), fewest failed criteria first, then lowest mean lateral RMS.",
           "league", headers, lines, true, s);
}

// Per scenario and setting (the other axes), per controller: lateral RMS and jitter over the
// seeds, and how many cases failed a criterion.
struct Where {
  struct Entry {
    Stats lateral, jitter;
    int fails = 0;
  };
  std::vector<std::string> order;  // sorted
  std::map<std::string, std::map<std::string, Entry>> cells;  // where -> controller -> entry
};

Where whereStats(const batch::ResultsFolder& f) {
  std::set<std::string> other_axes;
  for (const auto& c : f.cases) {
    if (!c.params.is_object()) continue;
    for (const auto& [k, v] : c.params.items()) {
      if (k != kControllerAxis) other_axes.insert(k);
    }
  }
  Where w;
  for (const auto& c : f.cases) {
    if (!c.params.is_object() || !c.params.contains(kControllerAxis)) continue;
    std::string key = c.result.value("scenario", std::string("?"));
    for (const auto& a : other_axes) key += fmt::format(" {}={}", a, c.params.contains(a) ? text(c.params[a]) : "-");
    if (!w.cells.count(key)) w.order.push_back(key);
    auto& cell = w.cells[key][text(c.params[kControllerAxis])];
    cell.fails += casePass(c) ? 0 : 1;
    if (!ok(c)) continue;
    cell.lateral.add(caseMetric(c, "lateral_rms_m"), false);
    cell.jitter.add(caseMetric(c, "cmd_jitter_std_rad_s"), false);
  }
  std::sort(w.order.begin(), w.order.end());
  return w;
}

// The controller with the lowest mean lateral RMS among those without a failed criterion.
std::string bestOf(const std::map<std::string, Where::Entry>& cells, const std::vector<std::string>& controllers) {
  std::string best = "-";
  double best_v = INFINITY;
  for (const auto& ctl : controllers) {
    const auto it = cells.find(ctl);
    if (it == cells.end() || it->second.fails > 0) continue;
    const double v = it->second.lateral.mean();
    if (std::isfinite(v) && v < best_v) {
      best_v = v;
      best = ctl;
    }
  }
  return best;
}

// 2. Who wins where: per scenario and setting, the mean over seeds of lateral RMS and jitter.
void addWhoWinsWhere(const batch::ResultsFolder& f, const std::vector<std::string>& controllers, Section& s) {
  const Where w = whereStats(f);
  std::vector<std::string> headers{"scenario and setting", "best (lowest lateral RMS, no failed criterion)"};
  headers.insert(headers.end(), controllers.begin(), controllers.end());
  std::vector<std::vector<std::string>> lines;
  for (const auto& key : w.order) {
    const auto& cells = w.cells.at(key);
    std::vector<std::string> line{key, bestOf(cells, controllers)};
    for (const auto& ctl : controllers) {
      const auto it = cells.find(ctl);
      if (it == cells.end()) {
        line.push_back("-");
        continue;
      }
      const auto& cell = it->second;
      line.push_back(fmt::format("{} m / {} rad/s{}", fmt4(cell.lateral.mean()), fmt4(cell.jitter.mean()),
                                 cell.fails > 0 ? fmt::format(" ({} failed)", cell.fails) : ""));
    }
    lines.push_back(std::move(line));
  }
  addTable("Who wins where",
           "Mean over seeds of lateral_rms_m / cmd_jitter_std_rad_s for each controller; "
           "\"failed\" counts cases with a failed criterion.",
           "league-where", headers, lines, false, s);
}

}  // namespace

bool hasLeagueAxis(const batch::ResultsFolder& f) {
  return std::any_of(f.cases.begin(), f.cases.end(), [](const batch::CaseRecord& c) {
    return c.params.is_object() && c.params.contains(kControllerAxis);
  });
}

Section leagueSections(const batch::ResultsFolder& f) {
  Section s;
  const std::vector<std::string> metrics = presentMetrics(f);
  const std::vector<Row> rows = controllerRows(f, metrics);
  std::vector<std::string> controllers;  // in the league's order
  for (const auto& r : rows) controllers.push_back(r.controller);
  addLeagueTable(rows, metrics, s);
  addWhoWinsWhere(f, controllers, s);
  return s;
}

}  // namespace carbench::report
