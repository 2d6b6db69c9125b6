# The gain designs (include/coevo/gain): per-agent omegas, the matrix gain of eq:control_opt, the
# pre-stabilizing H, the verification.
coevo_add_gtest(coevo_gain_tests SOURCES per_agent_test.cpp prestabilize_test.cpp matrix_test.cpp
                LABELS unit LIBS nlohmann_json::nlohmann_json)
target_compile_definitions(coevo_gain_tests PRIVATE COEVO_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# the coevo-sdp tool solves the exported SDPA file (MatrixGain.ExportedSdpaIsSolvedByTheCoevoSdpTool)
if(COEVO_BUILD_EXAMPLES)
  target_compile_definitions(coevo_gain_tests PRIVATE COEVO_SDP_TOOL="$<TARGET_FILE:coevo-sdp>")
  add_dependencies(coevo_gain_tests coevo-sdp)
endif()
