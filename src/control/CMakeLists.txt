# Path-tracking controllers. MuJoCo-free: links carbench::core only.
carbench_add_library(control
  SOURCES control_laws.cc limiter.cc tracker.cc pure_pursuit.cc stanley.cc pid.cc sliding_mode.cc registry.cc
  PUBLIC_DEPS carbench::core)
