coevo_add_gtest(coevo_market_integration_tests SOURCES market_coevolution_test.cpp LABELS integration)
# The main job end to end: `coevo-market --json` on the default instance. Every entry checks the
# exit code and that stdout is one JSON object (check_exit.cmake).
if(COEVO_BUILD_EXAMPLES)
  set(_chk "${PROJECT_SOURCE_DIR}/tests/unit/reliability/check_exit.cmake")
  function(coevo_market_cli_test name expect)
    cmake_parse_arguments(PARSE_ARGV 2 A "" "REGEX;STATUS;TABLES" "ARGS")
    string(REPLACE ";" "|" _cmd "$<TARGET_FILE:coevo-market>;${A_ARGS}")
    set(_opts "")
    if(A_STATUS)
      list(APPEND _opts "-DJSON_STATUS=${A_STATUS}")
    endif()
    if(A_TABLES)
      list(APPEND _opts "-DTABLES_VERIFIED=ON")
    endif()
    add_test(NAME ${name} COMMAND ${CMAKE_COMMAND} "-DCMD=${_cmd}" -DEXPECT=${expect} "-DREGEX=${A_REGEX}" ${_opts}
                                  -P "${_chk}")
    set_tests_properties(${name} PROPERTIES LABELS "integration")
  endfunction()
  coevo_market_cli_test(coevo_market_cli_default 0 STATUS ok REGEX "\"converged\": true"
                        ARGS --json --quiet --no-plots)
  # Tables tab:procedures_fol / tab:procedures_inf in --quick mode, one instance per column:
  # both tables are produced, every reported design is verified, and the exact method certifies
  # every column.
  coevo_market_cli_test(coevo_market_cli_tables_quick 0 STATUS ok TABLES ON REGEX "tab:procedures_inf"
                        ARGS --tables --quick --table-instances 1 --methods exact,reduced --json --quiet)
  coevo_market_cli_test(coevo_market_cli_bad_instance 1 STATUS bad_input ARGS --instance /nonexistent/dir --quiet --json)
endif()
