carbench_add_test(test_control
  SOURCES test_control_laws.cc test_limiter.cc test_registry.cc test_progress.cc test_closed_loop.cc
          test_mpc.cc test_regulated_pure_pursuit.cc ../support/allocation_counter.cc
  DEPS carbench::control)
