find_package(OpenSSL REQUIRED)
carbench_add_library(scenario
  SOURCES metrics.cc scenario.cc run_context.cc run_tasks.cc runner.cc results.cc navigation_stage.cc
  PUBLIC_DEPS carbench::core carbench::sim carbench::planning carbench::control carbench::estimation carbench::slam
  PRIVATE_DEPS OpenSSL::Crypto fmt::fmt)
target_compile_definitions(carbench_scenario PRIVATE CARBENCH_VERSION="${PROJECT_VERSION}")
