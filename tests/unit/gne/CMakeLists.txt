coevo_add_gtest(coevo_gne_tests SOURCES sets_test.cpp quadratic_game_test.cpp solvers_test.cpp quadratic_constraints_test.cpp
                scalar_test.cpp LABELS unit)
