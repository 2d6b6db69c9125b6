// Definitions of CoEvolution<Game, Solver> (included at the bottom of coevolution.hpp).
#pragma once
#include <Eigen/LU>
#include <cmath>
#include <sstream>
#include <type_traits>

#include "coevo/core/errors.hpp"
#include "coevo/core/log.hpp"
#include "coevo/core/timer.hpp"
#include "coevo/dynamics/lti.hpp"
#include "coevo/gne/best_response.hpp"
#include "coevo/gne/residuals.hpp"

namespace coevo::coevolution {
namespace detail {

/// Rows of the shared inequalities that depend on the state (a nonzero in E).
inline std::vector<Index> state_dependent_rows(const gne::SharedConstraints& S) {
  std::vector<Index> rows;
  if (S.E.rows() == 0 || S.E.cols() == 0) return rows;
  std::vector<char> dep(static_cast<std::size_t>(S.rows()), 0);
  for (int k = 0; k < S.E.outerSize(); ++k)
    for (SpMat::InnerIterator it(S.E, k); it; ++it)
      if (it.value() != 0.0) dep[static_cast<std::size_t>(it.row())] = 1;
  for (Index r = 0; r < S.rows(); ++r)
    if (dep[static_cast<std::size_t>(r)]) rows.push_back(r);
  return rows;
}

/// The state-dependent rows of C with equal columns merged: column j of C[rows, :] is column
/// group[j] of Cu, so C[rows, :] y = Cu s with s_g = sum of y_j over the columns j of group g. In
/// the market game the rows are +-B K with K_i = omega I for every firm: the N columns of one
/// influencer are equal, and Cu has nnz(C) / N entries. Built once per run (O(nnz(C))).
struct MergedRows {
  SpMat Cu;                 ///< rows.size() x groups
  std::vector<Index> group;  ///< group of each column of C
};

inline MergedRows merge_equal_columns(const gne::SharedConstraints& S, const std::vector<Index>& rows) {
  MergedRows m;
  const Index p = S.C.cols();
  m.group.assign(static_cast<std::size_t>(p), -1);
  if (rows.empty()) return m;
  std::vector<Index> local(static_cast<std::size_t>(S.rows()), -1);  // row of C -> row of Cu
  for (std::size_t k = 0; k < rows.size(); ++k) local[static_cast<std::size_t>(rows[k])] = static_cast<Index>(k);
  // column a equals column b on `rows` (entries in storage order, explicit zeros skipped)
  auto next = [&](SpMat::InnerIterator& it) {
    while (it && (local[static_cast<std::size_t>(it.row())] < 0 || it.value() == 0.0)) ++it;
  };
  auto equal = [&](Index a, Index b) {
    SpMat::InnerIterator ia(S.C, static_cast<int>(a)), ib(S.C, static_cast<int>(b));
    for (next(ia), next(ib); ia && ib; ++ia, ++ib, next(ia), next(ib))
      if (ia.row() != ib.row() || ia.value() != ib.value()) return false;
    return !ia && !ib;
  };
  std::vector<Index> reps;  // first column of each group
  for (Index j = 0; j < p; ++j) {
    Index g = -1;
    for (std::size_t r = 0; r < reps.size() && g < 0; ++r)
      if (equal(reps[r], j)) g = static_cast<Index>(r);
    if (g < 0) {
      g = static_cast<Index>(reps.size());
      reps.push_back(j);
    }
    m.group[static_cast<std::size_t>(j)] = g;
  }
  // Cu column by column (the local rows increase with the rows of C: sorted storage)
  m.Cu.resize(static_cast<Index>(rows.size()), static_cast<Index>(reps.size()));
  Index total = 0;
  for (Index j : reps) total += S.C.col(j).nonZeros();
  m.Cu.reserve(total);
  for (std::size_t g = 0; g < reps.size(); ++g) {
    m.Cu.startVec(static_cast<Index>(g));
    SpMat::InnerIterator it(S.C, static_cast<int>(reps[g]));
    for (next(it); it; ++it, next(it))
      m.Cu.insertBack(local[static_cast<std::size_t>(it.row())], static_cast<Index>(g)) = it.value();
  }
  m.Cu.finalize();
  return m;
}

/// A state-dependent row with slack <= tol (1 + |d + E x|) at (y, x): C y through the merged
/// columns (one pass over nnz(C) / N entries instead of nnz(C)).
template <typename Real>
bool any_active(const gne::SharedConstraints& S, const std::vector<Index>& rows, const MergedRows& merged,
                const VecX<Real>& y, const VecX<Real>& x, double tol) {
  using std::abs;
  if (rows.empty()) return false;
  VecX<Real> rhs;
  S.rhs(x, rhs);
  VecX<Real> s = VecX<Real>::Zero(merged.Cu.cols());
  for (Index j = 0; j < y.size(); ++j) s(merged.group[static_cast<std::size_t>(j)]) += y(j);
  const VecX<Real> Cy = merged.Cu.template cast<Real>() * s;
  for (std::size_t k = 0; k < rows.size(); ++k) {
    const Index r = rows[k];
    if (rhs(r) - Cy(static_cast<Index>(k)) <= static_cast<Real>(tol) * (1 + abs(rhs(r)))) return true;
  }
  return false;
}

/// x* = (I - A)^{-1} b (paper def:e_GNEP (i)): CHOLMOD / sparse LU in double, a dense LU in
/// another scalar (small systems: the extended-precision runs); `method` names the route.
template <typename Real>
VecX<Real> steady_state(const SpMatX<Real>& A, const VecX<Real>& b, std::string& method) {
  if constexpr (std::is_same_v<Real, double>) {
    const dynamics::SteadyStateSolver ss(A);
    method = ss.method_name();
    return ss.solve(b);
  } else {
    const Index n = A.rows();
    const MatX<Real> IA = MatX<Real>::Identity(n, n) - MatX<Real>(A);
    method = "dense_lu";
    return Eigen::PartialPivLU<MatX<Real>>(IA).solve(b);
  }
}

}  // namespace detail

template <DynamicGame Game, gne::SolverFor<Game> Solver>
auto CoEvolution<Game, Solver>::run(const Vec& x0, const Vec& y0) & -> const Result& {
  if (auto err = m_settings.validate()) throw invalid_input("coevolution::Settings: " + *err);
  const Index n = m_game.state_dimension();
  if (x0.size() != n || !x0.allFinite()) {
    std::ostringstream os;
    os << "CoEvolution::run: x0 must be finite with " << n << " entries, got " << x0.size();
    throw invalid_input(os.str());
  }
  Timer timer;
  m_result = Result{};
  Result& R = m_result;
  const gne::SharedConstraints& S = m_game.shared_constraints();
  const std::vector<Index> dep_rows = detail::state_dependent_rows(S);
  const detail::MergedRows merged = detail::merge_equal_columns(S, dep_rows);

  Vec x = x0;
  Vec y = y0;
  std::vector<Vec> xs;  // for the rate fit (always kept: n scalars per step)
  for (int k = 0;; ++k) {
    // paper alg:two_layer, GNE computation: y_k = GNE(x_k), warm-started
    const gne::BasicResult<Real>& g = y.size() ? m_solver.solve(m_game, x, y) : m_solver.solve(m_game, x);
    BasicStepRecord<Real> rec;
    rec.k = k;
    rec.gne_status = g.status;
    rec.gne_iterations = g.info.iterations;
    rec.gne_residual = g.info.natural_residual;
    R.total_gne_iterations += g.info.iterations;
    if (!is_usable(g.status)) {
      R.status = g.status;
      R.message = "GNE(x_" + std::to_string(k) + ") failed: " + g.message;
      R.steps = k;
      R.x_final = x;
      R.y_final = y;
      if (m_settings.record_trajectory) {
        rec.x = x;
        R.trajectory.push_back(std::move(rec));
      }
      R.time_s = timer.seconds();
      return R;
    }
    y = g.y;
    rec.state_constraint_active = detail::any_active(S, dep_rows, merged, y, x, m_settings.active_tol);
    if (rec.state_constraint_active && !R.state_constraint_active) {
      R.state_constraint_active = true;
      R.first_active_step = k;
    }
    // paper alg:two_layer, control deployment: x_{k+1} = A x_k + B K y_k
    const Vec x_next = m_game.next_state(y, x);
    const Real step_norm = (x_next - x).norm();
    rec.step_norm = static_cast<double>(step_norm);
    xs.push_back(x);
    if (m_settings.record_trajectory) {
      rec.x = x;
      rec.y = y;
    }
    const bool done = step_norm <= static_cast<Real>(m_settings.eps);
    if (m_settings.verbose)
      log_stream(m_settings.log) << "step " << k << "  ||x_{k+1} - x_k|| " << rec.step_norm << "  GNE "
                                 << coevo::to_string(rec.gne_status) << " in " << rec.gne_iterations
                                 << " iterations, residual " << rec.gne_residual
                                 << (rec.state_constraint_active ? "  (state-dependent row active)" : "") << '\n';
    const bool more = !m_settings.callback || m_settings.callback(rec);
    R.trajectory.push_back(std::move(rec));
    if (done) {
      R.converged = true;
      R.status = Status::Solved;
      R.steps = k;
      std::ostringstream os;
      os << "converged: ||x_{k+1} - x_k|| <= " << m_settings.eps << " at step " << k;
      R.message = os.str();
      break;
    }
    const bool out_of_time = timer.seconds() > m_settings.time_limit_s;
    if (k + 1 >= m_settings.max_iter || !more || out_of_time) {
      R.steps = k + 1;
      if (!more) {
        R.status = Status::Interrupted;
        R.message = "stopped by the callback after step " + std::to_string(k);
      } else if (out_of_time) {
        R.status = Status::TimeLimit;
        std::ostringstream os;
        os << "time_limit_s = " << m_settings.time_limit_s << " reached after " << k + 1 << " steps";
        R.message = os.str();
      } else {
        R.status = Status::MaxIterations;
        R.message = "max_iter = " + std::to_string(m_settings.max_iter) + " steps reached";
      }
      x = x_next;
      xs.push_back(x);
      break;
    }
    x = x_next;
  }
  R.x_final = x;
  R.y_final = y;

  // Observed rate: e_k = ||x_k - x_K||, fit over the steps well above the final accuracy.
  std::vector<double> e;
  for (const Vec& xk : xs) e.push_back(static_cast<double>((xk - R.x_final).norm()));
  if (!e.empty()) e.pop_back();  // e_K = 0
  // x_K is within ~eps / (1 - rate) of x*: keep the points four orders above that.
  const double floor = std::max(1e4 * m_settings.eps, 1e-12 * (e.empty() ? 0.0 : e.front()));
  R.observed_rate = observed_rate(e, floor, &R.max_step_ratio);

  // Definition def:e_GNEP at x* = (I - A)^{-1} B K y_K.
  if (m_settings.check_equilibrium && R.converged) {
    BasicEquilibriumCheck<Real>& C = R.equilibrium;
    C.x_star = detail::steady_state<Real>(m_game.A(), Vec(m_game.B() * m_game.input(y)),
                                          C.steady_state_method);  // paper def:e_GNEP (i)
    const gne::BasicResult<Real>& g = m_solver.solve(m_game, C.x_star, y);
    if (is_usable(g.status)) {
      C.y_star = g.y;
      C.steady_state_residual = static_cast<double>((m_game.next_state(C.y_star, C.x_star) - C.x_star).norm());
      C.gne_residual = gne::natural_residual(m_game, C.y_star, C.x_star);  // paper eq:vGNE
      if constexpr (gne::GameWithCosts<Game> && std::is_same_v<Real, double>) {
        const auto br = gne::best_response_check(m_game, C.y_star, C.x_star);  // paper eq:standard_GNE
        C.best_response_decrease = is_usable(br.status) ? br.max_decrease
                                                        : std::numeric_limits<double>::infinity();
      } else if constexpr (gne::GameWithCosts<Game>) {
        C.best_response_decrease = std::numeric_limits<double>::quiet_NaN();  // double-only QP: not checked
      } else {
        C.best_response_decrease = 0.0;
      }
      C.residual = std::max(C.steady_state_residual, C.gne_residual);
      if (!std::isnan(C.best_response_decrease)) C.residual = std::max(C.residual, C.best_response_decrease);
      C.done = true;
    } else {
      C.residual = std::numeric_limits<double>::infinity();
    }
  }
  R.time_s = timer.seconds();
  return R;
}

}  // namespace coevo::coevolution
