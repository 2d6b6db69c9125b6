// The LMI modelling layer against closed forms: compiled coefficient blocks equal the expanded
// expressions, evaluation equals dense Eigen algebra, equality elimination is exact, the
// verification reports a perturbed solution as failing, and csdp (an independent solver) finds
// the same optimum as ours on an exported problem.
#include "coevo/lmi/model.hpp"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <cstdlib>
#include <random>

#include "coevo/core/errors.hpp"
#include "coevo/sdp/problem.hpp"
#include "coevo/sdp/solver.hpp"
#include "tolerances.hpp"
#include "generators.hpp"

namespace {

using coevo::test::random_matrix;
using coevo::test::random_symmetric;

using coevo::Index;
using coevo::Mat;
using coevo::SpMat;
using coevo::Vec;
namespace lmi = coevo::lmi;

Mat dense_kron(const Mat& A, const Mat& B) {
  Mat K(A.rows() * B.rows(), A.cols() * B.cols());
  for (Index i = 0; i < A.rows(); ++i)
    for (Index j = 0; j < A.cols(); ++j) K.block(i * B.rows(), j * B.cols(), B.rows(), B.cols()) = A(i, j) * B;
  return K;
}

TEST(LmiExpr, EvaluationMatchesDenseAlgebra) {
  lmi::Model m;
  const Index n = 4;
  const auto X = m.symmetric(n, "X");
  const auto D = m.diagonal(3, "D");
  const auto s = m.scalar("s");
  const Mat A = random_matrix(n, n, 1), B = random_matrix(n, 3, 2), M = random_matrix(3, 5, 3);
  lmi::Values v;
  v.of = {random_symmetric(n, 4), Mat(random_matrix(3, 1, 5).asDiagonal()), Mat::Constant(1, 1, 0.7)};

  const lmi::Expr e1 = A.transpose() * lmi::Expr(X) * A - 0.3 * lmi::Expr(X);
  EXPECT_LE((m.evaluate(e1, v) - (A.transpose() * v[X] * A - 0.3 * v[X])).norm(), 1e-12);
  const lmi::Expr e2 = lmi::Expr(X) * B;
  EXPECT_LE((m.evaluate(e2, v) - v[X] * B).norm(), 1e-12);
  const lmi::Expr e3 = s * M;
  EXPECT_LE((m.evaluate(e3, v) - 0.7 * M).norm(), 1e-12);
  const lmi::Expr e4 = lmi::kron(2, lmi::Expr(D)) + lmi::kron(lmi::Expr(D), 2);
  const Mat I2 = Mat::Identity(2, 2);
  EXPECT_LE((m.evaluate(e4, v) - dense_kron(I2, v[D]) - dense_kron(v[D], I2)).norm(), 1e-12);
  const lmi::Expr e5 = lmi::transpose(lmi::Expr(X) * B);
  EXPECT_LE((m.evaluate(e5, v) - B.transpose() * v[X]).norm(), 1e-12);
  EXPECT_THROW((void)(lmi::Expr(X) + lmi::Expr(D)), coevo::invalid_input);
}

TEST(LmiCompile, CoefficientBlocksAreTheExpandedBasis) {
  // -(A'XA) ⪯ 0 as NSD: slack = A'XA, so F_k = A' B_k A with the basis B_k of X.
  lmi::Model m;
  const Index n = 3;
  const auto X = m.symmetric(n, "X");
  const Mat A = random_matrix(n, n, 7);
  m.add_lmi(-(A.transpose() * lmi::Expr(X) * A), lmi::Sense::NegativeSemidefinite, "L");
  m.minimize(lmi::trace(X));
  const auto c = m.compile();
  ASSERT_EQ(c.problem.num_variables(), n * (n + 1) / 2);
  ASSERT_EQ(c.problem.num_blocks(), 1);
  EXPECT_EQ(c.problem.blocks[0].kind, coevo::sdp::BlockKind::Dense);
  for (Index j = 0, k = 0; j < n; ++j)
    for (Index i = 0; i <= j; ++i, ++k) {
      Mat Bk = Mat::Zero(n, n);
      Bk(i, j) = Bk(j, i) = 1.0;
      const Mat expected = A.transpose() * Bk * A;
      Vec x = Vec::Zero(c.problem.num_variables());
      x(k) = 1.0;
      const auto S = coevo::sdp::primal_slack(c.problem, x, false);
      EXPECT_LE((S.blocks[0] - expected).norm(), 1e-12) << "variable " << k;
      EXPECT_DOUBLE_EQ(c.problem.c(k), i == j ? 1.0 : 0.0);  // trace
    }
}

TEST(LmiCompile, EqualityEliminationIsExactAndStrictUsesOneMargin) {
  lmi::Model m;
  const Index n = 4;
  const auto X = m.symmetric(n, "X");
  const auto lam = m.scalar("lambda");
  m.add_lmi(X, lmi::Sense::PositiveDefinite, "X > 0");
  m.add_lmi(lmi::Expr(X) - lmi::scaled_identity(lam, n), lmi::Sense::NegativeDefinite, "X < lambda I");
  m.add_nonnegative(lmi::value(lam), false, "lambda >= 0");
  m.add_equality(lmi::trace(X), static_cast<double>(n));
  m.maximize_margin();
  const auto c = m.compile();
  // n(n+1)/2 + 1 scalars, one eliminated, one margin
  EXPECT_EQ(c.problem.num_variables(), n * (n + 1) / 2 + 1);
  ASSERT_TRUE(c.margin_index.has_value());
  EXPECT_EQ(c.problem.c(*c.margin_index), -1.0);
  // two dense blocks and one LP block (lambda >= 0)
  int dense = 0, diag = 0;
  for (const auto& b : c.problem.blocks) (b.kind == coevo::sdp::BlockKind::Dense ? dense : diag)++;
  EXPECT_EQ(dense, 2);
  EXPECT_EQ(diag, 1);
  const Vec x = Vec::LinSpaced(c.problem.num_variables(), -1.0, 2.0);
  const auto v = c.values(x);
  EXPECT_NEAR(v[X].trace(), static_cast<double>(n), 1e-12);
  EXPECT_EQ(c.margin(x), x(*c.margin_index));
}

TEST(LmiCompile, RejectsBadInput) {
  lmi::Model m;
  EXPECT_THROW((void)m.symmetric(0, "X"), coevo::invalid_input);
  EXPECT_THROW((void)m.compile(), coevo::invalid_input);  // no constraint
  lmi::Model other;
  const auto Y = other.symmetric(2, "Y");
  EXPECT_THROW((void)m.add_lmi(lmi::Expr(Y), lmi::Sense::PositiveDefinite, "foreign"), coevo::invalid_input);
  const auto X = m.symmetric(2, "X");
  EXPECT_THROW((void)m.add_lmi(lmi::Expr(X) * Mat::Ones(2, 3), lmi::Sense::PositiveDefinite, "not square"),
               coevo::invalid_input);
}

TEST(LmiVerify, ClosedFormLyapunovHoldsAndPerturbationFails) {
  // X solves A'XA - X = -I exactly (vec form): the Lyapunov LMI holds with margin 1.
  const Index n = 4;
  Mat A = random_matrix(n, n, 11);
  A *= 0.8 / Eigen::EigenSolver<Mat>(A).eigenvalues().cwiseAbs().maxCoeff();
  const Mat K = dense_kron(A.transpose(), A.transpose()) - Mat::Identity(n * n, n * n);
  const Vec vecX = K.lu().solve(-Vec(Mat::Identity(n, n).reshaped()));
  const Mat Xs = vecX.reshaped(n, n);
  lmi::Model m;
  const auto X = m.symmetric(n, "X");
  m.add_lmi(A.transpose() * lmi::Expr(X) * A - lmi::Expr(X), lmi::Sense::NegativeDefinite, "lyapunov");
  m.add_lmi(X, lmi::Sense::PositiveDefinite, "X > 0");
  lmi::Values v;
  v.of = {0.5 * (Xs + Xs.transpose())};
  const auto ok = m.verify(v);
  EXPECT_TRUE(ok.verified) << ok.message;
  EXPECT_NEAR(ok.constraints[0].extreme_eigenvalue, -1.0, 1e-10);
  EXPECT_NEAR(ok.margin, std::min(1.0, Eigen::SelfAdjointEigenSolver<Mat>(v.of[0]).eigenvalues()(0)), 1e-10);
  // perturb X along its smallest eigenvector until it is indefinite
  Eigen::SelfAdjointEigenSolver<Mat> es(v.of[0]);
  const Vec u = es.eigenvectors().col(0);
  v.of[0] -= (es.eigenvalues()(0) + 0.1) * u * u.transpose();
  const auto bad = m.verify(v);
  EXPECT_FALSE(bad.verified);
  EXPECT_LT(bad.margin, 0.0);
}

TEST(LmiSolve, OursAndCsdpAgreeOnTheExportedProblem) {
  if (std::system("command -v csdp > /dev/null 2>&1") != 0) GTEST_SKIP() << "csdp not installed";
  const Index n = 5;
  Mat A = random_matrix(n, n, 21);
  A *= 0.9 / Eigen::EigenSolver<Mat>(A).eigenvalues().cwiseAbs().maxCoeff();
  lmi::Model m;
  const auto X = m.symmetric(n, "X");
  m.add_lmi(A.transpose() * lmi::Expr(X) * A - lmi::Expr(X), lmi::Sense::NegativeDefinite, "lyapunov");
  m.add_lmi(X, lmi::Sense::PositiveDefinite, "X > 0");
  m.add_equality(lmi::trace(X), static_cast<double>(n));
  m.maximize_margin();
  const auto ours = lmi::solve(m, lmi::default_backend());
  const auto peer = lmi::solve(m, lmi::csdp_backend());
  ASSERT_TRUE(coevo::is_usable(ours.sdp.status)) << ours.sdp.message;
  ASSERT_TRUE(coevo::is_usable(peer.sdp.status)) << peer.sdp.message;
  EXPECT_TRUE(ours.verification.verified);
  EXPECT_TRUE(peer.verification.verified);
  EXPECT_NEAR(ours.solver_margin, peer.solver_margin, 1e-6 * std::max(1.0, std::abs(peer.solver_margin)));
  EXPECT_NEAR(ours.verification.margin, peer.verification.margin, 1e-6);
  // Both X rebuilt into A'XA - X with Eigen alone (not Model::verify): negative definite, X > 0,
  // trace n, and the two solvers' optimal margins are the same number.
  for (const auto* s : {&ours, &peer}) {
    const Mat Xv = s->values[X];
    const Mat L = A.transpose() * Xv * A - Xv;
    const double lmax = Eigen::SelfAdjointEigenSolver<Mat>(0.5 * (L + L.transpose())).eigenvalues().maxCoeff();
    const double xmin = Eigen::SelfAdjointEigenSolver<Mat>(0.5 * (Xv + Xv.transpose())).eigenvalues().minCoeff();
    EXPECT_LT(lmax, 0.0);
    EXPECT_GT(xmin, 0.0);
    EXPECT_NEAR(Xv.trace(), static_cast<double>(n), 1e-8 * n);
    EXPECT_NEAR(std::min(-lmax, xmin), peer.verification.margin, 1e-6);
  }
}

// The compiled outer-product description (sdp::BlockFactors) of a congruence-shaped LMI with a
// sparse and a dense factor, an off-diagonal block, a scaled identity, the trace elimination and
// the margin: expanded densely here it equals every F_i built from the entries; and the solver
// reaches the same optimum with it as without it.
TEST(LmiCompile, OuterProductFactorsReproduceTheEntries) {
  const Index n = 5, p = 2;
  Mat A = random_matrix(n, n, 31);
  A *= 0.7 / Eigen::EigenSolver<Mat>(A).eigenvalues().cwiseAbs().maxCoeff();
  for (Index i = 0; i < n; ++i)
    for (Index j = 0; j < n; ++j)
      if ((i + 2 * j) % 3 == 0) A(i, j) = 0.0;  // sparse
  const Mat B = random_matrix(n, p, 32);
  const SpMat As = A.sparseView(), Ats = SpMat(A.transpose().sparseView());
  lmi::Model m;
  const auto X = m.symmetric(n, "X");
  const auto lam = m.scalar("lambda");
  const lmi::Expr Xe(X);
  lmi::SymmetricBlocks M({n, p});
  M.set(0, 0, Ats * Xe * As - 0.9 * Xe + 0.3 * lmi::scaled_identity(lam, n));
  M.set(1, 0, B.transpose() * Xe * As);
  M.set(1, 1, B.transpose() * Xe * B - lmi::scaled_identity(lam, p));
  m.add_lmi(M, lmi::Sense::NegativeDefinite, "bounded real");
  m.add_lmi(X, lmi::Sense::PositiveDefinite, "X > 0");
  m.add_nonnegative(lmi::value(lam), false, "lambda >= 0");
  m.add_equality(lmi::trace(X), static_cast<double>(n));
  m.maximize_margin();
  const auto c = m.compile();
  const auto& P = c.problem;
  ASSERT_EQ(P.factors.size(), 2u);  // both dense blocks
  for (const auto& bf : P.factors) {
    const Mat V = Mat(bf.V);
    const Index size = P.blocks[static_cast<std::size_t>(bf.block)].size;
    for (Index i = 1; i <= P.num_variables(); ++i) {
      Mat Fe = Mat::Zero(size, size), Ff = Mat::Zero(size, size);
      for (const auto& e : P.F[static_cast<std::size_t>(i)])
        if (e.block == bf.block) {
          Fe(e.row, e.col) += e.value;
          if (e.row != e.col) Fe(e.col, e.row) += e.value;
        }
      for (const auto& t : bf.terms[static_cast<std::size_t>(i)])
        Ff += 0.5 * t.weight * (V.col(t.a) * V.col(t.b).transpose() + V.col(t.b) * V.col(t.a).transpose());
      EXPECT_LE((Fe - Ff).cwiseAbs().maxCoeff(), 1e-12 * std::max(1.0, Fe.cwiseAbs().maxCoeff()))
          << "F_" << i << " block " << bf.block;
    }
  }
  auto plain = P;
  plain.factors.clear();
  coevo::sdp::Settings factored;
  factored.schur_kernel = coevo::sdp::SchurKernel::Factored;
  const auto with = coevo::sdp::solve(P, factored);
  const auto without = coevo::sdp::solve(plain);
  ASSERT_EQ(with.status, coevo::Status::Solved) << with.message;
  ASSERT_EQ(without.status, coevo::Status::Solved) << without.message;
  EXPECT_NEAR(with.info.primal_objective, without.info.primal_objective,
              1e-7 * std::max(1.0, std::abs(without.info.primal_objective)));
}

}  // namespace
