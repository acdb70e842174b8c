carbench_add_test(test_io
  SOURCES test_ros_bag.cc test_recorder_score.cc test_bag_localization.cc test_calibration_sim.cc
  DEPS carbench::io carbench::scenario)
carbench_add_cli_test(ros_cli_smoke io/ros_cli_smoke.cmake)
