// Definitions for gne/quadratic_game.hpp (included at its bottom; compiled for double and
// long double in src/gne/quadratic_game.cpp).
#pragma once
#include <Eigen/Eigenvalues>
#include <cmath>
#include <string>
#include <utility>
#include <vector>

#include "coevo/core/errors.hpp"
#include "coevo/core/validate.hpp"
#include "coevo/linalg/symmetric_eigen.hpp"

namespace coevo::gne {

namespace detail {
// B' Q B (m x m) without forming n x n matrices for scalar/diagonal Q.
template <typename Real>
MatX<Real> btqb(const SpMatX<Real>& B, const BasicWeight<Real>& Q) {
  using Mat = MatX<Real>;
  using Kind = WeightKind;
  switch (Q.kind) {
    case Kind::Scalar: return Q.s * Mat(B.transpose() * B);
    case Kind::Diagonal: {
      const SpMatX<Real> QB = Q.diag.asDiagonal() * B;
      return Mat(B.transpose() * QB);
    }
    case Kind::Dense: return B.transpose() * (Q.dense * B);
  }
  return {};
}
[[noreturn]] inline void qg_fail(const std::string& s) { throw invalid_input(s); }
}  // namespace detail

// ---------------------------------------------------------------------------------------------
template <typename Real>
void BasicWeight<Real>::apply(const Vec& v, Vec& out) const {
  switch (kind) {
    case Kind::Scalar: out = s * v; break;
    case Kind::Diagonal: out = diag.cwiseProduct(v); break;
    case Kind::Dense: out.noalias() = dense * v; break;
  }
}

template <typename Real>
BasicQuadraticGame<Real>::BasicQuadraticGame(SpMat A, SpMat B) : m_A(std::move(A)), m_B(std::move(B)) {
  validate::square(m_A, "QuadraticGame: A");
  if (m_B.rows() != m_A.rows())
    detail::qg_fail("QuadraticGame: B must have " + std::to_string(m_A.rows()) + " rows (the rows of A), got " +
         std::to_string(m_B.rows()));
  validate::finite(coevo::SpMat(m_A.template cast<double>()), "QuadraticGame: A");
  validate::finite(coevo::SpMat(m_B.template cast<double>()), "QuadraticGame: B");
  m_A.makeCompressed();
  m_B.makeCompressed();
}

template <typename Real>
void BasicQuadraticGame<Real>::add_agent(Agent a) {
  const Index n = m_A.rows(), m = m_B.cols();
  const std::string who = a.name.empty() ? "agent " + std::to_string(m_agents.size()) : a.name;
  a.name = who;
  const Index pi = a.K.cols();
  if (pi < 1) detail::qg_fail("QuadraticGame::add_agent(" + who + "): K_i must have >= 1 column");
  validate::dimensions(a.K, m, pi, "QuadraticGame::add_agent(" + who + "): K_i");
  validate::finite(a.K, "K_i of " + who);
  if (a.xbar.size() != n)
    detail::qg_fail("QuadraticGame::add_agent(" + who + "): xbar_i must have size n = " + std::to_string(n) + ", got " +
         std::to_string(a.xbar.size()));
  validate::finite(a.xbar, "xbar_i of " + who);
  if (a.R.size() == 0) a.R = Mat::Zero(pi, pi);
  validate::dimensions(a.R, pi, pi, "QuadraticGame::add_agent(" + who + "): R_i");
  validate::symmetric(coevo::Mat(a.R.template cast<double>()), "R_i of " + who);
  if (a.r.size() == 0) a.r = Vec::Zero(pi);
  if (a.r.size() != pi) detail::qg_fail("QuadraticGame::add_agent(" + who + "): r_i must have size " + std::to_string(pi));
  switch (a.Q.kind) {
    case WeightKind::Scalar:
      if (!(a.Q.s >= 0) || !std::isfinite(a.Q.s))
        detail::qg_fail("Q_i of " + who + " must be a finite scalar >= 0, got " + std::to_string(static_cast<double>(a.Q.s)));
      break;
    case WeightKind::Diagonal:
      if (a.Q.diag.size() != n) detail::qg_fail("diagonal Q_i of " + who + " must have size n = " + std::to_string(n));
      validate::finite(a.Q.diag, "Q_i of " + who);
      if (a.Q.diag.minCoeff() < 0) detail::qg_fail("diagonal Q_i of " + who + " must be >= 0");
      m_all_scalar = false;
      break;
    case WeightKind::Dense:
      validate::dimensions(a.Q.dense, n, n, "dense Q_i of " + who);
      validate::positive_semidefinite(coevo::Mat(a.Q.dense.template cast<double>()), "Q_i of " + who);
      m_all_scalar = false;
      break;
  }
  validate::finite(a.R, "R_i of " + who);
  validate::finite(a.r, "r_i of " + who);
  // paper standing:basic (i): J_i(., y_-i, x) convex, i.e. its Hessian H_i = K_i' B' Q_i B K_i + R_i is PSD
  validate::positive_semidefinite(coevo::Mat((a.K.transpose() * detail::btqb(m_B, a.Q) * a.K + a.R).template cast<double>()),
                                  "H_i = K_i' B' Q_i B K_i + R_i of " + who + " (standing:basic (i): J_i convex in y_i)");
  if (gne::dimension(a.local) != pi)
    detail::qg_fail("QuadraticGame::add_agent(" + who + "): the local set has dimension " + std::to_string(gne::dimension(a.local)) +
         ", but K_i has " + std::to_string(pi) + " columns");
  m_local.add(a.local, who);
  Vec qx;
  a.Q.apply(a.xbar, qx);
  m_Btxbar.push_back(m_B.transpose() * qx);
  m_offsets.push_back(m_p);
  m_p += pi;
  m_agents.push_back(std::move(a));
  invalidate();
}

template <typename Real>
void BasicQuadraticGame<Real>::add_shared_rows(const coevo::SpMat& C, const coevo::Vec& d, const coevo::SpMat& E,
                                               std::vector<std::string> names) {
  using SpMat = coevo::SpMat;
  using Vec = coevo::Vec;
  using Triplet = coevo::Triplet;
  SharedConstraints s;
  s.C = C, s.d = d, s.E = E;
  s.validate(m_p, m_A.rows());
  auto stack = [](const SpMat& top, const SpMat& bot, Index cols) {
    SpMat out(top.rows() + bot.rows(), cols);
    std::vector<Triplet> t;
    for (int k = 0; k < top.outerSize(); ++k)
      for (SpMat::InnerIterator it(top, k); it; ++it) t.emplace_back(it.row(), it.col(), it.value());
    for (int k = 0; k < bot.outerSize(); ++k)
      for (SpMat::InnerIterator it(bot, k); it; ++it) t.emplace_back(static_cast<int>(top.rows()) + it.row(), it.col(), it.value());
    out.setFromTriplets(t.begin(), t.end());
    return out;
  };
  const Index l0 = m_user.rows();
  SpMat Etop = m_user.E.cols() > 0 ? m_user.E : SpMat(l0, m_A.rows());
  SpMat Ebot = E.cols() > 0 ? E : SpMat(d.size(), m_A.rows());
  m_user.C = stack(m_user.C.cols() > 0 ? m_user.C : SpMat(l0, m_p), C, m_p);
  m_user.E = stack(Etop, Ebot, m_A.rows());
  Vec dd(l0 + d.size());
  dd << m_user.d, d;
  m_user.d = dd;
  for (Index k = 0; k < d.size(); ++k)
    m_user.names.push_back(k < static_cast<Index>(names.size()) ? names[static_cast<std::size_t>(k)]
                                                                : "shared row " + std::to_string(l0 + k));
  m_shared_valid = false;
}

template <typename Real>
void BasicQuadraticGame<Real>::add_shared_equalities(const coevo::SpMat& C_eq, const coevo::Vec& d_eq,
                                                     const coevo::SpMat& E_eq) {
  if (m_user.rows_eq() > 0) detail::qg_fail("QuadraticGame::add_shared_equalities: equalities were already set");
  SharedConstraints s;
  s.C_eq = C_eq, s.d_eq = d_eq, s.E_eq = E_eq;
  s.validate(m_p, m_A.rows());
  m_user.C_eq = C_eq, m_user.d_eq = d_eq, m_user.E_eq = E_eq;
  m_shared_valid = false;
}

template <typename Real>
void BasicQuadraticGame<Real>::set_next_state_bounds(coevo::Vec lower, coevo::Vec upper) {
  const Index n = m_A.rows();
  if (lower.size() != n || upper.size() != n)
    detail::qg_fail("QuadraticGame::set_next_state_bounds: lower and upper must have size n = " + std::to_string(n));
  for (Index k = 0; k < n; ++k)
    if (std::isnan(lower(k)) || std::isnan(upper(k)) || lower(k) > upper(k))
      detail::qg_fail("QuadraticGame::set_next_state_bounds: empty or NaN bounds at state " + std::to_string(k));
  m_state_bounds = std::make_pair(std::move(lower), std::move(upper));
  m_shared_valid = false;
}

template <typename Real>
void BasicQuadraticGame<Real>::set_gain(Index i, Mat K_i) {
  auto& a = m_agents.at(static_cast<std::size_t>(i));
  validate::dimensions(K_i, a.K.rows(), a.K.cols(), "QuadraticGame::set_gain: K_i");
  validate::finite(K_i, "QuadraticGame::set_gain: K_i");
  a.K = std::move(K_i);
  invalidate();
}

template <typename Real>
void BasicQuadraticGame<Real>::set_target(Index i, Vec xbar_i) {
  auto& a = m_agents.at(static_cast<std::size_t>(i));
  if (xbar_i.size() != m_A.rows()) detail::qg_fail("QuadraticGame::set_target: xbar_i must have size n");
  validate::finite(xbar_i, "QuadraticGame::set_target: xbar_i");
  a.xbar = std::move(xbar_i);
  Vec qx;
  a.Q.apply(a.xbar, qx);
  m_Btxbar[static_cast<std::size_t>(i)] = m_B.transpose() * qx;
  m_cache_valid = false;
}

template <typename Real>
void BasicQuadraticGame<Real>::invalidate() const {
  m_shared_valid = false;
  m_constants.reset();
  m_J.reset();
  m_cache_valid = false;
}

template <typename Real>
auto BasicQuadraticGame<Real>::BK() const -> SpMat {
  // B K = [B K_1, ..., B K_N]; K_i is small and dense.
  SpMat out(m_A.rows(), m_p);
  std::vector<Triplet> t;
  for (std::size_t i = 0; i < m_agents.size(); ++i) {
    const Mat& K = m_agents[i].K;
    for (Index c = 0; c < K.cols(); ++c) {
      Vec col = Vec::Zero(m_A.rows());
      bool any = false;
      for (Index r = 0; r < K.rows(); ++r)
        if (K(r, c) != Real(0)) {
          col += K(r, c) * m_B.col(r);
          any = true;
        }
      if (!any) continue;
      for (Index k = 0; k < col.size(); ++k)
        if (col(k) != Real(0)) t.emplace_back(static_cast<int>(k), static_cast<int>(m_offsets[i] + c), col(k));
    }
  }
  out.setFromTriplets(t.begin(), t.end());
  return out;
}

template <typename Real>
const SharedConstraints& BasicQuadraticGame<Real>::shared_constraints() const {
  if (m_shared_valid) return m_shared;
  m_shared = m_user;
  if (m_shared.C.cols() == 0) m_shared.C = coevo::SpMat(0, m_p);
  if (m_shared.E.cols() == 0) m_shared.E = coevo::SpMat(m_shared.rows(), m_A.rows());
  if (m_state_bounds) {
    // lower <= A x + BK y <= upper  <=>  BK y <= upper - A x,  -BK y <= A x - lower
    using SpMat = coevo::SpMat;  // the shared rows are double (exact for double data)
    using Triplet = coevo::Triplet;
    const auto& [lo, hi] = *m_state_bounds;
    const SpMat bk = BK().template cast<double>();
    const SpMat bkr = bk.transpose();  // p x n: column k is row k of BK
    std::vector<Triplet> tc, te;
    std::vector<double> dd;
    const Index l0 = m_shared.rows();
    for (int k = 0; k < m_shared.C.outerSize(); ++k)
      for (SpMat::InnerIterator it(m_shared.C, k); it; ++it) tc.emplace_back(it.row(), it.col(), it.value());
    for (int k = 0; k < m_shared.E.outerSize(); ++k)
      for (SpMat::InnerIterator it(m_shared.E, k); it; ++it) te.emplace_back(it.row(), it.col(), it.value());
    for (Index k = 0; k < l0; ++k) dd.push_back(m_shared.d(k));
    int row = static_cast<int>(l0);
    const SpMat At = SpMat(m_A.template cast<double>()).transpose();  // column k = row k of A
    auto add = [&](Index k, double sign, double rhs, const std::string& nm) {
      for (SpMat::InnerIterator it(bkr, static_cast<int>(k)); it; ++it) tc.emplace_back(row, it.row(), sign * it.value());
      for (SpMat::InnerIterator it(At, static_cast<int>(k)); it; ++it) te.emplace_back(row, it.row(), -sign * it.value());
      dd.push_back(rhs);
      m_shared.names.push_back(nm);
      ++row;
    };
    for (Index k = 0; k < lo.size(); ++k) {
      if (std::isfinite(hi(k))) add(k, 1.0, hi(k), "next state x+[" + std::to_string(k) + "] <= upper");
      if (std::isfinite(lo(k))) add(k, -1.0, -lo(k), "next state x+[" + std::to_string(k) + "] >= lower");
    }
    m_shared.C = SpMat(row, m_p);
    m_shared.C.setFromTriplets(tc.begin(), tc.end());
    m_shared.E = SpMat(row, m_A.rows());
    m_shared.E.setFromTriplets(te.begin(), te.end());
    m_shared.d = Eigen::Map<const coevo::Vec>(dd.data(), static_cast<Index>(dd.size()));
  }
  m_shared.revision = detail::next_shared_revision();  // new content: projectors set up on the old one rebuild
  m_shared_valid = true;
  return m_shared;
}

template <typename Real>
void BasicQuadraticGame<Real>::state_offset(const Vec& x) const {
  if (x.size() != m_A.rows())
    detail::qg_fail("QuadraticGame: the state x must have size n = " + std::to_string(m_A.rows()) + ", got " + std::to_string(x.size()));
  if (m_cache_valid && m_cache_x.size() == x.size() && m_cache_x == x) return;
  m_cache_x = x;
  m_cache_Ax = m_A * x;
  m_cache_valid = true;
  m_cache_F0.resize(0);
}

template <typename Real>
auto BasicQuadraticGame<Real>::input(const Vec& y) const -> Vec {
  Vec u = Vec::Zero(m_B.cols());
  for (std::size_t i = 0; i < m_agents.size(); ++i)
    u.noalias() += m_agents[i].K * y.segment(m_offsets[i], m_agents[i].K.cols());
  return u;
}

template <typename Real>
auto BasicQuadraticGame<Real>::next_state(const Vec& y, const Vec& x) const -> Vec {
  state_offset(x);
  return m_cache_Ax + m_B * input(y);
}

// paper eq:costfun_new: F_i = K_i' B' Q_i (A x + B K y - xbar_i) + R_i y_i + r_i
template <typename Real>
void BasicQuadraticGame<Real>::pseudo_gradient(const Vec& y, const Vec& x, Vec& out) const {
  if (y.size() != m_p) detail::qg_fail("QuadraticGame::pseudo_gradient: y must have size p = " + std::to_string(m_p) + ", got " + std::to_string(y.size()));
  state_offset(x);
  const bool dense = static_cast<double>(m_p) * static_cast<double>(m_p) <=
                     m_dense_factor * static_cast<double>(m_B.nonZeros() + m_A.rows());
  if (!dense) {
    pseudo_gradient_sparse(y, out);
    return;
  }
  if (!m_J) m_J = jacobian_y();
  if (m_cache_F0.size() != m_p) pseudo_gradient_sparse(Vec::Zero(m_p), m_cache_F0);
  out = m_cache_F0;
  out.noalias() += *m_J * y;
}

template <typename Real>
void BasicQuadraticGame<Real>::pseudo_gradient_sparse(const Vec& y, Vec& out) const {
  out.resize(m_p);
  m_u = input(y);
  m_v = m_cache_Ax;
  m_v.noalias() += m_B * m_u;  // A x + B K y
  if (m_all_scalar) m_t.noalias() = m_B.transpose() * m_v;
  for (std::size_t i = 0; i < m_agents.size(); ++i) {
    const auto& a = m_agents[i];
    Vec g;
    if (m_all_scalar) {
      g = a.Q.s * m_t - m_Btxbar[i];
    } else {
      a.Q.apply(m_v, m_w);
      g.noalias() = m_B.transpose() * m_w;
      g -= m_Btxbar[i];
    }
    const auto yi = y.segment(m_offsets[i], a.K.cols());
    out.segment(m_offsets[i], a.K.cols()).noalias() = a.K.transpose() * g + a.R * yi + a.r;
  }
}

template <typename Real>
Real BasicQuadraticGame<Real>::cost(Index i, const Vec& y, const Vec& x) const {
  const auto& a = m_agents.at(static_cast<std::size_t>(i));
  const Vec e = next_state(y, x) - a.xbar;
  Vec qe;
  a.Q.apply(e, qe);
  const auto yi = y.segment(m_offsets[static_cast<std::size_t>(i)], a.K.cols());
  return Real(0.5) * e.dot(qe) + Real(0.5) * yi.dot(a.R * yi) + a.r.dot(yi);
}

template <typename Real>
auto BasicQuadraticGame<Real>::agent_hessian(Index i) const -> Mat {
  const auto& a = m_agents.at(static_cast<std::size_t>(i));
  return a.K.transpose() * detail::btqb(m_B, a.Q) * a.K + a.R;
}

template <typename Real>
auto BasicQuadraticGame<Real>::jacobian_y() const -> Mat {
  if (m_J) return *m_J;
  Mat J(m_p, m_p);
  for (std::size_t i = 0; i < m_agents.size(); ++i) {
    const auto& a = m_agents[i];
    const Mat G = a.K.transpose() * detail::btqb(m_B, a.Q);  // p_i x m
    for (std::size_t j = 0; j < m_agents.size(); ++j)
      J.block(m_offsets[i], m_offsets[j], a.K.cols(), m_agents[j].K.cols()) = G * m_agents[j].K;
    J.block(m_offsets[i], m_offsets[i], a.K.cols(), a.K.cols()) += a.R;
  }
  return J;
}

template <typename Real>
MonotonicityConstants BasicQuadraticGame<Real>::constants() const {
  if (m_constants) return *m_constants;
  if (!m_J) m_J = jacobian_y();
  MonotonicityConstants c = constants_of_jacobian(coevo::Mat(m_J->template cast<double>()));  // double suffices for steps
  // theta = ||T||_2, T = col(K_i' B' Q_i A) (p x n); ||T||^2 = lambda_max(T T'), T T' is p x p:
  // (T T')_{ij} = K_i' (A' Q_i B)' (A' Q_j B) K_j with Z_i = A' Q_i B (n x m, sparse for
  // scalar/diagonal Q).
  const Index N = num_agents();
  std::vector<SpMat> Z(static_cast<std::size_t>(N));
  const SpMat At = m_A.transpose();
  for (Index i = 0; i < N; ++i) {
    const auto& Q = m_agents[static_cast<std::size_t>(i)].Q;
    switch (Q.kind) {
      case WeightKind::Scalar: Z[static_cast<std::size_t>(i)] = Q.s * (At * m_B); break;
      case WeightKind::Diagonal: {
        const SpMat QB = Q.diag.asDiagonal() * m_B;
        Z[static_cast<std::size_t>(i)] = At * QB;
        break;
      }
      case WeightKind::Dense: Z[static_cast<std::size_t>(i)] = (Mat(At) * (Q.dense * m_B)).sparseView(); break;
    }
  }
  Mat TT(m_p, m_p);
  for (Index i = 0; i < N; ++i)
    for (Index j = i; j < N; ++j) {
      const auto& ai = m_agents[static_cast<std::size_t>(i)];
      const auto& aj = m_agents[static_cast<std::size_t>(j)];
      const Mat G = Mat(Z[static_cast<std::size_t>(i)].transpose() * Z[static_cast<std::size_t>(j)]);
      const Mat blk = ai.K.transpose() * G * aj.K;
      TT.block(block_offset(i), block_offset(j), ai.K.cols(), aj.K.cols()) = blk;
      TT.block(block_offset(j), block_offset(i), aj.K.cols(), ai.K.cols()) = blk.transpose();
    }
  c.theta = std::sqrt(std::max(0.0, linalg::lambda_max_sym(coevo::Mat(TT.template cast<double>()))));
  c.exact = true;
  m_constants = c;
  return c;
}


}  // namespace coevo::gne
