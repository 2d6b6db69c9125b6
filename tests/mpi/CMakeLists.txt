# Tests of the distributed path (coevo::petsc) under mpiexec with P = 1, 2 and 4 ranks (4
# oversubscribed on a 2-core machine), label mpi. Each P is one ctest entry running the whole
# gtest binary: every rank runs every test, results are reduced over the ranks (main.cpp).
if(NOT COEVO_HAS_PETSC)
  return()
endif()
add_executable(coevo_mpi_tests main.cpp network_test.cpp exact_design_test.cpp coevolution_test.cpp)
target_link_libraries(coevo_mpi_tests PRIVATE coevo::petsc coevo_test_support GTest::gtest)
coevo_set_warnings(coevo_mpi_tests)
# Running as root (containers, CI) needs OpenMPI's two opt-ins; --oversubscribe for P > cores.
# LeakSanitizer reports OpenMPI's and PETSc's own never-freed start-up allocations: the
# suppressions file covers exactly those libraries (tests/mpi/lsan.supp; .ci/run's ASan pass).
set(_mpi_env "OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1;OMPI_MCA_rmaps_base_oversubscribe=1"
             "LSAN_OPTIONS=suppressions=${CMAKE_CURRENT_SOURCE_DIR}/lsan.supp:print_suppressions=0")
foreach(P IN ITEMS 1 2 4)
  add_test(NAME mpi.np${P}
           COMMAND ${COEVO_MPIEXEC} -n ${P} --oversubscribe --bind-to none $<TARGET_FILE:coevo_mpi_tests>)
  set_tests_properties(mpi.np${P} PROPERTIES LABELS mpi ENVIRONMENT "${_mpi_env}" TIMEOUT 600
                                              PROCESSORS ${P})
endforeach()
