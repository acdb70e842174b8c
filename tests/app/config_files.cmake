# Command-line test of the configuration files: `carbench validate` accepts every shipped
# scenario, suite, league and sweep file; a suite whose "name" is a number, a sweep whose "grid"
# is not an object and a goal that is a string other than "world" exit 2 from validate and from
# run / sweep, with the file and the key named and nothing written.
include(${CMAKE_CURRENT_LIST_DIR}/../support/cli_test.cmake)

set(ENV{CARBENCH_DATA_DIR} ${SOURCE_DIR})
set(tmp ${CMAKE_CURRENT_BINARY_DIR}/config_files)
file(REMOVE_RECURSE ${tmp})
file(MAKE_DIRECTORY ${tmp})

file(GLOB shipped ${SOURCE_DIR}/scenarios/*.json ${SOURCE_DIR}/scenarios/suites/*.json ${SOURCE_DIR}/scenarios/sweeps/*.json)
# barn_test50 needs BARN's worlds 200-299 from a checkout of the-barn-challenge: barn_files.cmake
# checks it with one and without.
list(FILTER shipped EXCLUDE REGEX "/barn_test50\\.json$")
run(0 ${CARBENCH} validate ${shipped})
foreach(needle "league.json: ok (league of 300 cases)" "smoke.json: ok (suite of 17)" "lag_x_lookahead.json: ok (sweep of 50 cases)"
               "standard_track.json: ok (standard_track)")
  expect_in("${needle}")
endforeach()
file(WRITE ${tmp}/gate.json "{\"metrics\": {\"lateral_rms_m\": {\"abs\": 0.001}}, \"ignore\": [\"wall_time_s\"]}")
run(0 ${CARBENCH} validate ${tmp}/gate.json)
expect_in("gate.json: ok (gate file)")

# Each bad file: validate and the command that would run it exit 2, naming the file and the key,
# and leave no output folder.
function(expect_rejected file key)
  run(2 ${CARBENCH} validate ${file})
  expect_in("${file}")
  expect_in("${key}")
  run(2 ${CARBENCH} ${ARGN} --out ${tmp}/out --quiet)
  expect_in("${file}")
  expect_in("${key}")
  if(EXISTS ${tmp}/out)
    message(FATAL_ERROR "a rejected file left output in ${tmp}/out: ${ARGN}")
  endif()
endfunction()

file(WRITE ${tmp}/suite_name.json "{\"name\": 3, \"scenarios\": [\"${SOURCE_DIR}/scenarios/standard_track.json\"]}")
expect_rejected(${tmp}/suite_name.json "name must be a string" run ${tmp}/suite_name.json)

file(WRITE ${tmp}/sweep_grid.json "{\"base\": \"${SOURCE_DIR}/scenarios/standard_track.json\", \"grid\": [0.1, 0.2]}")
expect_rejected(${tmp}/sweep_grid.json "grid must be an object" sweep ${tmp}/sweep_grid.json)

file(READ ${SOURCE_DIR}/scenarios/nav_office.json office)
string(JSON goal_scenario SET "${office}" goal "\"north\"")
file(WRITE ${tmp}/goal_north.json "${goal_scenario}")
expect_rejected(${tmp}/goal_north.json "goal = \"north\" is not one of: world" run ${tmp}/goal_north.json)
