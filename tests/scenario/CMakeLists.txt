carbench_add_test(test_scenario
  SOURCES test_metrics.cc test_runner.cc test_navigation_runs.cc
  DEPS carbench::scenario)
