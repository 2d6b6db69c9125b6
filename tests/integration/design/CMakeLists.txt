# coevo-design on the worked examples (examples/problems/, docs/examples.md), and the README's
# "Your own problem" snippet (examples/snippets/own_problem.cpp) compiled, run, and compared with
# the README block.
if(COEVO_BUILD_EXAMPLES)
  file(GLOB _problems CONFIGURE_DEPENDS "${PROJECT_SOURCE_DIR}/examples/problems/*.json")
  foreach(f IN LISTS _problems)
    get_filename_component(stem "${f}" NAME_WE)
    add_test(NAME coevo_design_cli_${stem}
             COMMAND ${CMAKE_COMMAND} -DTOOL=$<TARGET_FILE:coevo-design> "-DFILE=${f}"
                     -P "${CMAKE_CURRENT_SOURCE_DIR}/check_design.cmake")
    set_tests_properties(coevo_design_cli_${stem} PROPERTIES LABELS integration)
  endforeach()
  set(_chk "${PROJECT_SOURCE_DIR}/tests/unit/reliability/check_exit.cmake")
  add_test(NAME coevo_design_cli_not_schur
           COMMAND ${CMAKE_COMMAND} "-DCMD=$<TARGET_FILE:coevo-design>|${CMAKE_CURRENT_SOURCE_DIR}/unstable.json|--json|--quiet"
                   -DEXPECT=1 -DJSON_STATUS=bad_input "-DREGEX=Schur|spectral radius" -P "${_chk}")
  add_test(NAME coevo_design_cli_reduced_not_applicable
           COMMAND ${CMAKE_COMMAND}
                   "-DCMD=$<TARGET_FILE:coevo-design>|${PROJECT_SOURCE_DIR}/examples/problems/energy_flexibility.json|--json|--quiet|--no-simulate|--methods|reduced"
                   -DEXPECT=0 -DJSON_STATUS=ok "-DREGEX=not applicable: the reduced design" -P "${_chk}")
  add_test(NAME coevo_design_cli_unknown_method
           COMMAND ${CMAKE_COMMAND}
                   "-DCMD=$<TARGET_FILE:coevo-design>|${PROJECT_SOURCE_DIR}/examples/problems/thermal_network.json|--json|--methods|exact,foo"
                   -DEXPECT=1 -DJSON_STATUS=bad_input "-DREGEX=unknown design method 'foo'" -P "${_chk}")
  # --omega: the certified rho is the smallest rho eq:LMI_test certifies at that omega
  add_test(NAME coevo_design_cli_given_omega
           COMMAND ${CMAKE_COMMAND}
                   "-DCMD=$<TARGET_FILE:coevo-design>|${PROJECT_SOURCE_DIR}/examples/problems/thermal_network.json|--json|--quiet|--methods|none|--omega|0.3"
                   -DEXPECT=0 -DJSON_STATUS=ok "-DREGEX=\"certified_by\": \"smallest_rho at omega\".*\"rate_within_certificate\": true"
                   -P "${_chk}")
  # the market as a general problem: coevo-market --save-problem, then coevo-design, same exact omega
  add_test(NAME coevo_design_cli_market_as_problem
           COMMAND ${CMAKE_COMMAND} -DMARKET=$<TARGET_FILE:coevo-market> -DDESIGN=$<TARGET_FILE:coevo-design>
                   "-DDIR=${CMAKE_CURRENT_BINARY_DIR}/market_as_problem" -DRHO=0.74
                   -P "${CMAKE_CURRENT_SOURCE_DIR}/check_market_as_problem.cmake")
  set_tests_properties(coevo_design_cli_market_as_problem PROPERTIES LABELS integration)
  set_tests_properties(coevo_design_cli_not_schur coevo_design_cli_reduced_not_applicable coevo_design_cli_unknown_method
                       coevo_design_cli_given_omega PROPERTIES LABELS integration)
endif()

add_executable(coevo_snippet_own_problem "${PROJECT_SOURCE_DIR}/examples/snippets/own_problem.cpp")
target_link_libraries(coevo_snippet_own_problem PRIVATE coevo::coevo)
coevo_set_warnings(coevo_snippet_own_problem)
# check_exit.cmake: the exit code (0: certified and converged) is checked as well as the output.
add_test(NAME coevo_snippet_own_problem
         COMMAND ${CMAKE_COMMAND} "-DCMD=$<TARGET_FILE:coevo_snippet_own_problem>" -DEXPECT=0
                 "-DREGEX=certified omega = [0-9.e-]+ at rho = [0-9.]+, observed rate [0-9.e-]+ <= rho"
                 -P "${PROJECT_SOURCE_DIR}/tests/unit/reliability/check_exit.cmake")
set_tests_properties(coevo_snippet_own_problem PROPERTIES LABELS integration)
add_test(NAME coevo_snippet_own_problem_in_readme
         COMMAND ${CMAKE_COMMAND} "-DREADME=${PROJECT_SOURCE_DIR}/README.md"
                 "-DSNIPPET=${PROJECT_SOURCE_DIR}/examples/snippets/own_problem.cpp"
                 -P "${CMAKE_CURRENT_SOURCE_DIR}/check_snippet_in_readme.cmake")
set_tests_properties(coevo_snippet_own_problem_in_readme PROPERTIES LABELS integration)
