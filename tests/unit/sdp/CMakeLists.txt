coevo_add_gtest(coevo_sdp_tests SOURCES sdpa_io_test.cpp solver_test.cpp qap_test.cpp endgame_cap_test.cpp facial_reduction_test.cpp resolve_choice_test.cpp partial_factors_test.cpp LABELS unit)
coevo_add_gtest(coevo_sdp_slow_tests SOURCES qap_slow_test.cpp LABELS slow)
coevo_add_gtest(coevo_sdp_hinf_tests SOURCES hinf_test.cpp LABELS unit)
coevo_add_gtest(coevo_sdp_polish_tests SOURCES polish_test.cpp LABELS unit)
coevo_add_gtest(coevo_sdp_families_tests SOURCES families_test.cpp LABELS unit)
coevo_add_gtest(coevo_sdp_families_slow_tests SOURCES families_slow_test.cpp LABELS slow)

# Generated arch and truss instances (scripts/sdplib_families.py, SDPLIB's arch0 / truss5 sizes)
# against CSDP (issue 17: "no problem of the SDPLIB families ... classed worse than CSDP classes
# it"): not classed worse, and every optimal pair's gap <= 1e-8 by the script's numpy check. arch
# seed 6 was classed worse until session 15 (the polish's per-iteration cost cap). Skipped (77)
# without csdp; not registered without an interpreter that imports numpy or without the tools.
if(COEVO_BUILD_EXAMPLES)
  # (Debian's interpreter, which has python3-numpy, before whatever python3 comes first on PATH)
  find_program(COEVO_FAMILIES_PYTHON python3 HINTS /usr/bin NO_CACHE)
  set(_coevo_families_python "${COEVO_FAMILIES_PYTHON}")
  execute_process(COMMAND "${_coevo_families_python}" -c "import numpy" RESULT_VARIABLE _numpy_rc OUTPUT_QUIET ERROR_QUIET)
  if(_numpy_rc EQUAL 0)
    add_test(NAME SdpFamilies.GeneratedArchAndTrussNotWorseThanCsdp
             COMMAND "${_coevo_families_python}" "${PROJECT_SOURCE_DIR}/scripts/sdplib_families.py" table
                     --coevo "$<TARGET_FILE:coevo-sdp>" --require-not-worse --seeds 1,2,3,4,5,6
                     --instances "arch:11:5:0.371,truss:2:11:3:9:33")
    set_tests_properties(SdpFamilies.GeneratedArchAndTrussNotWorseThanCsdp PROPERTIES
                         LABELS unit SKIP_RETURN_CODE 77 TIMEOUT 900)
    # Generated ill-posed hinf LMIs (scripts/hinf_sdp.py; hinf1's size n = 3 and hinf12's n = 6, seeds
    # 1-3, four plant kinds): coevo's class is never below the class CSDP's pair earns by coevo's
    # own check (the lower of CSDP's claim and `coevo-sdp --check-solution` on its solution file).
    # Read against CSDP's claim alone, D12 = 0 seed 3 at n = 3 and n = 6 are below (CSDP "solved"
    # and "partial", its pairs 9.7e-4 and 1.5e-2 off in the real relative gap: docs/sdp.md,
    # "Classes against CSDP's, claimed and checked").
    # The diagnosis of the message where the embedding's tau and kappa both vanish (detail::ill_posed_note):
    # the generated D12 = 0, n = 6, seed 3 instance that ends numerical_error (docs/sdp.md).
    add_test(NAME SdpHinf.IllPosedDiagnosisInTheMessage
             COMMAND sh -c "\"$0\" \"$1\" write --n 6 --singular12 --seed 3 -o \"$3\" > /dev/null && \"$2\" --json \"$3\""
                     "${_coevo_families_python}" "${PROJECT_SOURCE_DIR}/scripts/hinf_sdp.py" "$<TARGET_FILE:coevo-sdp>"
                     "${CMAKE_CURRENT_BINARY_DIR}/hinf_d12_n6_s3.dat-s")
    set_tests_properties(SdpHinf.IllPosedDiagnosisInTheMessage PROPERTIES LABELS unit TIMEOUT 300
                         PASS_REGULAR_EXPRESSION "diagnosis: the problem looks ill-posed: the self-dual embedding's tau and kappa both fell.*\"status\":\"numerical_error\"")
    foreach(_n 3 6)
      foreach(_kind singular12 singular21 generic axis)
        set(_flag "--${_kind}")
        if(_kind STREQUAL "generic")
          set(_flag "")
        endif()
        add_test(NAME SdpHinf.GeneratedNotBelowCsdpsCheckedClass.${_kind}.n${_n}
                 COMMAND "${_coevo_families_python}" "${PROJECT_SOURCE_DIR}/scripts/hinf_sdp.py" table --no-reference
                         --coevo "$<TARGET_FILE:coevo-sdp>" --n ${_n} ${_flag} --seeds 1-3 --require-not-worse checked)
        set_tests_properties(SdpHinf.GeneratedNotBelowCsdpsCheckedClass.${_kind}.n${_n} PROPERTIES
                             LABELS unit SKIP_RETURN_CODE 77 TIMEOUT 900)
      endforeach()
    endforeach()
  else()
    message(STATUS "SdpFamilies.GeneratedArchAndTrussNotWorseThanCsdp: not registered (${_coevo_families_python} cannot import numpy)")
  endif()
endif()
