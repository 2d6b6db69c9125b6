coevo_add_gtest(coevo_dynamics_tests SOURCES case_study_test.cpp spectral_test.cpp network_test.cpp
                market_generator_test.cpp lti_test.cpp
                instance_io_test.cpp
                LABELS unit LIBS nlohmann_json::nlohmann_json Spectra::Spectra)
