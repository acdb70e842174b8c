# carbench-fuzz: the mutation fuzzer of the readers (scenario/suite/sweep/gate JSON, g2o, CARMEN,
# map_server maps, ROS bags). ctest runs each target briefly and replays fuzz/regressions/.
carbench_add_library(fuzz_engine
  SOURCES mutator.cc targets.cc
  PUBLIC_DEPS carbench::core
  PRIVATE_DEPS carbench::batch carbench::slam carbench::io)
target_include_directories(carbench_fuzz_engine PUBLIC ${PROJECT_SOURCE_DIR})
target_compile_definitions(carbench_fuzz_engine PRIVATE CARBENCH_SOURCE_DIR="${CARBENCH_SOURCE_DIR}")

add_executable(carbench-fuzz main.cc)
target_link_libraries(carbench-fuzz PRIVATE carbench::fuzz_engine carbench::core CLI11::CLI11 fmt::fmt)
target_compile_definitions(carbench-fuzz PRIVATE CARBENCH_SOURCE_DIR="${CARBENCH_SOURCE_DIR}")
carbench_target_options(carbench-fuzz)

# ctest: each target for a fixed number of inputs (about 30-45 s each in a Release build; the
# sequence is fixed by --seed, so a failure reproduces), and every saved finding replayed.
if(CARBENCH_BUILD_TESTS)
  set(fuzz_runs config 1500 g2o 400000 carmen 300000 map 50000 bag 50000)
  while(fuzz_runs)
    list(POP_FRONT fuzz_runs target runs)
    add_test(NAME fuzz_${target}
             COMMAND carbench-fuzz ${target} --runs ${runs} --seed 1 --crashes ${CMAKE_CURRENT_BINARY_DIR}/findings)
    set_tests_properties(fuzz_${target} PROPERTIES LABELS fuzz TIMEOUT 900)
    file(GLOB regressions ${CMAKE_CURRENT_SOURCE_DIR}/regressions/${target}/*)
    if(regressions)
      add_test(NAME fuzz_${target}_regressions
               COMMAND carbench-fuzz ${target} --replay ${CMAKE_CURRENT_SOURCE_DIR}/regressions/${target}
                       --crashes ${CMAKE_CURRENT_BINARY_DIR}/findings)
      set_tests_properties(fuzz_${target}_regressions PROPERTIES LABELS fuzz TIMEOUT 300)
    endif()
  endwhile()
endif()
