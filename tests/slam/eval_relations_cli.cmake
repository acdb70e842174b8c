# carbench eval-relations, second form, end to end on tiny files written here: a raw CARMEN log
# (40 scans, x = 0.5 t), its "corrected" log (every 4th scan, gzip, logger stamps 2 ms off, plus
# one scan found nowhere), trajectories equal to the reference and with a 0.1 m jump, and a
# loops.tsv with a correct, a wrong and an unmatched closure. Then the first form on the relations
# it wrote, and bad input: exit 2, the file named, nothing written.
include(${CMAKE_CURRENT_LIST_DIR}/../support/cli_test.cmake)

set(tmp ${BINARY_DIR}/eval_relations_cli)
file(REMOVE_RECURSE ${tmp})
file(MAKE_DIRECTORY ${tmp})

set(raw "")
set(ref "")
set(tum "# t x y z qx qy qz qw\n")
set(jump "${tum}")
foreach(i RANGE 0 39)
  math(EXPR x_mm "${i} * 50")
  math(EXPR xj_mm "${x_mm} + 100")
  math(EXPR t_ms "${i} * 100")
  math(EXPR tl_ms "${t_ms} + 2")
  set(ranges " ${i}.5 2.0 3.0")
  string(APPEND raw "FLASER 3${ranges} 9 9 0 9 9 0 ${t_ms}e-3 host ${t_ms}e-3\n")
  math(EXPR every4 "${i} % 4")
  if(every4 EQUAL 0)
    string(APPEND ref "FLASER 3${ranges} ${x_mm}e-3 0 0 ${x_mm}e-3 0 0 ${tl_ms}e-3 pippo ${tl_ms}e-3\n")
  endif()
  string(APPEND tum "${t_ms}e-3 ${x_mm}e-3 0 0 0 0 0 1\n")
  if(i LESS 20)
    string(APPEND jump "${t_ms}e-3 ${x_mm}e-3 0 0 0 0 0 1\n")
  else()
    string(APPEND jump "${t_ms}e-3 ${xj_mm}e-3 0 0 0 0 0 1\n")
  endif()
endforeach()
string(APPEND ref "FLASER 3 7 7 7 0 0 0 0 0 0 99 pippo 99\n")
file(WRITE ${tmp}/raw.clf "${raw}")
file(WRITE ${tmp}/ref.clf "${ref}")
execute_process(COMMAND gzip -f ${tmp}/ref.clf RESULT_VARIABLE gz)
if(NOT gz EQUAL 0)
  message(FATAL_ERROR "gzip failed")
endif()
file(WRITE ${tmp}/traj.tum "${tum}")
file(WRITE ${tmp}/jump.tum "${jump}")
# 0.4 -> 3.2 s: both reference scans, measured right. 0.4 -> 3.0 s: 3.0 chained from the nearest
# reference scan, measured 0.5 m too long. 0.4 -> 9.0 s: no reference scan within 2 s.
file(WRITE ${tmp}/loops.tsv "# t_from\tt_to\tx\ty\tyaw\trmse_m\tscan_context\n0.4\t3.2\t1.4\t0\t0\t0.02\t1\n0.4\t3.0\t1.8\t0\t0\t0.02\t0\n0.4\t9.0\t4.3\t0\t0\t0.02\t0\n")

set(reference --reference ${tmp}/ref.clf.gz --log ${tmp}/raw.clf)
run(0 ${CARBENCH} eval-relations ${tmp}/traj.tum ${reference} --loops ${tmp}/loops.tsv --json ${tmp}/out.json
    --write-relations ${tmp}/rel.txt)
expect_in("reference: 10 of 11 scans")
expect_in("by logger stamp (logger stamp within 5 ms: 10, identical ranges: 10), 1 unmatched")
expect_in("local relations (consecutive reference scans): 9 used, 0 skipped: translation 0.0000 +- 0.0000 m, rotation 0.000 +- 0.000 deg")
expect_in("global relations (45 seeded pairs): 45 used, 0 skipped: translation 0.0000 +- 0.0000 m")
expect_in("loop closures: 1 correct / 2 evaluated (50.0 %), 1 skipped")
file(READ ${tmp}/out.json json)
string(JSON method GET "${json}" match method)
string(JSON local_used GET "${json}" local used)
string(JSON loops_wrong GET "${json}" loops wrong)
string(JSON rot_key GET "${json}" global rot_mean_rad)
if(NOT method STREQUAL "logger_stamp" OR NOT local_used EQUAL 9 OR NOT loops_wrong EQUAL 1)
  message(FATAL_ERROR "unexpected --json: ${json}")
endif()

# The 0.1 m jump between 1.9 and 2.0 s shows in the one local relation spanning it (1.6 -> 2.0 s).
run(0 ${CARBENCH} eval-relations ${tmp}/jump.tum ${reference})
expect_in("local relations (consecutive reference scans): 9 used, 0 skipped: translation 0.0111 +- 0.0314 m")

# The first form reads the relations the second wrote: 9 local + 45 global.
run(0 ${CARBENCH} eval-relations ${tmp}/traj.tum ${tmp}/rel.txt)
expect_in("relations: 54 used, 0 skipped")

# Bad input: exit 2 naming the file (and line), no output file left behind.
file(WRITE ${tmp}/bad_loops.tsv "# header\n0.4\t3.2\t1.4\t0\n")
run(2 ${CARBENCH} eval-relations ${tmp}/traj.tum ${reference} --loops ${tmp}/bad_loops.tsv --json ${tmp}/bad.json)
expect_in("bad_loops.tsv:2: expected 7 numbers")
if(EXISTS ${tmp}/bad.json)
  message(FATAL_ERROR "--json written despite bad input")
endif()
run(2 ${CARBENCH} eval-relations ${tmp}/traj.tum --reference ${tmp}/ref.clf.gz --log ${tmp}/missing.clf.xz)
expect_in("missing.clf.xz: cannot open the log")
run(2 ${CARBENCH} eval-relations ${tmp}/traj.tum ${tmp}/rel.txt --reference ${tmp}/ref.clf.gz --log ${tmp}/raw.clf)
expect_in("either a RELATIONS file or --reference")
run(2 ${CARBENCH} eval-relations ${tmp}/traj.tum --reference ${tmp}/ref.clf.gz)
expect_in("--reference and --log go together")
file(WRITE ${tmp}/other.tum "# t x y z qx qy qz qw\n500 0 0 0 0 0 0 1\n501 1 0 0 0 0 0 1\n")
run(2 ${CARBENCH} eval-relations ${tmp}/other.tum ${reference})
expect_in("other.tum: no relation built from")

run(0 ${CARBENCH} eval-relations --help)
expect_in("--reference")
expect_in("Exit codes: 0 evaluated, 2 bad input")
expect_in("(deg)")
