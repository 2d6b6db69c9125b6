// The quadratic game (compiled for double and long double; definitions in
// gne/detail/quadratic_game_impl.hpp), AffineGame and the shared-constraint checks
// (gne/quadratic_game.hpp).
#include "coevo/gne/quadratic_game.hpp"

#include <atomic>
#include <cstdint>

#include <Eigen/Eigenvalues>
#include <Eigen/SVD>
#include <cmath>

#include "coevo/core/errors.hpp"
#include "coevo/core/validate.hpp"
#include "coevo/linalg/symmetric_eigen.hpp"

namespace coevo::gne {

namespace {
[[noreturn]] void fail(const std::string& s) { throw invalid_input(s); }

using linalg::lambda_max_sym;  // of a symmetric PSD matrix
}  // namespace

void SharedConstraints::validate(Index p, Index n) const {
  auto check = [&](const SpMat& Cm, const Vec& dv, const SpMat& Em, const char* cn, const char* dn,
                   const char* en) {
    if (dv.size() == 0 && Cm.rows() == 0) return;
    if (Cm.rows() != dv.size() || Cm.cols() != p)
      fail(std::string("shared constraints: ") + cn + " must be " + std::to_string(dv.size()) + " x " +
           std::to_string(p) + " (rows of " + dn + " x decision variables), got " + std::to_string(Cm.rows()) +
           " x " + std::to_string(Cm.cols()));
    if (Em.cols() > 0 && (Em.rows() != dv.size() || Em.cols() != n))
      fail(std::string("shared constraints: ") + en + " must be " + std::to_string(dv.size()) + " x " +
           std::to_string(n) + " (rows x state dimension), got " + std::to_string(Em.rows()) + " x " +
           std::to_string(Em.cols()));
    validate::finite(Cm, cn);
    validate::finite(dv, dn);
    if (Em.cols() > 0) validate::finite(Em, en);
  };
  check(C, d, E, "C", "d", "E");
  check(C_eq, d_eq, E_eq, "C_eq", "d_eq", "E_eq");
  for (const auto& g : nonlinear)
    if (!g.value || !g.gradient) fail("shared constraints: nonlinear constraint '" + g.name + "' needs value and gradient");
}

std::uint64_t detail::next_shared_revision() {
  static std::atomic<std::uint64_t> revisions{0};
  return ++revisions;
}

template struct BasicWeight<double>;
template struct BasicWeight<long double>;
template class BasicQuadraticGame<double>;
template class BasicQuadraticGame<long double>;

MonotonicityConstants constants_of_jacobian(const Mat& J) {
  MonotonicityConstants c;
  if (J.rows() == 0) return c;
  const Mat S = 0.5 * (J + J.transpose());
  Eigen::SelfAdjointEigenSolver<Mat> es(S, Eigen::EigenvaluesOnly);
  c.eta = es.eigenvalues().minCoeff();
  c.ell = std::sqrt(std::max(0.0, lambda_max_sym(J.transpose() * J)));
  c.exact = true;
  return c;
}

// ---------------------------------------------------------------------------------------------
AffineGame::AffineGame(Mat M, Vec q, std::vector<Index> block_sizes, Mat E_F)
    : m_M(std::move(M)), m_E(std::move(E_F)), m_q(std::move(q)), m_sizes(std::move(block_sizes)) {
  validate::square(m_M, "AffineGame: M");
  validate::finite(m_M, "AffineGame: M");
  if (m_q.size() != m_M.rows()) fail("AffineGame: q must have size " + std::to_string(m_M.rows()) + ", got " + std::to_string(m_q.size()));
  validate::finite(m_q, "AffineGame: q");
  if (m_E.size() == 0) m_E = Mat::Zero(m_M.rows(), 0);
  if (m_E.rows() != m_M.rows()) fail("AffineGame: E_F must have " + std::to_string(m_M.rows()) + " rows");
  Index s = 0;
  for (Index b : m_sizes) {
    if (b < 1) fail("AffineGame: every block size must be >= 1");
    m_offsets.push_back(s);
    s += b;
  }
  if (s != m_M.rows()) fail("AffineGame: the block sizes sum to " + std::to_string(s) + ", but M is " + std::to_string(m_M.rows()) + " x " + std::to_string(m_M.rows()));
  for (std::size_t i = 0; i < m_sizes.size(); ++i) {
    const Index o = m_offsets[i], b = m_sizes[i];
    validate::symmetric(Mat(m_M.block(o, o, b, b)), "AffineGame: diagonal block " + std::to_string(i) + " of M (a cost exists only if it is symmetric)", 1e-12);
    // paper standing:basic (i): J_i convex in y_i, i.e. M_ii PSD
    validate::positive_semidefinite(Mat(m_M.block(o, o, b, b)), "AffineGame: diagonal block " + std::to_string(i) + " of M (standing:basic (i): J_i convex in y_i)");
  }
  for (Index b : m_sizes) {
    const double inf = std::numeric_limits<double>::infinity();
    m_local.add(Box{Vec::Constant(b, -inf), Vec::Constant(b, inf)});
  }
}

void AffineGame::set_local_set(ProductSet Y) {
  if (Y.dimension() != dimension())
    fail("AffineGame::set_local_set: the set has dimension " + std::to_string(Y.dimension()) + ", the game " + std::to_string(dimension()));
  m_local = std::move(Y);
}

void AffineGame::pseudo_gradient(const Vec& y, const Vec& x, Vec& out) const {
  if (y.size() != dimension()) fail("AffineGame::pseudo_gradient: y must have size " + std::to_string(dimension()));
  out.noalias() = m_M * y + m_q;
  if (m_E.cols() > 0) out.noalias() += m_E * x;
}

double AffineGame::cost(Index i, const Vec& y, const Vec& x) const {
  const Index o = block_offset(i), b = block_size(i);
  Vec lin = m_M.middleRows(o, b) * y - m_M.block(o, o, b, b) * y.segment(o, b) + m_q.segment(o, b);
  if (m_E.cols() > 0) lin += m_E.middleRows(o, b) * x;
  const auto yi = y.segment(o, b);
  return 0.5 * yi.dot(m_M.block(o, o, b, b) * yi) + yi.dot(lin);
}

Mat AffineGame::agent_hessian(Index i) const {
  const Index o = block_offset(i), b = block_size(i);
  const Mat H = m_M.block(o, o, b, b);
  return 0.5 * (H + H.transpose());
}

MonotonicityConstants AffineGame::constants() const {
  MonotonicityConstants c = constants_of_jacobian(m_M);
  if (m_E.cols() > 0) c.theta = std::sqrt(std::max(0.0, lambda_max_sym(m_E * m_E.transpose())));
  return c;
}

}  // namespace coevo::gne
