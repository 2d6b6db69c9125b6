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

# Issue 17 items 1, 8, 9, 10, 11: invalid UTF-8 and binary input, sizes above the memory limit,
# directories and unwritable outputs, negative seeds and time limits, bad command lines under
# --json. Each checks the exit code, that stdout is one JSON object, and its "status".
if(COEVO_BUILD_EXAMPLES)
  set(_corpus "${PROJECT_SOURCE_DIR}/tests/fuzz/corpus")
  function(coevo_cli_json_test name expect status regex)
    string(REPLACE ";" "|" _cmd "${ARGN}")
    add_test(NAME ${name} COMMAND ${CMAKE_COMMAND} "-DCMD=${_cmd}" -DEXPECT=${expect} -DJSON_STATUS=${status}
                                  "-DREGEX=${regex}" -P "${_chk}")
    set_tests_properties(${name} PROPERTIES LABELS unit)
  endfunction()
  set(_sdp $<TARGET_FILE:coevo-sdp>)
  set(_gne $<TARGET_FILE:coevo-gne>)
  set(_market $<TARGET_FILE:coevo-market>)
  # item 11: CLI11 parse errors under --json print the bad-input object
  coevo_cli_json_test(cli_sdp_parse_error_json 10 bad_input "--bogus" ${_sdp} --json --bogus x)
  coevo_cli_json_test(cli_gne_parse_error_json 10 bad_input "--bogus" ${_gne} --json --bogus x)
  coevo_cli_json_test(cli_market_parse_error_json 1 bad_input "--bogus" ${_market} --json --bogus)
  coevo_cli_json_test(cli_info_parse_error_json 10 bad_input "--bogus" $<TARGET_FILE:coevo-info> --json --bogus)
  # item 1: invalid UTF-8 in an SDPA token, a gnep-anchor/1 id and expression, an instance field
  # and key, and binary files: the bad-input object, offending bytes quoted as \xNN
  coevo_cli_json_test(cli_sdp_invalid_utf8_json 10 bad_input "\\\\x[0-9a-f][0-9a-f]" ${_sdp} --json "${_corpus}/sdpa/bad_utf8_token.dat-s")
  coevo_cli_json_test(cli_sdp_binary_json 10 bad_input "" ${_sdp} --json "${_corpus}/sdpa/bad_binary.dat-s")
  coevo_cli_json_test(cli_gne_invalid_utf8_id_json 10 bad_input "\\\\xe9" ${_gne} --json "${_corpus}/gnep/bad_utf8_id.json")
  coevo_cli_json_test(cli_gne_invalid_utf8_expression_json 10 bad_input "\\\\xff" ${_gne} --json "${_corpus}/gnep/bad_utf8_expression.json")
  coevo_cli_json_test(cli_gne_binary_json 10 bad_input "" ${_gne} --json "${_corpus}/gnep/bad_binary.json")
  coevo_cli_json_test(cli_market_invalid_utf8_instance_json 1 bad_input "\\\\xe9" ${_market} --json --quiet
                      --instance "${_corpus}/instance/bad_utf8_tau_rule.json")
  coevo_cli_json_test(cli_market_binary_instance_json 1 bad_input "" ${_market} --json --quiet
                      --instance "${_corpus}/instance/bad_binary.json")
  # text output: the escaped bytes, not the raw ones
  coevo_cli_exit_test(cli_gne_invalid_utf8_text 10 "\\\\xe9" ${_gne} "${_corpus}/gnep/bad_utf8_id.json")
  # item 8: sizes above the memory limit are refused before anything is allocated
  coevo_cli_json_test(cli_market_huge_followers 1 bad_input "memory limit" ${_market} --json --quiet
                      --followers 2000000000 --edges 2000000000)
  coevo_cli_json_test(cli_market_huge_firms 1 bad_input "memory limit" ${_market} --json --quiet --firms 1000000000)
  coevo_cli_json_test(cli_market_huge_influencers 1 bad_input "memory limit" ${_market} --json --quiet
                      --influencers 100000000)
  # (this CLI11 does not convert "1e9" to an integer: a bad-input object naming the flag)
  coevo_cli_json_test(cli_market_float_firms 1 bad_input "--firms" ${_market} --json --quiet --firms 1e9)
  coevo_cli_json_test(cli_market_max_memory_flag 1 bad_input "memory limit of" ${_market} --json --quiet
                      --max-memory 64K --methods none --no-simulate)
  coevo_cli_json_test(cli_market_max_memory_env 1 bad_input "memory limit of" ${CMAKE_COMMAND} -E env
                      COEVO_MAX_MEMORY=64K ${_market} --json --quiet --methods none --no-simulate)
  coevo_cli_json_test(cli_market_max_memory_allows_small 0 ok "" ${_market} --json --quiet
                      --max-memory 1G --methods none --no-simulate)
  coevo_cli_json_test(cli_market_max_memory_bad 1 bad_input "--max-memory: expected" ${_market} --json --quiet
                      --max-memory lots)
  coevo_cli_json_test(cli_gne_huge_n 10 bad_input "F must be an array of n = 1000000000" ${_gne} --json
                      "${_corpus}/gnep/bad_n_longer_than_F.json")
  # item 9: a directory as FILE is bad input; an unwritable output is an I/O error
  coevo_cli_json_test(cli_sdp_directory_file 10 bad_input "found a directory" ${_sdp} --json "${_corpus}")
  coevo_cli_json_test(cli_gne_directory_file 10 bad_input "found a directory" ${_gne} --json "${_corpus}")
  coevo_cli_json_test(cli_market_directory_graph 1 bad_input "found a directory" ${_market} --json --quiet --graph "${_corpus}")
  file(WRITE "${CMAKE_CURRENT_BINARY_DIR}/no_edges.txt" "# a follower graph without a single edge\n\n")
  coevo_cli_json_test(cli_market_graph_without_edges 1 bad_input "no edges found" ${_market} --json --quiet --graph
                      "${CMAKE_CURRENT_BINARY_DIR}/no_edges.txt")
  coevo_cli_json_test(cli_market_unwritable_out 4 io_error "--out: cannot create" ${_market} --json --quiet
                      --methods none --no-simulate --out /dev/null/out)
  coevo_cli_json_test(cli_market_unwritable_save_instance 4 io_error "--save-instance: cannot create" ${_market}
                      --json --quiet --methods none --no-simulate --save-instance /dev/null/inst)
  coevo_cli_json_test(cli_market_unwritable_save_problem 4 io_error "--save-problem: " ${_market}
                      --json --quiet --methods none --no-simulate --save-problem /dev/null/market.json)
  coevo_cli_json_test(cli_sdp_unwritable_solution 12 io_error "--write-solution: cannot write" ${_sdp} --json
                      --write-solution /dev/null/sol "${_corpus}/sdpa/tiny.dat-s")
  # item 10: negative seeds and time limits are refused
  coevo_cli_json_test(cli_market_negative_seed 1 bad_input "--seed" ${_market} --json --quiet --seed -1)
  coevo_cli_json_test(cli_sdp_negative_time_limit 10 bad_input "--time-limit: expected" ${_sdp} --json
                      --time-limit -1 "${_corpus}/sdpa/tiny.dat-s")
  coevo_cli_json_test(cli_sdp_zero_time_limit 10 bad_input "--time-limit: expected" ${_sdp} --json
                      --time-limit 0 "${_corpus}/sdpa/tiny.dat-s")
  # the fallbacks can be switched off from the command line (issue 16's before/after table uses it)
  coevo_cli_json_test(cli_sdp_bad_facial_reduction 10 bad_input "--facial-reduction" ${_sdp} --json
                      --facial-reduction maybe "${_corpus}/sdpa/tiny.dat-s")
  coevo_cli_json_test(cli_sdp_fallbacks_off 0 optimal "" ${_sdp} --json --facial-reduction off
                      --no-self-dual-embedding "${_corpus}/sdpa/sdplib_dialect.dat-s")
  # item 11: the docs' exit-code tables are the ones --help prints (examples/cli_common.hpp)
  set(_help "${CMAKE_CURRENT_SOURCE_DIR}/check_help_table.cmake")
  foreach(pair "sdp;coevo-sdp;tools.md" "gne;coevo-gne;gne.md" "market;coevo-market;coevolution.md"
         "info;coevo-info;tools.md" "design;coevo-design;tools.md")
    list(GET pair 0 short)
    list(GET pair 1 tool)
    list(GET pair 2 doc)
    add_test(NAME cli_exit_codes_doc_${short}
             COMMAND ${CMAKE_COMMAND} -DTOOL=$<TARGET_FILE:${tool}> -DNAME=${tool}
                     "-DDOC=${PROJECT_SOURCE_DIR}/docs/${doc}" -P "${_help}")
    set_tests_properties(cli_exit_codes_doc_${short} PROPERTIES LABELS unit)
  endforeach()
endif()
