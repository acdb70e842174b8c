carbench_add_test(test_planning SOURCES test_trajectory.cc test_navigation.cc DEPS carbench::planning)
