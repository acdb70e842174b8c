carbench_add_test(test_scenario
  SOURCES test_metrics.cc test_runner.cc test_navigation_runs.cc test_config_files.cc
  DEPS carbench::scenario)
