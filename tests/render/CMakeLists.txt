carbench_add_test(test_render
  SOURCES test_render_options.cc test_overlays.cc test_video.cc
  DEPS carbench::render)

if(TARGET carbench)
  add_test(NAME render_cli COMMAND ${CMAKE_COMMAND} -DCARBENCH=$<TARGET_FILE:carbench> -DSOURCE_DIR=${CARBENCH_SOURCE_DIR}
           -P ${CMAKE_CURRENT_SOURCE_DIR}/render_cli.cmake)
endif()
