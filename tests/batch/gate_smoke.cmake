# Dogfooding `carbench gate`, the fast tier: run the smoke suite (every controller and estimator,
# SLAM, AMCL, two BARN worlds, two corridors) fresh and gate it against the baseline committed in
# results/baselines/smoke, so a change that makes any of them worse fails `make test`.
# Invoked by ctest (tests/batch/CMakeLists.txt) with -DCARBENCH, -DSOURCE_DIR, -DBINARY_DIR.
#
# When a change is meant to move the numbers, re-record the baseline and commit it with the change:
#   build/src/app/carbench baseline update scenarios/suites/smoke.json --out results/baselines/smoke --force
foreach(var CARBENCH SOURCE_DIR BINARY_DIR)
  if(NOT DEFINED ${var})
    message(FATAL_ERROR "gate_smoke.cmake needs -D${var}=...")
  endif()
endforeach()

set(ENV{CARBENCH_DATA_DIR} ${SOURCE_DIR})
set(current ${BINARY_DIR}/gate_smoke)
set(report ${BINARY_DIR}/gate_smoke_report)
set(baseline ${SOURCE_DIR}/results/baselines/smoke)
file(REMOVE_RECURSE ${current} ${report})

if(NOT EXISTS ${baseline}/suite.json)
  message(FATAL_ERROR "no baseline in ${baseline}; record it with:\n"
                      "  carbench baseline update scenarios/suites/smoke.json --out results/baselines/smoke")
endif()

execute_process(COMMAND ${CARBENCH} run ${SOURCE_DIR}/scenarios/suites/smoke.json --out ${current} --quiet
                RESULT_VARIABLE code OUTPUT_VARIABLE out ERROR_VARIABLE err)
# 1 (a criterion failed) still wrote every result; the gate reports it as criteria_failed.
if(NOT code EQUAL 0 AND NOT code EQUAL 1)
  message(FATAL_ERROR "carbench run of the smoke suite failed (exit ${code}):\n${out}\n${err}")
endif()

# The smoke runs are deterministic (a run is a pure function of scenario, seed and version), so
# the tracking metrics get tighter absolute floors than the defaults, which are sized for
# comparisons across machines and noisier suites: with the default 2 mm floor the 1.3 mm
# lateral RMS of the short standard track could grow 2.5x unnoticed.
set(gate_file ${BINARY_DIR}/gate_smoke_tolerances.json)
file(WRITE ${gate_file} [=[
{
  "description": "carbench's own CI gate of the smoke suite (tests/batch/gate_smoke.cmake)",
  "metrics": {
    "lateral_rms_m": {"abs": 0.0005, "rel": 0.10},
    "lateral_max_m": {"abs": 0.001, "rel": 0.15},
    "lateral_rms_est_m": {"abs": 0.0005, "rel": 0.10},
    "yaw_rms_rad": {"abs": 0.002, "rel": 0.10},
    "est_position_rms_m": {"abs": 0.0005, "rel": 0.10},
    "cmd_jitter_std_rad_s": {"abs": 0.005, "rel": 0.10}
  }
}
]=])

# --strict-config: a smoke scenario edited without re-recording the baseline fails here, so the
# baseline can never go stale silently (and an edit that makes a case easier cannot pass).
execute_process(COMMAND ${CARBENCH} gate ${current} --baseline ${baseline} --gate ${gate_file} --strict-config --junit ${report}/junit.xml
                        --markdown ${report}/gate.md --out ${report} --brief
                RESULT_VARIABLE code OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT code EQUAL 0)
  message(FATAL_ERROR "carbench gate: the smoke suite regressed against ${baseline} (exit ${code}):\n${out}\n${err}\n"
                      "Reports: ${report}/gate.md, ${report}/junit.xml, ${report}/gate.json\n"
                      "If the change is intended, re-record the baseline and commit it:\n"
                      "  carbench baseline update scenarios/suites/smoke.json --out results/baselines/smoke --force")
endif()
foreach(f junit.xml gate.md gate.json)
  if(NOT EXISTS ${report}/${f})
    message(FATAL_ERROR "carbench gate wrote no ${report}/${f}")
  endif()
endforeach()
message(STATUS "${out}${err}")
