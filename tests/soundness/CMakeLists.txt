# Randomized soundness test of every certificate method (docs/soundness.md). Quick variant in CI
# (label soundness); the long variant is the same binary with COEVO_SOUNDNESS_INSTANCES=K.
coevo_add_gtest(coevo_soundness_tests SOURCES soundness_test.cpp LABELS soundness)
