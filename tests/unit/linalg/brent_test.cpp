// Brent's method against closed-form roots, with the bracket it returns.
#include "coevo/linalg/brent.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>

namespace {

TEST(Brent, FindsTheCubeRootOfTwo) {
  int its = 0;
  double other = 0;
  const double r = coevo::linalg::brent([](double x) { return x * x * x - 2.0; }, 0.0, 2.0, -2.0, 6.0, 1e-15, 200,
                                        &its, &other);
  EXPECT_NEAR(r, std::cbrt(2.0), 1e-14);
  EXPECT_LT(its, 60);
  EXPECT_GT(its, 0);
}

TEST(Brent, ReturnsABracketAndTakesAStdFunction) {
  const std::function<double(double)> f = [](double x) { return std::cos(x) - x; };
  double other = 0;
  const double r = coevo::linalg::brent(f, 0.0, 1.0, f(0.0), f(1.0), 1e-6, 100, nullptr, &other);
  EXPECT_LE(f(r) * f(other), 0.0);
  EXPECT_LE(std::abs(r - other), 1e-5);
  EXPECT_NEAR(r, 0.7390851332151607, 1e-5);  // the Dottie number, cos(x) = x
}

TEST(Brent, EndPointRoots) {
  auto f = [](double x) { return x - 1.0; };
  EXPECT_EQ(coevo::linalg::brent(f, 1.0, 3.0, 0.0, 2.0, 1e-12, 50), 1.0);
  EXPECT_EQ(coevo::linalg::brent(f, -1.0, 1.0, -2.0, 0.0, 1e-12, 50), 1.0);
}

}  // namespace
