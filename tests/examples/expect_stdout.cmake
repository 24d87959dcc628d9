# Runs CMD (a ;-list) and checks that it exits 0 and that its stdout matches the regex PATTERN
# (PASS_REGULAR_EXPRESSION alone would pass a run that printed the text and then crashed).
execute_process(COMMAND ${CMD} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "exit code ${rc}, expected 0: ${err}")
endif()
if(NOT out MATCHES "${PATTERN}")
  message(FATAL_ERROR "stdout does not match '${PATTERN}': ${out}")
endif()
message(STATUS "exit 0, stdout matches '${PATTERN}'")
