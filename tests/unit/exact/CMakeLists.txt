coevo_add_gtest(coevo_exact_tests
  SOURCES exact_kernels_test.cpp exact_design_test.cpp exact_sparse_test.cpp exact_vs_sdp_test.cpp generation_identity_test.cpp exact_krylov_test.cpp exact_lazy_test.cpp exact_long_double_test.cpp
  LABELS unit LIBS nlohmann_json::nlohmann_json)
