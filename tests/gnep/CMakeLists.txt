coevo_add_gtest(coevo_gnep_tests SOURCES gnep_test.cpp LABELS gnep)
# The CLI on the shared files (only registered when ../shared is present)
if(COEVO_BUILD_EXAMPLES AND EXISTS "${_coevo_shared}/gnep/harker1991.json")
  add_test(NAME coevo_gne_cli_harker COMMAND coevo-gne "${_coevo_shared}/gnep/harker1991.json" --json --tol 1e-10)
  set_tests_properties(coevo_gne_cli_harker PROPERTIES LABELS gnep
    PASS_REGULAR_EXPRESSION "\"status\":\"converged\".*\"solver\":\"solodov-tseng\"|\"solver\":\"solodov-tseng\".*\"status\":\"converged\"")
  add_test(NAME coevo_gne_cli_pfb_saddle COMMAND coevo-gne "${_coevo_shared}/gnep/vi_bilinear_saddle.json" --json --solver pfb --max-iter 2000)
  set_tests_properties(coevo_gne_cli_pfb_saddle PROPERTIES LABELS gnep
    PASS_REGULAR_EXPRESSION "\"status\":\"max_iterations\"" WILL_FAIL FALSE)
  add_test(NAME coevo_gne_cli_bad_file COMMAND coevo-gne "${CMAKE_CURRENT_SOURCE_DIR}/CMakeLists.txt" --json)
  set_tests_properties(coevo_gne_cli_bad_file PROPERTIES LABELS gnep PASS_REGULAR_EXPRESSION "\"status\":\"bad_input\"")
endif()
