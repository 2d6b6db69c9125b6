coevo_add_gtest(coevo_gnep_tests SOURCES gnep_test.cpp LABELS gnep)
# The CLI on the shared files (only registered when ../shared is present). Every entry checks the
# exit code (check_exit.cmake), so a crash or sanitizer report after the expected JSON fails it.
if(COEVO_BUILD_EXAMPLES)
  set(_chk "${PROJECT_SOURCE_DIR}/tests/unit/reliability/check_exit.cmake")
  function(coevo_gne_cli_test name expect status regex)
    string(REPLACE ";" "|" _cmd "$<TARGET_FILE:coevo-gne>;${ARGN}")
    add_test(NAME ${name} COMMAND ${CMAKE_COMMAND} "-DCMD=${_cmd}" -DEXPECT=${expect} -DJSON_STATUS=${status}
                                  "-DREGEX=${regex}" -P "${_chk}")
    set_tests_properties(${name} PROPERTIES LABELS gnep)
  endfunction()
  if(EXISTS "${_coevo_shared}/gnep/harker1991.json")
    coevo_gne_cli_test(coevo_gne_cli_harker 0 converged "\"solver\":\"solodov-tseng\""
                       "${_coevo_shared}/gnep/harker1991.json" --json --tol 1e-10)
    coevo_gne_cli_test(coevo_gne_cli_pfb_saddle 1 max_iterations "\"solver\":\"pfb\""
                       "${_coevo_shared}/gnep/vi_bilinear_saddle.json" --json --solver pfb --max-iter 2000)
  endif()
  coevo_gne_cli_test(coevo_gne_cli_bad_file 10 bad_input "" "${CMAKE_CURRENT_SOURCE_DIR}/CMakeLists.txt" --json)
  # issue 17 item 9: pfb on a constant F needs an explicit step (--step); the solution of F = 1 on
  # [0, 1] is x = 0 (analytic: F > 0 everywhere pushes x to its lower bound)
  coevo_gne_cli_test(coevo_gne_cli_pfb_constant_F_step 0 converged "\"x\":\\[0(\\.0)?\\]"
                     "${CMAKE_CURRENT_SOURCE_DIR}/constant_F.json" --json --solver pfb --step 0.5 --dual-step 1)
  coevo_gne_cli_test(coevo_gne_cli_step_must_be_positive 10 bad_input "--step: expected a finite number > 0"
                     "${CMAKE_CURRENT_SOURCE_DIR}/constant_F.json" --json --step 0)
endif()
