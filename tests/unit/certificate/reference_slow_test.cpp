// The medium shared reference instance (n_F = 50), full LMI and bounded-real rows: minutes, label
// slow (run by hand: ctest -L slow -R ReferenceSlow). Its reduced rows, and every check on the
// small instance, are in the default suite (reference_test.cpp).
#include "reference.hpp"

namespace {

TEST(ReferenceSlow, MediumFullDesignMatches) {
  COEVO_REQUIRE_SHARED("reference");
  coevo::test::check_full_rows("medium_n50");
}

TEST(ReferenceSlow, MediumBoundedRealSdpMatchesH) {
  COEVO_REQUIRE_SHARED("reference");
  coevo::test::check_bounded_real_rows("medium_n50");
}

}  // namespace
