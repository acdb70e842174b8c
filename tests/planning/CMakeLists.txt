carbench_add_test(test_planning SOURCES test_trajectory.cc DEPS carbench::planning)
