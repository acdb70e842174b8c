carbench_add_test(test_estimation
  SOURCES unicycle_sim.cc test_kinematics.cc test_complementary_filter.cc
          test_ekf.cc test_jp61.cc test_registry.cc test_odometry_calibration.cc
          ../support/allocation_counter.cc
  DEPS carbench::estimation)
