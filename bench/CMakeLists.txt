# carbench_add_bench(NAME DEPS ...): one Google Benchmark program bench/NAME.cc; it finds the
# shipped assets through CARBENCH_BENCH_DATA_DIR.
function(carbench_add_bench name)
  cmake_parse_arguments(ARG "" "" "DEPS" ${ARGN})
  add_executable(${name} ${name}.cc)
  target_link_libraries(${name} PRIVATE ${ARG_DEPS} benchmark::benchmark)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/src)
  target_compile_definitions(${name} PRIVATE CARBENCH_BENCH_DATA_DIR="${CARBENCH_SOURCE_DIR}")
  carbench_target_options(${name})
endfunction()

carbench_add_bench(bench_sim DEPS carbench::sim)
carbench_add_bench(bench_scenario DEPS carbench::scenario)
carbench_add_bench(bench_render DEPS carbench::render)
carbench_add_bench(bench_control DEPS carbench::control)
carbench_add_bench(bench_slam DEPS carbench::slam)
carbench_add_bench(bench_planning DEPS carbench::planning)
