file(GLOB batch_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cc)
carbench_add_test(test_batch SOURCES ${batch_tests} DEPS carbench::batch)

# Dogfooding the gate: the smoke suite, run fresh, must not regress against the committed
# baseline results/baselines/smoke (docs/gating.md).
carbench_add_cli_test(gate_smoke batch/gate_smoke.cmake TIMEOUT 600)
# The league suite in its smoke configuration: sweep, league table, and `run` refusing a league.
carbench_add_cli_test(league_smoke batch/league_smoke.cmake TIMEOUT 120)
