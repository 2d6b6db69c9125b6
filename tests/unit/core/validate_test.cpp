#include "coevo/core/validate.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <limits>

using ::testing::HasSubstr;

namespace {

template <typename F>
std::string message_of(F&& f) {
  try {
    f();
  } catch (const coevo::invalid_input& e) {
    return e.what();
  }
  return "<no exception>";
}

TEST(Validate, FiniteNamesTheEntry) {
  coevo::Mat m = coevo::Mat::Ones(3, 2);
  EXPECT_NO_THROW(coevo::validate::finite(m, "A"));
  m(2, 1) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THAT(message_of([&] { coevo::validate::finite(m, "A"); }),
              HasSubstr("A: expected finite entries, found entry (2, 1) = nan"));
}

TEST(Validate, SparseFinite) {
  coevo::SpMat s(3, 3);
  s.insert(1, 2) = std::numeric_limits<double>::infinity();
  EXPECT_THAT(message_of([&] { coevo::validate::finite(s, "B"); }), HasSubstr("B: expected finite entries, found entry (1, 2) = inf"));
}

TEST(Validate, SymmetricReportsTheAsymmetry) {
  coevo::Mat m = coevo::Mat::Identity(3, 3);
  EXPECT_NO_THROW(coevo::validate::symmetric(m, "X"));
  m(2, 0) = 1e-3;
  EXPECT_THAT(message_of([&] { coevo::validate::symmetric(m, "X"); }),
              HasSubstr("X: expected a symmetric matrix, found |X(2, 0) - X(0, 2)| = 0.001"));
  EXPECT_THAT(message_of([&] { coevo::validate::symmetric(coevo::Mat(2, 3), "Y"); }),
              HasSubstr("Y: expected a square matrix, found 2 x 3"));
}

TEST(Validate, DimensionsAndRange) {
  EXPECT_THAT(message_of([] { coevo::validate::dimensions(coevo::Mat(2, 3), 3, 3, "B"); }),
              HasSubstr("B: expected 3 x 3, found 2 x 3"));
  EXPECT_THAT(message_of([] { coevo::validate::in_range(1.5, 0.0, 1.0, "omega"); }),
              HasSubstr("omega: expected a value in [0, 1], found 1.5"));
  EXPECT_THAT(message_of([] { coevo::validate::in_range(std::nan(""), 0.0, 1.0, "rho"); }),
              HasSubstr("rho: expected a value in [0, 1], found nan"));
  EXPECT_NO_THROW(coevo::validate::in_range(1.0, 0.0, 1.0, "omega"));
}

}  // namespace
