include(GoogleTest)

# carbench_add_test(NAME SOURCES... DEPS ...): one GoogleTest program, tests discovered by ctest.
function(carbench_add_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_DEPS} GTest::gtest GTest::gtest_main)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/src ${PROJECT_SOURCE_DIR}/tests)
  target_compile_definitions(${name} PRIVATE CARBENCH_TEST_DATA_DIR="${CARBENCH_SOURCE_DIR}")
  carbench_target_options(${name})
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES ENVIRONMENT "CARBENCH_DATA_DIR=${CARBENCH_SOURCE_DIR}")
endfunction()

carbench_add_test(test_core
  SOURCES core/test_angles.cc core/test_random.cc core/test_params.cc core/test_time.cc core/test_map_io.cc
  DEPS carbench::core)

carbench_add_test(test_sim
  SOURCES sim/test_assets.cc sim/test_motor.cc sim/test_drive.cc sim/test_lidar.cc sim/test_imu_jp61.cc
          sim/test_driver.cc sim/test_determinism.cc sim/test_bad_input.cc sim/test_encoders.cc
          sim/test_map_world.cc sim/test_urdf_import.cc
          sim/test_world_map.cc sim/test_world_gen.cc
  DEPS carbench::sim)

foreach(stack_module planning control estimation slam)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${stack_module}/CMakeLists.txt)
    add_subdirectory(${stack_module})
  endif()
endforeach()

if(TARGET carbench_scenario)
  add_subdirectory(scenario)
  add_subdirectory(batch)
endif()
foreach(output_module report render io)
  if(TARGET carbench_${output_module} AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${output_module}/CMakeLists.txt)
    add_subdirectory(${output_module})
  endif()
endforeach()

if(TARGET carbench)
add_test(NAME cli_smoke COMMAND ${CMAKE_COMMAND} -DCARBENCH=$<TARGET_FILE:carbench> -DSOURCE_DIR=${CARBENCH_SOURCE_DIR}
         -P ${CMAKE_CURRENT_SOURCE_DIR}/app/cli_smoke.cmake)
add_test(NAME cli_config_files COMMAND ${CMAKE_COMMAND} -DCARBENCH=$<TARGET_FILE:carbench> -DSOURCE_DIR=${CARBENCH_SOURCE_DIR}
         -P ${CMAKE_CURRENT_SOURCE_DIR}/app/config_files.cmake)
set_tests_properties(cli_config_files PROPERTIES TIMEOUT 600)
endif()
