// carbench report: an HTML page with plots and a Markdown summary for a results folder.
#include <memory>

#include <fmt/format.h>

#include "app/cli.h"
#include "core/error.h"
#include "report/report.h"

namespace carbench::app {

namespace {

struct ReportOptions {
  std::string dir;
  std::string out;
  std::string axes;
  std::string sort = "lateral_rms_m";
  std::string title;
};

std::vector<std::string> splitAxes(const std::string& text) {
  std::vector<std::string> out = splitList(text, "--axes", "axis name");
  if (out.empty() || out.size() > 2) throw core::ConfigError(fmt::format("--axes '{}': name one or two axes, X,Y", text));
  return out;
}

}  // namespace

void addReportCommands(CLI::App& app) {
  auto o = std::make_shared<ReportOptions>();
  auto* cmd = app.add_subcommand("report", "Write an HTML report with plots (and a Markdown summary) for a results folder");
  cmd->add_option("dir", o->dir, "a run, suite, sweep or gate folder")->required();
  cmd->add_option("--out", o->out, "the HTML file (default DIR/report.html); the Markdown summary goes beside it as FILE.md");
  cmd->add_option("--axes", o->axes, "sweep: the parameters of the heat maps, X,Y (one name: line plots; default: the first two axes)");
  cmd->add_option("--sort", o->sort, "sweep: the metric the best-cases and all-cases tables are sorted by")->capture_default_str();
  cmd->add_option("--title", o->title, "the page title (default: from the folder)");
  cmd->footer(
      "What the page shows:\n"
      "  run    plan view of the reference path, the true and the estimated trajectory (equal axes) over the\n"
      "         world's walls and obstacles; lateral error, yaw error and commanded yaw rate over time; the\n"
      "         metric table with the criteria verdicts\n"
      "  suite  a summary table, then the above for every scenario\n"
      "  sweep  a heat map per metric over two axes (cells averaged over seeds; a line plot for one axis), the\n"
      "         best parameter combinations, and every case sorted by --sort\n"
      "  gate   (DIR/gate.json from carbench gate --out DIR) the verdict and every compared metric, regressions first\n"
      "The HTML file is self-contained (inline SVG, no network, readable without JavaScript).\n"
      "Examples:\n"
      "  carbench report results/standard_track/seed_1                  # -> .../seed_1/report.html and report.md\n"
      "  carbench report results/standard --out standard.html           # a suite; also writes standard.md\n"
      "  carbench report results/sweeps/lag_x_lookahead --axes car.motor.tau_s,controller.lookahead_gain\n"
      "  carbench report results/sweeps/lag_x_lookahead --sort cmd_jitter_std_rad_s\n"
      "  carbench report results/gate                                   # after carbench gate --out results/gate\n"
      "Exit codes: 0 written, 2 bad input (not a results folder, unknown axis or metric, unwritable --out).");
  commands().push_back({cmd, [o] {
    report::ReportOptions ro;
    ro.out = o->out;
    if (!o->axes.empty()) ro.axes = splitAxes(o->axes);
    ro.sort_metric = o->sort;
    ro.title = o->title;
    if (!ro.out.empty()) prepareOutputFile(ro.out);
    report::Report rep;
    const auto files = report::writeReport(o->dir, ro, &rep);
    for (const auto& w : rep.warnings) fmt::print(stderr, "carbench report: note: {}\n", w);
    fmt::print("{} report written: {} and {}\n", rep.kind, files.html, files.markdown);
    return 0;
  }});
}

}  // namespace carbench::app
