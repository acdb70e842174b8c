carbench_add_test(test_scenario
  SOURCES test_metrics.cc test_runner.cc
  DEPS carbench::scenario)
