# The market written as a general problem (coevo-market --save-problem) and designed by coevo-design
# gives the same exact-design omega as coevo-market on the market itself, at the same rho
# (issue 15: the market is one producer of the general model).
#   cmake -DMARKET=coevo-market -DDESIGN=coevo-design -DDIR=scratch -DRHO=0.74 -P check_market_as_problem.cmake
file(MAKE_DIRECTORY "${DIR}")
set(pb "${DIR}/market.json")
execute_process(COMMAND "${MARKET}" --methods exact --rho ${RHO} --no-simulate --json --quiet --save-problem "${pb}"
                RESULT_VARIABLE rc OUTPUT_VARIABLE market_out ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "coevo-market exit ${rc}\n${market_out}\n${err}")
endif()
execute_process(COMMAND "${DESIGN}" "${pb}" --methods exact --rho ${RHO} --no-simulate --json --quiet
                RESULT_VARIABLE rc OUTPUT_VARIABLE design_out ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "coevo-design exit ${rc}\n${design_out}\n${err}")
endif()
string(JSON w_market GET "${market_out}" certificates 0 omega)
string(JSON v_market GET "${market_out}" certificates 0 verified)
string(JSON w_design GET "${design_out}" designs 0 omega)
string(JSON v_design GET "${design_out}" designs 0 verified)
if(NOT v_market OR NOT v_design)
  message(FATAL_ERROR "a design is not verified: market ${v_market}, design ${v_design}")
endif()
# CMake has no floating-point math: |w_market - w_design| <= 1e-10 and 0 < w < 1 with awk (awk
# reads numbers as doubles), as check_design.cmake does
execute_process(COMMAND awk "BEGIN { d = ${w_market} - (${w_design}); if (d < 0) d = -d; exit !(d <= 1e-10 && ${w_market} > 0 && ${w_market} < 1) }"
                RESULT_VARIABLE same)
if(NOT same EQUAL 0)
  message(FATAL_ERROR "omega differs (or is not strictly inside (0, 1)): market ${w_market}, as a problem ${w_design}")
endif()
message(STATUS "exact omega at rho = ${RHO}: market ${w_market}, as a problem ${w_design}")
