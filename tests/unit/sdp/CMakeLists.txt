coevo_add_gtest(coevo_sdp_tests SOURCES sdpa_io_test.cpp solver_test.cpp qap_test.cpp endgame_cap_test.cpp facial_reduction_test.cpp resolve_choice_test.cpp LABELS unit)
coevo_add_gtest(coevo_sdp_slow_tests SOURCES qap_slow_test.cpp LABELS slow)
coevo_add_gtest(coevo_sdp_hinf_tests SOURCES hinf_test.cpp LABELS unit)
coevo_add_gtest(coevo_sdp_families_tests SOURCES families_test.cpp LABELS unit)
