# Command-line test of BARN's files (world.generator.barn_dir, src/sim/barn_files.h): a BARN
# folder without the world or the path file for N, a world without cylinders, a malformed .npy
# and a path off the map are exit 2 from validate and from run, naming the file, with nothing
# written; BARN's own files validate; the barn_test50 sweep stops at load without a checkout of
# the-barn-challenge (naming world_204 and barn_dir) and expands to 150 cases with one.
include(${CMAKE_CURRENT_LIST_DIR}/../support/cli_test.cmake)

set(ENV{CARBENCH_DATA_DIR} ${SOURCE_DIR})
set(ENV{CARBENCH_BARN_DIR} "")
set(tmp ${CMAKE_CURRENT_BINARY_DIR}/barn_files)
file(REMOVE_RECURSE ${tmp})
file(MAKE_DIRECTORY ${tmp})
set(barn ${SOURCE_DIR}/scenarios/barn.json)
set(original ${SOURCE_DIR}/tests/data/barn_original)

# validate and run of barn:N from `dir` exit 2, both naming `needle`; run leaves no folder.
function(expect_barn_rejected dir n needle)
  run(2 ${CARBENCH} validate ${barn} --set world.file=barn:${n} --set world.generator.barn_dir=${dir})
  expect_in("${needle}")
  run(2 ${CARBENCH} run ${barn} --set world.file=barn:${n} --set world.generator.barn_dir=${dir} --out ${tmp}/out --quiet)
  expect_in("${needle}")
  if(EXISTS ${tmp}/out)
    message(FATAL_ERROR "a rejected BARN world left output in ${tmp}/out: ${dir} barn:${n}")
  endif()
endfunction()

# CSV folder: world_3.csv without path_3.csv.
file(WRITE ${tmp}/csv/world_3.csv "x,y,radius\n-1,6,0.075\n")
expect_barn_rejected(${tmp}/csv 3 "${tmp}/csv/path_3.csv does not exist")
# BARN's folder (path_files/): path_3.npy without world_3.world.
file(COPY ${original}/path_files/path_0.npy DESTINATION ${tmp}/barn/path_files)
file(RENAME ${tmp}/barn/path_files/path_0.npy ${tmp}/barn/path_files/path_3.npy)
expect_barn_rejected(${tmp}/barn 3 "${tmp}/barn/world_3.world does not exist")
# A world of nothing but the ground plane.
file(WRITE ${tmp}/barn/world_3.world "<sdf version='1.6'><world name='default'><model name='ground_plane'><static>1</static><link name='link'><collision name='collision'><geometry><plane><normal>0 0 1</normal><size>100 100</size></plane></geometry></collision></link></model></world></sdf>\n")
expect_barn_rejected(${tmp}/barn 3 "${tmp}/barn/world_3.world: no cylinder in any <model>")
# A path file that is not NumPy's.
file(COPY ${original}/world_0.world.xz DESTINATION ${tmp}/barn)
file(RENAME ${tmp}/barn/world_0.world.xz ${tmp}/barn/world_4.world.xz)
file(WRITE ${tmp}/barn/path_files/path_4.npy "x,y\n26,0\n")
expect_barn_rejected(${tmp}/barn 4 "${tmp}/barn/path_files/path_4.npy: not a NumPy .npy file")
# A path through a point far off the floor, and one that does not end at BARN's goal.
file(WRITE ${tmp}/csv/path_3.csv "x,y\n-2.25,3\n100,8\n-2.25,13\n")
expect_barn_rejected(${tmp}/csv 3 "${tmp}/csv/path_3.csv: path point 1 at (100, 8) m is outside the map")
file(WRITE ${tmp}/csv/path_3.csv "x,y\n-2.25,3\n-2.25,14.5\n")
expect_barn_rejected(${tmp}/csv 3 "${tmp}/csv/path_3.csv: the path ends at (-2.25, 14.5), not at BARN's goal (-2.25, 13)")

# BARN's own files (world_17.world.xz, path_files/path_17.npy) validate.
run(0 ${CARBENCH} validate ${barn} --set world.file=barn:17 --set world.generator.barn_dir=${original})
expect_in("barn.json: ok (barn)")

# The 50-world test list: without a checkout it stops at load, before any case runs.
set(test50 ${SOURCE_DIR}/scenarios/sweeps/barn_test50.json)
run(2 ${CARBENCH} sweep ${test50} --out ${tmp}/sweep --quiet)
expect_in("the case world.file=\"barn:204\" seed=1 on barn is invalid")
expect_in("world_204.csv does not exist")
expect_in("set world.generator.barn_dir")
if(EXISTS ${tmp}/sweep)
  message(FATAL_ERROR "barn_test50 without BARN's worlds 200-299 left output in ${tmp}/sweep")
endif()
# With a checkout (here every world is world 0) it expands to 50 worlds x 3 seeds.
set(checkout ${tmp}/the-barn-challenge/jackal_helper/worlds/BARN)
file(MAKE_DIRECTORY ${checkout}/path_files)
foreach(n RANGE 0 294 6)
  file(CREATE_LINK ${original}/world_0.world.xz ${checkout}/world_${n}.world.xz SYMBOLIC)
  file(CREATE_LINK ${original}/path_files/path_0.npy ${checkout}/path_files/path_${n}.npy SYMBOLIC)
endforeach()
run(0 ${CARBENCH} sweep ${test50} --set world.generator.barn_dir=${tmp}/the-barn-challenge --list)
expect_in("sweep barn_test50: 150 cases")
expect_in("world.file=barn:294")
