// QAP relaxations of qap6 size with a larger binary128 endgame budget (label slow, ~30-90 s):
// docs/sdp.md, "QAP above qap5". Measured 2026-12-23: seeds 2 and 3 end optimal (6.6e-8 and
// 1.4e-7 off the facially reduced problem's value, 14 s and 3 s), seed 1 stalls in binary128
// (AlmostSolved, 1.7e-5 off). Asserted: every answer checks out (qap_check.hpp) and at least two
// of the three end optimal within SDPLIB's band of the reference.
#include <gtest/gtest.h>

#include "qap_check.hpp"

namespace {

TEST(SdpQapSlow, GeneratedInstancesOfQap6SizeEndOptimalWithTheEndgameBudget) {
  int optimal = 0;
  for (unsigned seed : {1u, 2u, 3u})
    if (coevo::test::qap_check_instance(6, seed, true) == coevo::Status::Solved) ++optimal;
  EXPECT_GE(optimal, 2);
}

}  // namespace
