carbench_add_test(test_report
  SOURCES test_svg_plot.cc test_world_plan.cc test_run_report.cc test_sweep_gate_report.cc test_browser.cc report_fixture.cc
  DEPS carbench::report)
