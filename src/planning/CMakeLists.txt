carbench_add_library(planning
  SOURCES trajectory.cc segment_chain.cc waypoint_spline.cc
  PUBLIC_DEPS carbench::core)
