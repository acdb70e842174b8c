find_package(OpenSSL REQUIRED)
# The git commit of the source tree, refreshed at every build (cmake/write_commit.cmake).
set(commit_cc ${CMAKE_CURRENT_BINARY_DIR}/generated/commit.cc)
add_custom_target(carbench_commit
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${CARBENCH_SOURCE_DIR} -DOUT=${commit_cc} -P ${PROJECT_SOURCE_DIR}/cmake/write_commit.cmake
  BYPRODUCTS ${commit_cc}
  COMMENT "carbench commit id"
  VERBATIM)
# ... and once now, so the file exists before the first build.
execute_process(COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${CARBENCH_SOURCE_DIR} -DOUT=${commit_cc} -P ${PROJECT_SOURCE_DIR}/cmake/write_commit.cmake)
carbench_add_library(scenario
  SOURCES metrics.cc scenario.cc run_context.cc run_tasks.cc runner.cc results.cc navigation_stage.cc ${commit_cc}
  PUBLIC_DEPS carbench::core carbench::sim carbench::planning carbench::control carbench::estimation carbench::slam
  PRIVATE_DEPS OpenSSL::Crypto fmt::fmt)
add_dependencies(carbench_scenario carbench_commit)
target_compile_definitions(carbench_scenario PRIVATE CARBENCH_VERSION="${PROJECT_VERSION}")
