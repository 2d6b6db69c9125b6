# Issue 8 (reliability) parts 1, 5, 6: entry checks of every module, honest solver statuses,
# robustness. docs/reliability.md maps every check to the test that exercises it.
coevo_add_gtest(coevo_reliability_tests
  SOURCES validation_test.cpp sdp_reliability_test.cpp gne_reliability_test.cpp
  LABELS unit)
# The n_F = 10^6 network run: by hand / Release pass only (label slow).
coevo_add_gtest(coevo_reliability_slow_tests SOURCES large_network_test.cpp LABELS slow)

# CLI entry checks: bad flags, bad files and bad values give a message and a distinct exit code.
if(COEVO_BUILD_EXAMPLES)
  set(_chk "${CMAKE_CURRENT_SOURCE_DIR}/check_exit.cmake")
  set(_bad_file "${CMAKE_CURRENT_SOURCE_DIR}/CMakeLists.txt")
  function(coevo_cli_exit_test name expect regex)
    string(REPLACE ";" "|" _cmd "${ARGN}")
    add_test(NAME ${name} COMMAND ${CMAKE_COMMAND} "-DCMD=${_cmd}" -DEXPECT=${expect} "-DREGEX=${regex}" -P "${_chk}")
    set_tests_properties(${name} PROPERTIES LABELS unit)
  endfunction()
  coevo_cli_exit_test(cli_sdp_unknown_flag 10 "coevo-sdp: .*--bogus" $<TARGET_FILE:coevo-sdp> --bogus x)
  coevo_cli_exit_test(cli_sdp_bad_number 10 "coevo-sdp: " $<TARGET_FILE:coevo-sdp> --tol abc x)
  coevo_cli_exit_test(cli_sdp_bad_tol_value 10 "eps_feas" $<TARGET_FILE:coevo-sdp> --tol -1 x)
  coevo_cli_exit_test(cli_sdp_missing_file 10 "coevo-sdp: " $<TARGET_FILE:coevo-sdp> /nonexistent/p.dat-s)
  coevo_cli_exit_test(cli_sdp_bad_file 10 "bad_input" $<TARGET_FILE:coevo-sdp> --json ${_bad_file})
  coevo_cli_exit_test(cli_gne_unknown_flag 10 "coevo-gne: .*--bogus" $<TARGET_FILE:coevo-gne> --bogus x)
  coevo_cli_exit_test(cli_gne_unknown_solver 10 "--solver: expected" $<TARGET_FILE:coevo-gne> --solver newton x)
  coevo_cli_exit_test(cli_gne_missing_file 10 "bad_input" $<TARGET_FILE:coevo-gne> --json /nonexistent/g.json)
  coevo_cli_exit_test(cli_gne_bad_file 10 "bad_input" $<TARGET_FILE:coevo-gne> --json ${_bad_file})
  coevo_cli_exit_test(cli_market_unknown_flag 1 "coevo-market: .*--bogus" $<TARGET_FILE:coevo-market> --bogus)
  coevo_cli_exit_test(cli_market_bad_number 1 "coevo-market: " $<TARGET_FILE:coevo-market> --followers ten)
  coevo_cli_exit_test(cli_market_bad_alpha 1 "alpha must lie in" $<TARGET_FILE:coevo-market> --quiet --alpha 2 --no-simulate --methods none)
  coevo_cli_exit_test(cli_market_missing_instance 1 "coevo-market: " $<TARGET_FILE:coevo-market> --quiet --instance /nonexistent/dir)
  coevo_cli_exit_test(cli_market_bad_tau_rule 1 "tau_rule" $<TARGET_FILE:coevo-market> --quiet --tau-rule diagonal --methods none --no-simulate)
endif()
if(COEVO_BUILD_EXAMPLES)
  coevo_cli_exit_test(cli_market_omega_out_of_range 1 "--omega: expected a value in \\[0, 1\\], found 1.5" $<TARGET_FILE:coevo-market> --quiet --omega 1.5)
  coevo_cli_exit_test(cli_market_rho_out_of_range 1 "--rho: expected a value in \\(0, 1\\]" $<TARGET_FILE:coevo-market> --quiet --rho 1.2)
endif()
