// Kernels of the exact design against independent references: closed forms, dense frequency
// sweeps, the symmetric two-point formula, the DARE residual.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <numbers>
#include <random>

#include "coevo/certificate/detail/exact_kernels.hpp"
#include "coevo/certificate/exact_design.hpp"
#include "generators.hpp"

namespace {

using coevo::test::random_matrix;
using coevo::test::random_stable;
using coevo::test::spectral_radius;

using coevo::Mat;
using coevo::Vec;
namespace cd = coevo::certificate::detail;

TEST(ExactKernels, ScalarClosedForm) {
  // n = 1: ||(rho z - a)^{-1} b|| is largest at z = sign(a): |b| / (rho - |a|).
  for (double a : {0.5, -0.7, 0.0}) {
    Mat A(1, 1), B(1, 2);
    A << a;
    B << 0.3, -0.4;
    const double rho = 0.9;
    const auto ls = cd::kyp_level_set(A, B, rho, 1e-13, 50, 1e-6);
    EXPECT_NEAR(ls.h, 0.5 / (rho - std::abs(a)), 1e-12 * ls.h);
  }
}

TEST(ExactKernels, LevelSetMatchesTwoPointOnSymmetricA) {
  for (unsigned seed = 1; seed <= 6; ++seed) {
    const int n = 12 + static_cast<int>(seed);
    Mat S = random_matrix(n, n, seed);
    S = 0.5 * (S + S.transpose());
    S *= 0.8 / spectral_radius(S);
    const Mat B = random_matrix(n, 3, 100 + seed);
    for (double rho : {0.81, 0.9, 1.3}) {
      const auto ls = cd::kyp_level_set(S, B, rho, 1e-13, 60, 1e-6);
      Mat Pm = -S, Pp = S;
      Pm.diagonal().array() += rho;
      Pp.diagonal().array() += rho;
      const double two_point = std::max(Eigen::JacobiSVD<Mat>(Pm.inverse() * B).singularValues()(0),
                                        Eigen::JacobiSVD<Mat>(Pp.inverse() * B).singularValues()(0));
      EXPECT_NEAR(ls.h, two_point, 1e-11 * two_point) << "seed " << seed << " rho " << rho;
      EXPECT_TRUE(ls.converged);
    }
  }
}

TEST(ExactKernels, LevelSetAgreesWithRefinedSweepOnNonSymmetricA) {
  for (unsigned seed = 1; seed <= 5; ++seed) {
    const int n = 6 + static_cast<int>(seed);
    const Mat A = random_stable(n, 10 + seed, 0.85);
    const Mat B = random_matrix(n, 2, 50 + seed);
    for (double rho : {0.87, 0.95, 1.2}) {
      const auto ls = cd::kyp_level_set(A, B, rho, 1e-13, 60, 1e-6);
      const auto sw = cd::kyp_sweep(A, B, rho, 64, 20000, 1e-2);
      ASSERT_TRUE(sw.converged) << "seed " << seed;
      // the sweep brackets the supremum rigorously: lower <= h <= upper ...
      EXPECT_GE(ls.h, sw.lower * (1 - 1e-12)) << "seed " << seed << " rho " << rho;
      EXPECT_LE(ls.h, sw.upper * (1 + 1e-12)) << "seed " << seed << " rho " << rho;
      // ... and its refined maximum is the supremum (the global arc was located by the bracket)
      EXPECT_NEAR(ls.h, sw.lower, 1e-10 * ls.h) << "seed " << seed << " rho " << rho;
      EXPECT_TRUE(ls.converged);
    }
  }
}

TEST(ExactKernels, SweepBracketHoldsForSymmetricA) {
  Mat S = random_matrix(10, 10, 7);
  S = 0.5 * (S + S.transpose());
  S *= 0.7 / spectral_radius(S);
  const Mat B = random_matrix(10, 2, 8);
  const double rho = 0.75;
  Mat Pm = -S, Pp = S;
  Pm.diagonal().array() += rho;
  Pp.diagonal().array() += rho;
  const double exact = std::max(Eigen::JacobiSVD<Mat>(Pm.inverse() * B).singularValues()(0),
                                Eigen::JacobiSVD<Mat>(Pp.inverse() * B).singularValues()(0));
  const auto sw = cd::kyp_sweep(S, B, rho, 32, 20000, 1e-2);
  EXPECT_TRUE(sw.converged);
  EXPECT_LE(sw.lower, exact * (1 + 1e-14));
  EXPECT_GE(sw.upper, exact * (1 - 1e-14));
  EXPECT_NEAR(sw.lower, exact, 1e-12 * exact);
}

}  // namespace
