# Path-tracking controllers. MuJoCo-free: links carbench::core (and the header-only Eigen) only.
carbench_add_library(control
  SOURCES control_laws.cc limiter.cc tracker.cc pure_pursuit.cc stanley.cc pid.cc sliding_mode.cc
          regulated_pure_pursuit.cc mpc.cc registry.cc
  PUBLIC_DEPS carbench::core Eigen3::Eigen)
