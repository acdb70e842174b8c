# Helpers of the command-line smoke tests (cmake -P scripts): run(EXPECTED_EXIT cmd...) keeps
# stdout + stderr in OUT; expect_in(TEXT) fails unless OUT contains TEXT.
function(run expect_code)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE code OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT code EQUAL ${expect_code})
    message(FATAL_ERROR "expected exit ${expect_code}, got ${code}: ${ARGN}\n${out}\n${err}")
  endif()
  set(OUT "${out}${err}" PARENT_SCOPE)
endfunction()

function(expect_in text)
  string(FIND "${OUT}" "${text}" pos)
  if(pos EQUAL -1)
    message(FATAL_ERROR "expected '${text}' in output:\n${OUT}")
  endif()
endfunction()
