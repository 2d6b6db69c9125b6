# Runs CMD (arguments separated by '|') and fails unless its exit code is EXPECT and, when given, its stdout+stderr
# matches REGEX. Used for the CLI entry checks of docs/reliability.md (bad flags, bad files).
#   cmake -DCMD="tool|arg1|arg2" -DEXPECT=10 [-DREGEX=...] -P check_exit.cmake
string(REPLACE "|" ";" CMD "${CMD}")
execute_process(COMMAND ${CMD} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT "${rc}" STREQUAL "${EXPECT}")
  message(FATAL_ERROR "exit code ${rc}, expected ${EXPECT}\nstdout: ${out}\nstderr: ${err}")
endif()
if(DEFINED REGEX AND NOT "${out}${err}" MATCHES "${REGEX}")
  message(FATAL_ERROR "output does not match '${REGEX}'\nstdout: ${out}\nstderr: ${err}")
endif()
message(STATUS "exit code ${rc} as expected; ${out}${err}")
