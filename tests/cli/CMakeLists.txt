# The gain designs of issue 20 through the CLIs (docs/gains.md section 7): coevo-design on the
# worked examples and coevo-market on a market, --methods per_agent,matrix --json, the JSON checked
# by check_gain_json.cmake (fields present, certified, verification passed where run, distance to
# the nominal gain matrix <= per-agent closest <= scalar), and the region CSV / gnuplot files of
# --out for N = 2, 3.
if(COEVO_BUILD_EXAMPLES)
  set(_chk "${CMAKE_CURRENT_SOURCE_DIR}/check_gain_json.cmake")
  file(GLOB _problems CONFIGURE_DEPENDS "${PROJECT_SOURCE_DIR}/examples/problems/*.json")
  foreach(f IN LISTS _problems)
    get_filename_component(stem "${f}" NAME_WE)
    set(_dir "${CMAKE_CURRENT_BINARY_DIR}/gain_${stem}")
    add_test(NAME coevo_design_cli_gain_${stem}
             COMMAND ${CMAKE_COMMAND}
                     "-DCMD=$<TARGET_FILE:coevo-design>|${f}|--methods|per_agent,matrix|--json|--quiet|--no-plots|--out|${_dir}"
                     "-DDIR=${_dir}" -DSIMULATED=ON -P "${_chk}")
    set_tests_properties(coevo_design_cli_gain_${stem} PROPERTIES LABELS integration TIMEOUT 300)
  endforeach()
  # a non-Schur A (sr = 1.2): the gain methods pre-stabilize it with H (docs/gains.md section 4);
  # --no-simulate: the tool's own run of the open loop would diverge
  add_test(NAME coevo_design_cli_gain_not_schur
           COMMAND ${CMAKE_COMMAND}
                   "-DCMD=$<TARGET_FILE:coevo-design>|${PROJECT_SOURCE_DIR}/tests/integration/design/unstable.json|--methods|per_agent,matrix|--json|--quiet|--no-simulate"
                   -DSIMULATED=OFF -DPRESTABILIZED=ON -P "${_chk}")
  set_tests_properties(coevo_design_cli_gain_not_schur PROPERTIES LABELS integration TIMEOUT 300)
  # the market (coevo-market's gain methods run no simulation: docs/gains.md section 7)
  set(_dir "${CMAKE_CURRENT_BINARY_DIR}/gain_market")
  add_test(NAME coevo_market_cli_gain
           COMMAND ${CMAKE_COMMAND}
                   "-DCMD=$<TARGET_FILE:coevo-market>|--methods|per_agent,matrix|--json|--quiet|--no-simulate|--firms|3|--influencers|2|--followers|40|--edges|160"
                   -DSIMULATED=OFF -P "${_chk}")
  set_tests_properties(coevo_market_cli_gain PROPERTIES LABELS integration TIMEOUT 300)
endif()
