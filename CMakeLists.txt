cmake_minimum_required(VERSION 3.22)
project(carbench VERSION 0.1.0 LANGUAGES C CXX)

# Default to Release when the user gave no build type; never override a choice.
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(CARBENCH_BUILD_TESTS "Build the GoogleTest suite under tests/" ON)
option(CARBENCH_BUILD_BENCHMARKS "Build the Google Benchmark programs under bench/" ON)
option(CARBENCH_SANITIZE "Build everything with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(CarbenchOptions)

find_package(mujoco 2.2 REQUIRED)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(fmt REQUIRED)
find_package(spdlog REQUIRED)

# Where the shipped assets live; compiled in so tests and the CLI find them from any folder.
set(CARBENCH_SOURCE_DIR ${CMAKE_CURRENT_SOURCE_DIR})

# Every module is built: rendering, SLAM and ROS bag support are not optional (their packages come
# from scripts/install-deps.sh; a missing one stops the configuration with its name).
add_subdirectory(src/core)
add_subdirectory(src/sim)
# The robot stack: these link carbench::core only and never see MuJoCo.
add_subdirectory(src/planning)
add_subdirectory(src/control)
add_subdirectory(src/estimation)
add_subdirectory(src/slam)
# The closed loop, then its consumers, each in its own folder.
add_subdirectory(src/scenario)
add_subdirectory(src/batch)
add_subdirectory(src/report)
add_subdirectory(src/render)
add_subdirectory(src/io)
add_subdirectory(src/app)

if(CARBENCH_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()

# The mutation fuzzer of the readers (fuzz/main.cc); with the tests, ctest runs it (label fuzz).
add_subdirectory(fuzz)

if(CARBENCH_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()
