# The general problem module (include/coevo/problem): model, constants, light-touch adapter, file format.
coevo_add_gtest(coevo_problem_tests SOURCES problem_test.cpp constants_test.cpp light_touch_test.cpp io_test.cpp
                        expression_test.cpp
                LABELS unit LIBS nlohmann_json::nlohmann_json)
target_compile_definitions(coevo_problem_tests PRIVATE COEVO_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
