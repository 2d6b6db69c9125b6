coevo_add_gtest(coevo_linalg_tests
  SOURCES cholmod_test.cpp dense_cholesky_test.cpp brent_test.cpp krylov_test.cpp lanczos_ends_test.cpp gram_test.cpp riccati_test.cpp symmetric_eigen_test.cpp
  LABELS unit)
