coevo_add_gtest(coevo_sdp_tests SOURCES sdpa_io_test.cpp solver_test.cpp qap_test.cpp LABELS unit)
