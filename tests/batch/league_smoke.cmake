# The league in its smoke configuration (scenarios/suites/league_smoke.json): every controller on
# two short scenarios through `carbench sweep`, then `carbench report` must render the league
# table with every controller, and `carbench run` must refuse the league (it has a grid).
# Invoked by ctest (tests/batch/CMakeLists.txt) with -DCARBENCH, -DSOURCE_DIR, -DBINARY_DIR.
foreach(var CARBENCH SOURCE_DIR BINARY_DIR)
  if(NOT DEFINED ${var})
    message(FATAL_ERROR "league_smoke.cmake needs -D${var}=...")
  endif()
endforeach()

set(ENV{CARBENCH_DATA_DIR} ${SOURCE_DIR})
set(out ${BINARY_DIR}/league_smoke)
file(REMOVE_RECURSE ${out})
execute_process(COMMAND ${CARBENCH} sweep ${SOURCE_DIR}/scenarios/suites/league_smoke.json --out ${out} -j 2 --quiet
                RESULT_VARIABLE code OUTPUT_VARIABLE o ERROR_VARIABLE e)
if(NOT code EQUAL 0)
  message(FATAL_ERROR "the league smoke sweep exited ${code} (every case should pass):\n${o}\n${e}")
endif()
execute_process(COMMAND ${CARBENCH} report ${out} RESULT_VARIABLE code OUTPUT_VARIABLE o ERROR_VARIABLE e)
if(NOT code EQUAL 0)
  message(FATAL_ERROR "carbench report of the league exited ${code}:\n${o}\n${e}")
endif()
file(READ ${out}/report.md md)
foreach(needle "## League table" "## Who wins where" "| pure_pursuit |" "| regulated_pure_pursuit |" "| stanley |" "| pid |"
               "| sliding_mode |" "| mpc |")
  string(FIND "${md}" "${needle}" at)
  if(at EQUAL -1)
    message(FATAL_ERROR "the league report lacks '${needle}':\n${md}")
  endif()
endforeach()
execute_process(COMMAND ${CARBENCH} run ${SOURCE_DIR}/scenarios/suites/league_smoke.json --out ${BINARY_DIR}/league_smoke_run --quiet
                RESULT_VARIABLE code OUTPUT_VARIABLE o ERROR_VARIABLE e)
if(NOT code EQUAL 2 OR NOT e MATCHES "carbench sweep")
  message(FATAL_ERROR "carbench run of a league should exit 2 and point to carbench sweep; got ${code}:\n${o}\n${e}")
endif()
message(STATUS "league smoke: sweep, league table and refusal as expected")
