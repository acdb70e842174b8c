file(GLOB batch_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cc)
carbench_add_test(test_batch SOURCES ${batch_tests} DEPS carbench::batch)

# Dogfooding the gate: the smoke suite, run fresh, must not regress against the committed
# baseline results/baselines/smoke (docs/gating.md).
carbench_add_cli_test(gate_smoke batch/gate_smoke.cmake TIMEOUT 600)
# The league suite in its smoke configuration: sweep, league table, and `run` refusing a league.
carbench_add_cli_test(league_smoke batch/league_smoke.cmake TIMEOUT 120)
# carbench sweep --slurm on a real single-node Slurm (scripts/slurm-local.sh), one program so one
# cluster serves its tests. Without Slurm it prints SKIPPED and ctest counts it skipped.
add_executable(test_slurm slurm/test_slurm.cc)
target_link_libraries(test_slurm PRIVATE carbench::core GTest::gtest GTest::gtest_main)
target_include_directories(test_slurm PRIVATE ${PROJECT_SOURCE_DIR}/src ${PROJECT_SOURCE_DIR}/tests)
target_compile_definitions(test_slurm PRIVATE CARBENCH_TEST_DATA_DIR="${CARBENCH_SOURCE_DIR}"
                                              CARBENCH_BINARY_PATH="$<TARGET_FILE:carbench>")
carbench_target_options(test_slurm)
add_dependencies(test_slurm carbench)
add_test(NAME slurm_sweep COMMAND test_slurm)
set_tests_properties(slurm_sweep PROPERTIES LABELS slurm TIMEOUT 600 SKIP_REGULAR_EXPRESSION "\\[  SKIPPED \\]")
