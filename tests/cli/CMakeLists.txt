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

# Issue 17 (edge sweep): the value rules of every tool's options (examples/cli_common.hpp), and
# each class of bad input found by the sweep through the tools themselves (check_exit.cmake: the
# exit code, one JSON object on stdout, its status, the message).
coevo_add_gtest(coevo_cli_option_tests SOURCES option_rules_test.cpp LABELS unit)
target_include_directories(coevo_cli_option_tests PRIVATE "${PROJECT_SOURCE_DIR}/examples")
target_link_libraries(coevo_cli_option_tests PRIVATE nlohmann_json::nlohmann_json)
if(COEVO_BUILD_EXAMPLES)
  set(_exit_chk "${PROJECT_SOURCE_DIR}/tests/unit/reliability/check_exit.cmake")
  set(_edge "${CMAKE_CURRENT_SOURCE_DIR}/edge")
  function(coevo_edge_test name expect status regex)
    string(REPLACE ";" "|" _cmd "${ARGN}")
    add_test(NAME ${name} COMMAND ${CMAKE_COMMAND} "-DCMD=${_cmd}" -DEXPECT=${expect} -DJSON_STATUS=${status}
                                  "-DREGEX=${regex}" -P "${_exit_chk}")
    set_tests_properties(${name} PROPERTIES LABELS unit TIMEOUT 120)
  endfunction()
  set(_sdp $<TARGET_FILE:coevo-sdp>)
  set(_gne $<TARGET_FILE:coevo-gne>)
  set(_market $<TARGET_FILE:coevo-market>)
  set(_design $<TARGET_FILE:coevo-design>)
  set(_tiny "${PROJECT_SOURCE_DIR}/tests/fuzz/corpus/sdpa/tiny.dat-s")
  # extreme data (docs/sdp.md "Extreme data"): above 1e150 refused naming the line; m = 0 exact
  coevo_edge_test(cli_sdp_extreme_value_refused 10 bad_input ":6: entry value -1e\\+300 of F_0: \\|value\\| above 1e\\+150.*rescale"
                  ${_sdp} --json "${_edge}/extreme_1e300.dat-s")
  coevo_edge_test(cli_sdp_extreme_cost_refused 10 bad_input ":4: c_1 = 2e200" ${_sdp} --json "${_edge}/extreme_cost.dat-s")
  coevo_edge_test(cli_sdp_m0_feasible_exact 0 optimal "m = 0 and -F_0 is positive semidefinite"
                  ${_sdp} --json "${_edge}/m0_feasible_1e300.dat-s")
  coevo_edge_test(cli_sdp_m0_infeasible_exact 2 primal_infeasible "m = 0: -F_0 is not positive semidefinite"
                  ${_sdp} --json "${PROJECT_SOURCE_DIR}/tests/fuzz/corpus/sdpa/lp_only_m0.dat-s")
  coevo_edge_test(cli_sdp_m0_dense_infeasible_exact 2 primal_infeasible "block 2: lambda_min"
                  ${_sdp} --json "${_edge}/m0_dense_infeasible.dat-s")
  # sizes before allocating: one dense block of 60000 (about 430 GiB estimated) under --max-memory
  coevo_edge_test(cli_sdp_memory_limit 10 bad_input "largest 60000\\): needs about .* above the memory limit of 1 GiB"
                  ${_sdp} --json --max-memory 1G "${_edge}/dense_block_60000.dat-s")
  coevo_edge_test(cli_sdp_memory_env 10 bad_input "above the memory limit" ${CMAKE_COMMAND} -E env COEVO_MAX_MEMORY=100
                  ${_sdp} --json "${_edge}/optimal.dat-s")
  coevo_edge_test(cli_sdp_memory_allows_small 0 optimal "" ${_sdp} --json --max-memory 1M "${_edge}/optimal.dat-s")
  # file classes: CR-only and CRLF line ends and a UTF-8 BOM are read; a sixth field, a hexadecimal
  # float and a NUL byte in a token are refused naming the line
  coevo_edge_test(cli_sdp_cr_line_ends 0 optimal "" ${_sdp} --json "${_edge}/cr_line_ends.dat-s")
  coevo_edge_test(cli_sdp_crlf_bom 0 optimal "" ${_sdp} --json "${_edge}/crlf_bom.dat-s")
  coevo_edge_test(cli_sdp_sixth_field 10 bad_input ":5: expected an entry 'matno blkno i j value', found 6 field"
                  ${_sdp} --json "${_edge}/sixth_field.dat-s")
  coevo_edge_test(cli_sdp_hex_value 10 bad_input ":5: expected an entry value \\(a decimal number\\), found '0x1p3'"
                  ${_sdp} --json "${_edge}/hex_value.dat-s")
  coevo_edge_test(cli_sdp_nul_byte 10 bad_input ":5: expected an entry value \\(a decimal number\\), found '1..x00'"
                  ${_sdp} --json "${_edge}/nul_byte.dat-s")
  # numeric flags: one rule (finite decimal number; integer where integer) in every tool
  coevo_edge_test(cli_sdp_tol_inf 10 bad_input "--tol: expected a decimal number" ${_sdp} --json --tol inf "${_tiny}")
  coevo_edge_test(cli_sdp_tol_huge 10 bad_input "--tol: expected a finite number" ${_sdp} --json --tol 1e400 "${_tiny}")
  coevo_edge_test(cli_sdp_tol_one 10 bad_input "--tol: expected a relative tolerance in \\(0, 1\\), found 1" ${_sdp} --json --tol 1 "${_tiny}")
  coevo_edge_test(cli_sdp_hex_max_iter 10 bad_input "--max-iter: expected an integer" ${_sdp} --json --max-iter 0x10 "${_tiny}")
  coevo_edge_test(cli_gne_tol_inf 10 bad_input "--tol: expected a decimal number" ${_gne} --json --tol inf x.json)
  coevo_edge_test(cli_market_tol_nan 1 bad_input "--tol: expected a decimal number" ${_market} --json --quiet --tol nan)
  coevo_edge_test(cli_design_rho_inf 1 bad_input "--rho: expected a decimal number" ${_design} --json --rho inf x.json)
  # a value checked in every mode, not only where it is used
  coevo_edge_test(cli_market_tol_negative_no_simulate 1 bad_input "--tol: expected a finite number > 0, found -1"
                  ${_market} --json --quiet --no-simulate --methods none --tol -1)
  # contradicting flags: named, nothing silently ignored
  coevo_edge_test(cli_market_instance_and_graph 1 bad_input "--instance and --graph contradict each other"
                  ${_market} --json --quiet --instance "${PROJECT_SOURCE_DIR}/tests/fuzz/corpus/instance/minimal_inline.json"
                  --graph "${PROJECT_SOURCE_DIR}/tests/fuzz/corpus/edge_list/weighted.txt")
  coevo_edge_test(cli_market_instance_and_firms 1 bad_input "--instance and --firms contradict each other"
                  ${_market} --json --quiet --instance "${PROJECT_SOURCE_DIR}/tests/fuzz/corpus/instance/minimal_inline.json" --firms 3)
  coevo_edge_test(cli_market_graph_and_followers 1 bad_input "--graph and --followers contradict each other"
                  ${_market} --json --quiet --graph "${PROJECT_SOURCE_DIR}/tests/fuzz/corpus/edge_list/weighted.txt" --followers 30)
  coevo_edge_test(cli_market_tables_and_rho 1 bad_input "--tables and --rho contradict each other" ${_market} --json --quiet --tables --rho 0.9)
  coevo_edge_test(cli_market_quick_without_tables 1 bad_input "--quick acts only with --tables" ${_market} --json --quiet --quick)
  # list flags: no empty or repeated name, unknown names also under --tables
  coevo_edge_test(cli_market_methods_empty_name 1 bad_input "--methods: expected a comma-separated list of names, found an empty name in 'exact,,reduced'"
                  ${_market} --json --quiet --no-simulate --methods exact,,reduced)
  coevo_edge_test(cli_market_methods_repeated 1 bad_input "'exact' is listed twice" ${_market} --json --quiet --no-simulate --methods exact,exact)
  coevo_edge_test(cli_market_tables_unknown_method 1 bad_input "'bogus' is not a certificate method of --tables"
                  ${_market} --json --quiet --tables --quick --methods exact,bogus)
  coevo_edge_test(cli_design_methods_empty_name 1 bad_input "--methods: expected a comma-separated list"
                  ${_design} --json --quiet --methods , "${PROJECT_SOURCE_DIR}/tests/fuzz/corpus/problem/small.json")
  # --check-solution: a pair classed by coevo's own check, no solve (min x s.t. [[x, -1], [-1, x]] ⪰ 0,
  # x* = 1, Y* = ones / 2, by hand); every malformed class of the reader is in the unit tests
  coevo_edge_test(cli_sdp_check_closed_form 0 optimal "worst error 0 x the tolerances"
                  ${_sdp} --json "${_edge}/optimal.dat-s" --check-solution "${_edge}/optimal_closed_form.sol")
  coevo_edge_test(cli_sdp_check_reduced 7 reduced_accuracy "worst error 10 x the tolerances \\(relative gap 1.00e-07"
                  ${_sdp} --json "${_edge}/optimal.dat-s" --check-solution "${_edge}/optimal_gap_1e-7.sol")
  coevo_edge_test(cli_sdp_check_wrong 8 not_solved "worst error 2.5e\\+07 x the tolerances"
                  ${_sdp} --json "${_edge}/optimal.dat-s" --check-solution "${_edge}/optimal_wrong_x.sol")
  coevo_edge_test(cli_sdp_check_without_X 0 optimal "the file has no X: X recomputed from x"
                  ${_sdp} --json "${_edge}/optimal.dat-s" --check-solution "${_edge}/optimal_x_and_y_only.sol")
  coevo_edge_test(cli_sdp_check_tol 0 optimal "worst error 0.1 x" ${_sdp} --json --tol 1e-6 "${_edge}/optimal.dat-s"
                  --check-solution "${_edge}/optimal_gap_1e-7.sol")
  coevo_edge_test(cli_sdp_check_short_x 10 bad_input "solution_two_x.sol:1: expected the m = 1 entries of x on this line, found 2"
                  ${_sdp} --json "${_edge}/optimal.dat-s" --check-solution "${_edge}/solution_two_x.sol")
  coevo_edge_test(cli_sdp_check_twice 10 bad_input "solution_twice.sol:3: entry \\(1, 2\\) of Y block 1 is given twice"
                  ${_sdp} --json "${_edge}/optimal.dat-s" --check-solution "${_edge}/solution_twice.sol")
  coevo_edge_test(cli_sdp_check_directory 10 bad_input "--check-solution: expected a file, found a directory"
                  ${_sdp} --json "${_edge}/optimal.dat-s" --check-solution "${_edge}")
  coevo_edge_test(cli_sdp_check_and_write 10 bad_input "--write-solution excludes --check-solution"
                  ${_sdp} --json "${_edge}/optimal.dat-s" --check-solution "${_edge}/optimal_closed_form.sol" --write-solution x.sol)
  # an output path that is the input file
  file(MAKE_DIRECTORY "${CMAKE_CURRENT_BINARY_DIR}/edge")
  configure_file("${_tiny}" "${CMAKE_CURRENT_BINARY_DIR}/edge/tiny_copy.dat-s" COPYONLY)
  coevo_edge_test(cli_sdp_solution_onto_input 10 bad_input "is the input FILE: it would be overwritten"
                  ${_sdp} --json --write-solution "${CMAKE_CURRENT_BINARY_DIR}/edge/./tiny_copy.dat-s"
                  "${CMAKE_CURRENT_BINARY_DIR}/edge/tiny_copy.dat-s")
endif()
