# Hostile input (issue 19's reproducers): every case exits 2 with a message naming the file, key
# or option, never aborts (134) or segfaults (139), and leaves nothing behind in the folder it
# ran in. Each command runs in an empty folder that is listed afterwards.
include(${CMAKE_CURRENT_LIST_DIR}/../support/cli_test.cmake)

set(tmp ${BINARY_DIR}/hostile_input)
file(REMOVE_RECURSE ${tmp})
file(MAKE_DIRECTORY ${tmp}/cwd)
set(track ${SOURCE_DIR}/scenarios/standard_track.json)

# run_in_cwd(EXPECTED_TEXT cmd...): exit 2, TEXT in the output, the working folder still empty.
function(run_in_cwd text)
  execute_process(COMMAND ${ARGN} WORKING_DIRECTORY ${tmp}/cwd RESULT_VARIABLE code OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT code EQUAL 2)
    message(FATAL_ERROR "expected exit 2, got ${code}: ${ARGN}\n${out}\n${err}")
  endif()
  string(FIND "${out}${err}" "${text}" pos)
  if(pos EQUAL -1)
    message(FATAL_ERROR "expected '${text}' in the output of ${ARGN}:\n${out}${err}")
  endif()
  file(GLOB left ${tmp}/cwd/*)
  if(left)
    message(FATAL_ERROR "${ARGN} left files behind: ${left}")
  endif()
endfunction()

# 1. Numbers that overflow a double, in a file and on the command line.
file(READ ${track} text)
string(REPLACE "\"duration_s\": " "\"duration_s\": 1e400, \"x_\": " big "${text}")
file(WRITE ${tmp}/big.json "${big}")
run_in_cwd("big.json: invalid JSON" ${CARBENCH} validate ${tmp}/big.json)
run_in_cwd("big.json: invalid JSON" ${CARBENCH} run ${tmp}/big.json)
run_in_cwd("duration_s must be a number" ${CARBENCH} run ${track} --set duration_s=1e400)

# 2. Deep nesting: an error at parse time, before anything recurses.
string(REPEAT "{\"a\":" 100000 open)
string(REPEAT "}" 100000 close)
file(WRITE ${tmp}/deep_object.json "${open}1${close}")
string(REPEAT "[" 100000 open)
string(REPEAT "]" 100000 close)
file(WRITE ${tmp}/deep_array.json "${open}${close}")
foreach(f deep_object deep_array)
  run_in_cwd("nested deeper than 64 levels" ${CARBENCH} validate ${tmp}/${f}.json)
  run_in_cwd("nested deeper than 64 levels" ${CARBENCH} run ${tmp}/${f}.json)
  run_in_cwd("nested deeper than 64 levels" ${CARBENCH} drive --config ${tmp}/${f}.json --duration 0.1)
  run_in_cwd("nested deeper than 64 levels" ${CARBENCH} model --config ${tmp}/${f}.json --out ${tmp}/m.xml)
endforeach()

# 4. Names that would become paths outside results/, or too long for the file system.
string(REPEAT "a" 300 long)
foreach(name .. . ../../escape /tmp/abs ${long})
  run_in_cwd("name = " ${CARBENCH} run ${track} --set name=${name})
endforeach()
file(WRITE ${tmp}/escape_sweep.json "{\"name\": \"..\", \"base\": \"${track}\", \"seeds\": [1]}")
run_in_cwd("is a relative folder, not a name" ${CARBENCH} sweep ${tmp}/escape_sweep.json)

# 5. An --out that cannot be a folder (a file in the way, /proc).
file(WRITE ${tmp}/a_file "")
file(WRITE ${tmp}/tiny.clf "ODOM 0 0 0 0 0 0 1 host 1\n")
foreach(i RANGE 0 9)
  math(EXPR t "10 + ${i}")
  file(APPEND ${tmp}/tiny.clf "FLASER 5 1 1 1 1 1 0 0 0 0 0 0 ${t} host ${t}\n")
endforeach()
run_in_cwd("--out ${tmp}/a_file: cannot create the folder: Not a directory" ${CARBENCH} slam ${tmp}/tiny.clf --out ${tmp}/a_file --quiet)
run_in_cwd("--out /proc/carbench_x: cannot create the folder" ${CARBENCH} slam ${tmp}/tiny.clf --out /proc/carbench_x --quiet)

# 6. model --out onto an existing folder: an error, no .tmp left.
file(MAKE_DIRECTORY ${tmp}/a_dir)
run_in_cwd("a_dir: cannot write: Is a directory" ${CARBENCH} model --out ${tmp}/a_dir)
if(EXISTS ${tmp}/a_dir.tmp)
  message(FATAL_ERROR "model left a_dir.tmp behind")
endif()

# 8. A sweep whose axes each fit but multiply past the case limit: refused before expanding.
file(WRITE ${tmp}/huge_sweep.json "{\"name\": \"huge\", \"base\": \"${track}\", \"grid\": {
  \"car.motor.tau_s\": {\"from\": 0.04, \"to\": 0.2, \"steps\": 100},
  \"controller.lookahead_gain\": {\"from\": 0.4, \"to\": 1.5, \"steps\": 100},
  \"duration_s\": {\"from\": 5, \"to\": 10, \"steps\": 100}},
  \"seeds\": {\"from\": 1, \"to\": 100}}")
run_in_cwd("is more than 1000000 cases" ${CARBENCH} sweep ${tmp}/huge_sweep.json --list)

# Options: NaN and inf are not numbers, integers must fit 64 bits (whatever command declares them).
run_in_cwd("--duration: nan is not a finite number" ${CARBENCH} drive --duration nan)
run_in_cwd("--v: inf is not a finite number" ${CARBENCH} drive --v inf)
run_in_cwd("--seed: 99999999999999999999 does not fit a 64-bit integer" ${CARBENCH} run ${track} --seed 99999999999999999999)
run_in_cwd("--max-gap: nan is not a finite number" ${CARBENCH} eval-relations a.tum b.txt --max-gap nan)

# Enumerations are checked whatever else the command line says (a budget of 1 used to skip it).
run_in_cwd("--algorithm: nope not in" ${CARBENCH} tune ${track} --params controller.lookahead_gain=0.5:1.0 --budget 1 --algorithm nope)
run_in_cwd("--video-metric: bogus is not a metric" ${CARBENCH} sweep ${SOURCE_DIR}/scenarios/sweeps/lag_x_lookahead.json --video-metric bogus --list)

# posegraph of what is not a 2-D g2o graph: a folder, an empty file, text, a 3-D graph.
file(MAKE_DIRECTORY ${tmp}/graph_dir)
file(WRITE ${tmp}/empty.g2o "")
file(WRITE ${tmp}/garbage.g2o "garbage here\n")
file(WRITE ${tmp}/se3.g2o "VERTEX_SE3:QUAT 0 0 0 0 0 0 0 1\nVERTEX_SE3:QUAT 1 1 0 0 0 0 0 1\n")
run_in_cwd("graph_dir: is a folder, expected a g2o file" ${CARBENCH} posegraph ${tmp}/graph_dir)
foreach(f empty garbage se3)
  run_in_cwd("${f}.g2o: no VERTEX_SE2 or EDGE_SE2 line" ${CARBENCH} posegraph ${tmp}/${f}.g2o)
endforeach()

# A command that fails on its input leaves no --out folder (relative: it would appear in cwd).
file(WRITE ${tmp}/bad.bag "not a bag\n")
run_in_cwd("bad.bag: not a readable ROS 1 bag" ${CARBENCH} tum ${tmp}/bad.bag --out tum_out)
run_in_cwd("bad.bag: not a readable ROS 1 bag" ${CARBENCH} replay --bag ${tmp}/bad.bag --scenario ${track} --out replay_out)
run_in_cwd("no FLASER" ${CARBENCH} slam ${tmp}/empty.g2o --out slam_out --quiet)

# A suite with one scenario twice (different controllers): refused before running, for run,
# validate and baseline update alike, with the fix in the message.
file(WRITE ${tmp}/twice.json "{\"name\": \"twice\", \"scenarios\": [\"${track}\", {\"file\": \"${track}\", \"set\": {\"controller.type\": \"stanley\"}}]}")
foreach(cmd "run" "validate")
  run_in_cwd("scenarios entries 1 and 2 are both named \"standard_track\"" ${CARBENCH} ${cmd} ${tmp}/twice.json)
endforeach()
run_in_cwd("scenarios entries 1 and 2 are both named \"standard_track\"" ${CARBENCH} baseline update ${tmp}/twice.json --out twice_baseline)

# A URDF whose robot name is a path: refused before any model or mesh file is written.
file(READ ${SOURCE_DIR}/models/turtlebot3_burger_like.urdf urdf)
foreach(evil "../../X" "/tmp/carbench_evil")
  string(REPLACE "<robot name=\"turtlebot3_burger_like\"" "<robot name=\"${evil}\"" bad "${urdf}")
  file(WRITE ${tmp}/evil.urdf "${bad}")
  run_in_cwd("<robot name=\"${evil}\"> may hold only letters" ${CARBENCH} import-urdf ${tmp}/evil.urdf)
endforeach()

# validate checks what run would: a world XML that does not compile, a URDF urdfdom cannot
# parse and a truncated PGM are exit 2 there, before anything runs.
file(WRITE ${tmp}/broken.xml "<mujoco><worldbody><geom type=\"box\" size=\"1\"/></worldbody")
file(WRITE ${tmp}/broken.urdf "<robot name=\"x\"><link name=\"a\"></robot>")
file(WRITE ${tmp}/broken.pgm "P5\n10 10\n255\n abc")
file(READ ${SOURCE_DIR}/worlds/map_room.yaml yaml)
string(REPLACE "map_room.pgm" "broken.pgm" yaml "${yaml}")
file(WRITE ${tmp}/broken.yaml "${yaml}")
run_in_cwd("with the car does not compile" ${CARBENCH} validate ${track} --set world.file=${tmp}/broken.xml)
run_in_cwd("broken.urdf: not a valid URDF" ${CARBENCH} validate ${track} --set car.urdf=${tmp}/broken.urdf)
run_in_cwd("broken.pgm: PGM data truncated" ${CARBENCH} validate ${track} --set world.file=${tmp}/broken.yaml)

# run / score into a folder that holds someone's files: refused (nothing added), --force writes.
file(MAKE_DIRECTORY ${tmp}/cwd/mine)
file(WRITE ${tmp}/cwd/mine/notes.txt "mine")
execute_process(COMMAND ${CARBENCH} run ${track} --set duration_s=0.5 --out mine --quiet WORKING_DIRECTORY ${tmp}/cwd
                RESULT_VARIABLE code ERROR_VARIABLE err)
file(GLOB mine ${tmp}/cwd/mine/*)
list(LENGTH mine n)
if(NOT code EQUAL 2 OR NOT err MATCHES "the folder holds files that are not this command's output \\(e.g. notes.txt\\)" OR NOT n EQUAL 1)
  message(FATAL_ERROR "run --out into a folder of other files: exit ${code}, ${n} files: ${err}")
endif()
execute_process(COMMAND ${CARBENCH} run ${track} --set duration_s=0.5 --out mine --quiet --force WORKING_DIRECTORY ${tmp}/cwd
                RESULT_VARIABLE code)
if(NOT EXISTS ${tmp}/cwd/mine/result.json OR NOT EXISTS ${tmp}/cwd/mine/notes.txt)
  message(FATAL_ERROR "run --force did not write beside the other files (exit ${code})")
endif()
# An earlier run's folder is rewritten without --force (a re-run of the same command).
execute_process(COMMAND ${CARBENCH} run ${track} --set duration_s=0.5 --out mine --quiet WORKING_DIRECTORY ${tmp}/cwd
                RESULT_VARIABLE code)
if(code EQUAL 2)
  message(FATAL_ERROR "run into an earlier run's folder was refused")
endif()
# The other commands that write into an --out folder refuse it the same way, before any work.
file(REMOVE_RECURSE ${tmp}/cwd/mine)
file(MAKE_DIRECTORY ${tmp}/mine)
file(WRITE ${tmp}/mine/notes.txt "mine")
set(bag ${SOURCE_DIR}/fuzz/regressions/bag/index_offset_outside_chunk.bag)
foreach(cmd "slam;${tmp}/tiny.clf;--quiet" "tum;${bag}" "replay;--bag;${bag};--scenario;${track}"
            "score;--bag;${bag}" "gate;${tmp}/mine;--baseline;${tmp}/mine")
  run_in_cwd("--out ${tmp}/mine: the folder holds files that are not this command's output (e.g. notes.txt)" ${CARBENCH} ${cmd} --out ${tmp}/mine)
endforeach()
file(GLOB mine ${tmp}/mine/*)
list(LENGTH mine n)
if(NOT n EQUAL 1)
  message(FATAL_ERROR "a refused --out folder was written into: ${mine}")
endif()

# check loads what its help promises: the shipped URDF (.dae meshes, converted as a run does),
# generated worlds and a map; a missing URDF is exit 2.
execute_process(COMMAND ${CARBENCH} check ${SOURCE_DIR}/models/turtlebot3_burger_like.urdf barn:12 corridor:3
                        ${SOURCE_DIR}/worlds/map_room.yaml office
                WORKING_DIRECTORY ${tmp}/cwd RESULT_VARIABLE code OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT code EQUAL 0 OR NOT out MATCHES "turtlebot3_burger_like.urdf: ok" OR NOT out MATCHES "barn:12: ok")
  message(FATAL_ERROR "check of the shipped URDF and generated worlds: exit ${code}\n${out}${err}")
endif()
run_in_cwd("nope.urdf: URDF file not found" ${CARBENCH} check nope.urdf)

# validate reads every kind of file carbench reads, each as its command does.
execute_process(COMMAND ${CARBENCH} validate ${SOURCE_DIR}/fuzz/corpus/g2o/square_fix.g2o ${SOURCE_DIR}/fuzz/corpus/carmen/intel_head.clf
                        ${SOURCE_DIR}/models/turtlebot3_burger_like.urdf ${SOURCE_DIR}/worlds/map_room.yaml ${SOURCE_DIR}/worlds/office.xml
                WORKING_DIRECTORY ${tmp}/cwd RESULT_VARIABLE code OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT code EQUAL 0 OR NOT out MATCHES "square_fix.g2o: ok \\(g2o pose graph: 4 poses, 4 edges\\)" OR NOT out MATCHES "intel_head.clf: ok \\(CARMEN log: 5 scans")
  message(FATAL_ERROR "validate of a g2o, a CARMEN log, a URDF, a map and a world: exit ${code}\n${out}${err}")
endif()
run_in_cwd("index_offset_outside_chunk.bag: not a readable ROS 1 bag: the record at byte" ${CARBENCH} validate ${SOURCE_DIR}/fuzz/regressions/bag/index_offset_outside_chunk.bag)
run_in_cwd("graph_dir: is a folder, expected a file" ${CARBENCH} validate ${tmp}/graph_dir)
run_in_cwd("--set applies to JSON files only" ${CARBENCH} validate ${SOURCE_DIR}/worlds/office.xml --set duration_s=1)

# Nothing escaped the working folder: no file named by the hostile names above appeared beside it,
# above it, or at the absolute paths they named.
foreach(p ${tmp}/escape ${BINARY_DIR}/escape ${tmp}/X.xml ${BINARY_DIR}/X.xml ${tmp}/results /tmp/abs /tmp/carbench_evil
          /tmp/carbench_evil.xml)
  if(EXISTS ${p})
    message(FATAL_ERROR "a hostile name wrote outside the working folder: ${p}")
  endif()
endforeach()
