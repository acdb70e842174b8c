include(GoogleTest)

# The public data sets beside the repository (../shared/data from its root); tests that need them
# skip without them, and fail under CI=true (tests/support/test_data.h).
set(CARBENCH_SHARED_DATA_DIR "" CACHE PATH "The public data sets (default: ../shared/data beside the repository)")
if(CARBENCH_SHARED_DATA_DIR)
  set(carbench_shared_data ${CARBENCH_SHARED_DATA_DIR})
else()
  get_filename_component(carbench_shared_data ${CARBENCH_SOURCE_DIR}/../shared/data ABSOLUTE)
endif()

# carbench_add_test(NAME SOURCES... DEPS ...): one GoogleTest program, tests discovered by ctest.
function(carbench_add_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_DEPS} GTest::gtest GTest::gtest_main)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/src ${PROJECT_SOURCE_DIR}/tests)
  target_compile_definitions(${name} PRIVATE CARBENCH_TEST_DATA_DIR="${CARBENCH_SOURCE_DIR}"
                                             CARBENCH_SHARED_DATA_DIR="${carbench_shared_data}")
  carbench_target_options(${name})
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES ENVIRONMENT "CARBENCH_DATA_DIR=${CARBENCH_SOURCE_DIR}")
endfunction()

# carbench_add_cli_test(NAME SCRIPT [TIMEOUT s]): a cmake -P script (SCRIPT, relative to this
# folder) that drives the carbench command; it gets -DCARBENCH, -DSOURCE_DIR and -DBINARY_DIR.
function(carbench_add_cli_test name script)
  cmake_parse_arguments(ARG "" "TIMEOUT" "" ${ARGN})
  add_test(NAME ${name}
           COMMAND ${CMAKE_COMMAND} -DCARBENCH=$<TARGET_FILE:carbench> -DSOURCE_DIR=${CARBENCH_SOURCE_DIR}
                   -DBINARY_DIR=${CMAKE_CURRENT_BINARY_DIR} -P ${PROJECT_SOURCE_DIR}/tests/${script})
  if(ARG_TIMEOUT)
    set_tests_properties(${name} PROPERTIES TIMEOUT ${ARG_TIMEOUT})
  endif()
endfunction()

carbench_add_test(test_core
  SOURCES core/test_angles.cc core/test_random.cc core/test_params.cc core/test_time.cc core/test_map_io.cc
          core/test_sliding_queue.cc support/allocation_counter.cc
  DEPS carbench::core)

carbench_add_test(test_sim
  SOURCES sim/test_assets.cc sim/test_motor.cc sim/test_drive.cc sim/test_lidar.cc sim/test_imu_jp61.cc
          sim/test_driver.cc sim/test_determinism.cc sim/test_bad_input.cc sim/test_encoders.cc
          sim/test_map_world.cc sim/test_urdf_import.cc
          sim/test_world_map.cc sim/test_world_gen.cc sim/test_barn_files.cc sim/test_contact_culling.cc sim/test_ray_caster.cc
          sim/test_skid_steer.cc
  DEPS carbench::sim)

foreach(module planning control estimation slam scenario batch report render io)
  add_subdirectory(${module})
endforeach()

carbench_add_cli_test(cli_smoke app/cli_smoke.cmake)

carbench_add_cli_test(cli_config_files app/config_files.cmake TIMEOUT 600)

carbench_add_cli_test(hostile_input app/hostile_input.cmake TIMEOUT 300)
# BARN's world and path files through barn_dir, and the barn_test50 sweep
carbench_add_cli_test(barn_files app/barn_files.cmake TIMEOUT 300)

# No function in src/ is longer than 80 lines (scripts/function-lengths.sh, Universal Ctags).
add_test(NAME function_length COMMAND bash scripts/function-lengths.sh src 80
         WORKING_DIRECTORY ${CARBENCH_SOURCE_DIR})

# Every command line of the README runs as written (or its named cheap check), from a scratch
# copy of the repository: the README and the program agree. Not under the sanitizers: it tests
# the documentation, its code paths have their own tests, and ASan makes its 3 minutes 30.
if(NOT CARBENCH_SANITIZE)
  add_test(NAME readme_commands
           COMMAND python3 ${CARBENCH_SOURCE_DIR}/scripts/readme-commands.py --readme ${CARBENCH_SOURCE_DIR}/README.md
                   --build ${CMAKE_BINARY_DIR} --work ${CMAKE_CURRENT_BINARY_DIR}/readme_commands
                   --shared-data ${carbench_shared_data})
  set_tests_properties(readme_commands PROPERTIES TIMEOUT 900 LABELS docs)
endif()

# Every package scripts/install-deps.sh installs is used by the sources or the tests (Debian only).
add_test(NAME deps_used COMMAND python3 ${CARBENCH_SOURCE_DIR}/scripts/deps-used.py ${CARBENCH_SOURCE_DIR})
set_tests_properties(deps_used PROPERTIES SKIP_RETURN_CODE 77)
