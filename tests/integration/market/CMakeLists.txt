coevo_add_gtest(coevo_market_integration_tests SOURCES market_coevolution_test.cpp LABELS integration)
# The main job end to end: `coevo-market --json` on the default instance.
if(COEVO_BUILD_EXAMPLES)
  add_test(NAME coevo_market_cli_default COMMAND coevo-market --json --quiet --no-plots)
  set_tests_properties(coevo_market_cli_default PROPERTIES LABELS "integration"
                       PASS_REGULAR_EXPRESSION "\"converged\": true")
  # Tables tab:procedures_fol / tab:procedures_inf in --quick mode, one instance per column:
  # both tables are produced and the exact method certifies every column.
  add_test(NAME coevo_market_cli_tables_quick
           COMMAND coevo-market --tables --quick --table-instances 1 --methods exact,reduced --json --quiet)
  set_tests_properties(coevo_market_cli_tables_quick PROPERTIES LABELS "integration"
                       PASS_REGULAR_EXPRESSION "tab:procedures_inf"
                       FAIL_REGULAR_EXPRESSION "\"designs_found\": 0,[^}]*\"method\": \"exact\"")
  add_test(NAME coevo_market_cli_bad_instance COMMAND coevo-market --instance /nonexistent/dir --quiet)
  set_tests_properties(coevo_market_cli_bad_instance PROPERTIES LABELS "integration" WILL_FAIL TRUE)
endif()
