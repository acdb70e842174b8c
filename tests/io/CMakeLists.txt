carbench_add_test(test_io
  SOURCES test_ros_bag.cc test_recorder_score.cc test_calibration_sim.cc
  DEPS carbench::io carbench::scenario)
if(TARGET carbench)
  add_test(NAME ros_cli_smoke COMMAND ${CMAKE_COMMAND} -DCARBENCH=$<TARGET_FILE:carbench> -DSOURCE_DIR=${CARBENCH_SOURCE_DIR}
           -P ${CMAKE_CURRENT_SOURCE_DIR}/ros_cli_smoke.cmake)
endif()
