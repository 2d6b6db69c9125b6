# Runs `coevo-design FILE --json --quiet --no-plots` and checks the JSON it prints (issue 15,
# "Done when"): exit code 0 and status "ok"; the exact (KYP) and the full (SDP eq:LMI_test, plain
# bisection: no KYP guide) designs are both found and verified, at the same rho, with omega within
# 1e-4; the simulation converged, the certificate covers the run, and the observed rate (the
# largest step ratio in the certificate's norm) is positive and does not exceed the certified rho;
# the def:e_GNEP check ran with a residual <= 1e-6.
#   cmake -DTOOL=coevo-design -DFILE=examples/problems/x.json -P check_design.cmake
execute_process(COMMAND "${TOOL}" "${FILE}" --json --quiet --no-plots RESULT_VARIABLE rc OUTPUT_VARIABLE out
                ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "exit code ${rc}, expected 0\n${out}\n${err}")
endif()
string(JSON status GET "${out}" status)
if(NOT status STREQUAL "ok")
  message(FATAL_ERROR "status '${status}', expected 'ok'\n${out}")
endif()
string(JSON nd LENGTH "${out}" designs)
math(EXPR last "${nd} - 1")
foreach(i RANGE ${last})
  string(JSON method GET "${out}" designs ${i} method)
  string(JSON found GET "${out}" designs ${i} found)
  string(JSON verified GET "${out}" designs ${i} verified)
  if(NOT found OR NOT verified)
    message(FATAL_ERROR "method ${method}: found = ${found}, verified = ${verified}\n${out}")
  endif()
  string(JSON omega_${method} GET "${out}" designs ${i} omega)
  string(JSON rho_${method} GET "${out}" designs ${i} rho)
endforeach()
foreach(m exact full alg2)
  if(NOT DEFINED omega_${m})
    message(FATAL_ERROR "no design of method ${m}\n${out}")
  endif()
endforeach()
if(NOT rho_exact STREQUAL rho_full)
  message(FATAL_ERROR "exact and full designs at different rho: ${rho_exact} and ${rho_full}")
endif()
string(JSON n GET "${out}" problem n)
# CMake has no floating-point math: compare |omega_exact - omega_full| <= 1e-4 with the shell's awk
execute_process(COMMAND awk "BEGIN { d = ${omega_exact} - (${omega_full}); if (d < 0) d = -d; exit !(d <= 1e-4 && ${n} <= 30) }"
                RESULT_VARIABLE agree)
if(NOT agree EQUAL 0)
  message(FATAL_ERROR "exact omega ${omega_exact} and full omega ${omega_full} differ by more than 1e-4 (n = ${n})")
endif()
string(JSON converged GET "${out}" simulation converged)
string(JSON covers GET "${out}" simulation certificate_covers_run)
string(JSON within GET "${out}" simulation rate_within_certificate)
string(JSON rate GET "${out}" simulation observed_rate)
string(JSON crho GET "${out}" simulation certified_rho)
string(JSON steps GET "${out}" simulation observed_rate_steps)
string(JSON eqres GET "${out}" simulation equilibrium_residual)
if(NOT converged OR NOT covers OR NOT within)
  message(FATAL_ERROR "simulation: converged = ${converged}, covered = ${covers}, within = ${within}\n${out}")
endif()
execute_process(COMMAND awk "BEGIN { exit !(${rate} > 0 && ${rate} <= ${crho} && ${steps} >= 5 && ${eqres} <= 1e-6) }"
                RESULT_VARIABLE ok)
if(NOT ok EQUAL 0)
  message(FATAL_ERROR "observed rate ${rate} over ${steps} steps vs certified rho ${crho}, def:e_GNEP residual ${eqres}")
endif()
message(STATUS "${FILE}: omega exact ${omega_exact}, full ${omega_full}, alg2 ${omega_alg2} at rho ${rho_exact}; "
               "observed rate ${rate} <= ${crho}")
