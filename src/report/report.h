// `carbench report`: one self-contained HTML page (inline SVG plots and CSS, no network, no
// JavaScript needed to read it) plus a Markdown summary beside it, for any results folder:
//
//   run folder    the plan view (reference path, true and estimated trajectory with equal axes
//                 over the world's walls and obstacles), lateral error, yaw error and commanded
//                 yaw rate over time, and the metric table with the criteria verdicts;
//   suite folder  a summary table, then one such section per scenario;
//   sweep folder  for each metric a heat map over two sweep axes (a line plot for one axis),
//                 cells averaged over seeds; the best parameter combinations; every case,
//                 sorted by one metric;
//   gate folder   (DIR/gate.json from `carbench gate --out DIR`) the verdict, warnings, and
//                 every compared metric, regressions first;
//   tune folder   (DIR/tune.json from `carbench tune --out DIR`) the parameters and their bounds,
//                 the objective over the evaluations, the best parameters, every evaluation.
//
// docs/reports.md is the user documentation.
#pragma once

#include <string>
#include <vector>

namespace carbench::report {

struct ReportOptions {
  std::string out;                   // the HTML file; default DIR/report.html
  std::vector<std::string> axes;     // sweep: one or two axis (parameter) names; default the first two
  std::string sort_metric = "lateral_rms_m";  // sweep: the order of the best-cases and all-cases tables
  std::string title;                 // default: from the folder (scenario, suite or sweep name)
};

struct Report {
  std::string kind;      // "run" | "suite" | "sweep" | "gate" | "tune"
  std::string title;
  std::string html;      // the whole document
  std::string markdown;  // the summary
  std::vector<std::string> warnings;  // things left out (a world that did not load, a missing trajectory)
};

// Builds the report for `dir` (a run, suite, sweep or gate folder). Throws core::ConfigError on
// a folder that is none of these, malformed files, an --axes name that is not a sweep axis, or
// a sort metric no case has.
Report buildReport(const std::string& dir, const ReportOptions& options = {});

struct ReportFiles {
  std::string html;
  std::string markdown;
};

// The Markdown file that goes with an HTML file: the same name with the extension ".md".
std::string markdownPathFor(const std::string& html_path);

// Builds the report and writes both files atomically (scenario::writeFileAtomic). The HTML goes
// to options.out (default DIR/report.html), the Markdown beside it.
ReportFiles writeReport(const std::string& dir, const ReportOptions& options = {}, Report* report = nullptr);

}  // namespace carbench::report
