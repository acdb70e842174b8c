file(GLOB batch_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cc)
carbench_add_test(test_batch SOURCES ${batch_tests} DEPS carbench::batch)

# Dogfooding the gate: the smoke suite, run fresh, must not regress against the committed
# baseline results/baselines/smoke (docs/gating.md).
if(TARGET carbench)
  add_test(NAME gate_smoke
           COMMAND ${CMAKE_COMMAND} -DCARBENCH=$<TARGET_FILE:carbench> -DSOURCE_DIR=${CARBENCH_SOURCE_DIR}
                   -DBINARY_DIR=${CMAKE_CURRENT_BINARY_DIR} -P ${CMAKE_CURRENT_SOURCE_DIR}/gate_smoke.cmake)
  set_tests_properties(gate_smoke PROPERTIES TIMEOUT 600)
endif()

# The league suite in its smoke configuration: sweep, league table, and `run` refusing a league.
if(TARGET carbench)
  add_test(NAME league_smoke
           COMMAND ${CMAKE_COMMAND} -DCARBENCH=$<TARGET_FILE:carbench> -DSOURCE_DIR=${CARBENCH_SOURCE_DIR}
                   -DBINARY_DIR=${CMAKE_CURRENT_BINARY_DIR} -P ${CMAKE_CURRENT_SOURCE_DIR}/league_smoke.cmake)
  set_tests_properties(league_smoke PROPERTIES TIMEOUT 120)
endif()
