# cmake -DBUILD_DIR=<build tree> -DTARGET=<target> -DEXPECT=<regex> [-DEXPECT_ALSO=<regex>]
#       -P expect_compile_failure.cmake
# Builds TARGET (excluded from `all`) and passes only if the build FAILS and the compiler output
# matches EXPECT (the concept that must be named) and EXPECT_ALSO (the missing member), so the
# test cannot pass for another reason (a typo, a missing header).
execute_process(COMMAND "${CMAKE_COMMAND}" --build "${BUILD_DIR}" --target "${TARGET}"
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
set(all "${out}\n${err}")
if(rc EQUAL 0)
  message(FATAL_ERROR "${TARGET} compiled, but it must not:\n${all}")
endif()
foreach(want IN ITEMS "${EXPECT}" "${EXPECT_ALSO}")
  if(NOT want STREQUAL "" AND NOT all MATCHES "${want}")
    message(FATAL_ERROR "${TARGET} failed to compile, but not for the expected reason (no match for '${want}'):\n${all}")
  endif()
endforeach()
string(REGEX MATCHALL "error:" errors "${all}")
list(LENGTH errors n)
message(STATUS "${TARGET} failed to compile as expected (${n} error line(s), output matches '${EXPECT}')")
