coevo_add_gtest(coevo_coevolution_tests SOURCES coevolution_test.cpp long_double_test.cpp merged_rows_test.cpp LABELS unit)

# Concept misuse must fail to compile, for the concept's reason (issue 15 item 2): a target kept
# out of `all`, built by the test through a script that checks the compiler output.
add_executable(coevo_compile_fail_loop_without_next_state EXCLUDE_FROM_ALL
               compile_fail/loop_without_next_state.cpp)
target_link_libraries(coevo_compile_fail_loop_without_next_state PRIVATE coevo::coevo)
set_target_properties(coevo_compile_fail_loop_without_next_state PROPERTIES EXCLUDE_FROM_DEFAULT_BUILD TRUE)
add_test(NAME CoEvolution.CompileFail.GameWithoutDynamics
         COMMAND ${CMAKE_COMMAND} "-DBUILD_DIR=${PROJECT_BINARY_DIR}"
                 -DTARGET=coevo_compile_fail_loop_without_next_state
                 -DEXPECT=DynamicGame -DEXPECT_ALSO=next_state
                 -P "${CMAKE_CURRENT_SOURCE_DIR}/compile_fail/expect_compile_failure.cmake")
set_tests_properties(CoEvolution.CompileFail.GameWithoutDynamics PROPERTIES LABELS unit TIMEOUT 300)
