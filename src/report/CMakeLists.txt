# HTML / Markdown reports with inline SVG plots (carbench report).
carbench_add_library(report
  SOURCES svg_plot.cc html.cc trajectory_csv.cc world_plan.cc run_report.cc sweep_report.cc league_report.cc tune_report.cc gate_report.cc report.cc
  PUBLIC_DEPS carbench::batch carbench::sim
  PRIVATE_DEPS fmt::fmt)
