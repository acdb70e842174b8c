carbench_add_library(planning
  SOURCES trajectory.cc segment_chain.cc waypoint_spline.cc costmap.cc global_planner.cc dwa.cc navigator.cc
  PUBLIC_DEPS carbench::core)
