// Exact constants of a Problem's quadratic game (Standing Assumption standing:strong_monotonicity).
#include "coevo/problem/constants.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>

#include "coevo/core/errors.hpp"
#include "coevo/core/validate.hpp"
#include "coevo/dynamics/spectral.hpp"

namespace coevo::problem {
namespace {

// Largest n for which a dense n x n matrix is formed (dense weights Q_i only).
constexpr Index kDenseMaxN = 4000;

bool all_scalar(const Problem& pb) {
  return std::all_of(pb.agents.begin(), pb.agents.end(),
                     [](const Agent& a) { return a.Q.kind == gne::Weight::Kind::Scalar; });
}
bool any_dense(const Problem& pb) {
  return std::any_of(pb.agents.begin(), pb.agents.end(),
                     [](const Agent& a) { return a.Q.kind == gne::Weight::Kind::Dense; });
}

// Q_i W for a sparse W (n x k): sparse unless Q_i is dense.
Mat weighted_dense(const gne::Weight& Q, const SpMat& W) {
  switch (Q.kind) {
    case gne::Weight::Kind::Scalar: return Q.s * Mat(W);
    case gne::Weight::Kind::Diagonal: return Q.diag.asDiagonal() * Mat(W);
    case gne::Weight::Kind::Dense: return Q.dense * Mat(W);
  }
  return {};
}
SpMat weighted_sparse(const gne::Weight& Q, const SpMat& W) {
  switch (Q.kind) {
    case gne::Weight::Kind::Scalar: return Q.s * W;
    case gne::Weight::Kind::Diagonal: return SpMat(Q.diag.asDiagonal() * W);
    case gne::Weight::Kind::Dense: break;
  }
  throw invalid_input("problem::Constants: internal: weighted_sparse called with a dense weight");
}

double lambda_max_sym(const Mat& S) {
  Eigen::SelfAdjointEigenSolver<Mat> es(0.5 * (S + S.transpose()), Eigen::EigenvaluesOnly);
  return es.eigenvalues()(es.eigenvalues().size() - 1);
}

double eta_of(const Mat& M, const Mat& D, double omega) {
  const Mat J = omega * omega * M + D;  // dF/dy at K = omega Kbar
  Eigen::SelfAdjointEigenSolver<Mat> es(0.5 * (J + J.transpose()), Eigen::EigenvaluesOnly);
  return es.eigenvalues()(0);
}

void check_omega(double omega, const char* what) {
  if (!std::isfinite(omega)) validate::fail(std::string("problem::Constants::") + what + ": omega", "a finite value", std::to_string(omega));
}

}  // namespace

Constants::Constants(const Problem& problem) {
  problem.check();
  // with a pre-stabilizing H the game sees A + B H (problem.hpp): work on that copy
  Problem closed;
  if (problem.H) {
    closed = problem;
    closed.A = problem.closed_loop_A();
    closed.H.reset();
  }
  const Problem& pb = problem.H ? closed : problem;
  const Index n = pb.n(), p = pb.p(), N = pb.N();
  if (any_dense(pb) && n > kDenseMaxN)
    validate::fail("problem::Constants: Q_i", "scalar or diagonal weights when n > " + std::to_string(kDenseMaxN),
                   "a dense weight at n = " + std::to_string(n));
  std::vector<Index> off(static_cast<std::size_t>(N) + 1, 0);
  for (Index i = 0; i < N; ++i) off[static_cast<std::size_t>(i) + 1] = off[static_cast<std::size_t>(i)] + pb.agents[static_cast<std::size_t>(i)].p();

  // M_ij = Kbar_i' (B' Q_i B) Kbar_j (m x m products, no n x n matrix for scalar/diagonal Q_i)
  const Mat G = Mat(SpMat(pb.B.transpose() * pb.B));
  m_M.setZero(p, p);
  m_D.setZero(p, p);
  for (Index i = 0; i < N; ++i) {
    const auto& a = pb.agents[static_cast<std::size_t>(i)];
    Mat S;
    if (a.Q.kind == gne::Weight::Kind::Scalar) S = a.Q.s * G;
    else if (a.Q.kind == gne::Weight::Kind::Diagonal) S = Mat(SpMat(pb.B.transpose() * weighted_sparse(a.Q, pb.B)));
    else S = Mat(pb.B.transpose()) * weighted_dense(a.Q, pb.B);
    const Mat left = a.Kbar.transpose() * S;  // p_i x m
    for (Index j = 0; j < N; ++j) {
      const auto& b = pb.agents[static_cast<std::size_t>(j)];
      m_M.block(off[static_cast<std::size_t>(i)], off[static_cast<std::size_t>(j)], a.p(), b.p()) = left * b.Kbar;
    }
    const Index oi = off[static_cast<std::size_t>(i)];
    if (const auto* e = std::get_if<ExpressionCost>(&a.cost)) {
      // <grad f_i(y) - grad f_i(z), y - z> >= mu_i ||y_i - z_i||^2 (supplied): mu_i I in D bounds eta
      // from below; ||grad f_i(y) - grad f_i(z)|| <= L_i ||y_i - z_i|| adds max_i L_i to ell
      m_D.block(oi, oi, a.p(), a.p()) = e->mu * Mat::Identity(a.p(), a.p());
      m_L_expr = std::max(m_L_expr, e->L);
      m_exact = false;
    } else {
      const auto& c = std::get<QuadraticCost>(a.cost);
      if (c.R.size() > 0) m_D.block(oi, oi, a.p(), a.p()) = c.R;
    }
  }
  m_D_track = m_D;
  if (!m_exact)
    for (Index i = 0; i < N; ++i)
      if (std::holds_alternative<ExpressionCost>(pb.agents[static_cast<std::size_t>(i)].cost)) {
        const Index oi = off[static_cast<std::size_t>(i)], pi = pb.agents[static_cast<std::size_t>(i)].p();
        m_D_track.block(oi, oi, pi, pi).setZero();
      }

  // theta_hat = ||T||, T = col(Kbar_i' B' Q_i A): ||T||^2 = lambda_max(T T'), (T T')_ij =
  // Kbar_i' Y_i' Y_j Kbar_j with Y_i = A' Q_i B (n x m)
  Mat TT(p, p);
  if (all_scalar(pb)) {
    const SpMat Z = SpMat(pb.A.transpose() * pb.B);
    const Mat G2 = Mat(SpMat(Z.transpose() * Z));
    for (Index i = 0; i < N; ++i)
      for (Index j = 0; j < N; ++j) {
        const auto& a = pb.agents[static_cast<std::size_t>(i)];
        const auto& b = pb.agents[static_cast<std::size_t>(j)];
        TT.block(off[static_cast<std::size_t>(i)], off[static_cast<std::size_t>(j)], a.p(), b.p()) =
            (a.Q.s * b.Q.s) * (a.Kbar.transpose() * G2 * b.Kbar);
      }
  } else {
    // Y_i = A' Q_i B (n x m): sparse for scalar / diagonal Q_i, so that no n x p dense matrix is
    // formed; dense (small n only) when some Q_i is dense
    const SpMat At = pb.A.transpose();
    const bool dense = any_dense(pb);
    std::vector<SpMat> Ys;
    std::vector<Mat> Yd;
    for (const auto& a : pb.agents) {
      if (dense) Yd.push_back(Mat(At) * weighted_dense(a.Q, pb.B));
      else Ys.push_back(SpMat(At * weighted_sparse(a.Q, pb.B)));
    }
    for (Index i = 0; i < N; ++i)
      for (Index j = 0; j < N; ++j) {
        const auto si = static_cast<std::size_t>(i), sj = static_cast<std::size_t>(j);
        const Mat YtY = dense ? Mat(Yd[si].transpose() * Yd[sj]) : Mat(SpMat(Ys[si].transpose() * Ys[sj]));
        const auto& a = pb.agents[si];
        const auto& b = pb.agents[sj];
        TT.block(off[si], off[sj], a.p(), b.p()) = a.Kbar.transpose() * YtY * b.Kbar;
      }
  }
  m_theta_hat = std::sqrt(std::max(0.0, lambda_max_sym(TT)));

  // the paper's bound: ||col(Q_i A)|| max_i ||B Kbar_i|| (prop:controller-omega-BMI)
  if (all_scalar(pb)) {
    Vec q(N);
    for (Index i = 0; i < N; ++i) q(i) = pb.agents[static_cast<std::size_t>(i)].Q.s;
    m_norm_QA = q.norm() * dynamics::spectral_norm(pb.A);  // ||col(q_i A)|| = ||q|| ||A||
  } else if (!any_dense(pb)) {
    Vec w = Vec::Zero(n);  // sum_i Q_i^2 is diagonal: ||col(Q_i A)|| = ||diag(sqrt(w)) A||
    for (const auto& a : pb.agents) {
      if (a.Q.kind == gne::Weight::Kind::Scalar) w.array() += a.Q.s * a.Q.s;
      else w += a.Q.diag.cwiseAbs2();
    }
    m_norm_QA = dynamics::spectral_norm(SpMat(w.cwiseSqrt().asDiagonal() * pb.A));
  } else {
    Mat S = Mat::Zero(n, n);  // sum_i A' Q_i^2 A
    for (const auto& a : pb.agents) {
      const Mat QA = weighted_dense(a.Q, pb.A);
      S.noalias() += QA.transpose() * QA;
    }
    m_norm_QA = std::sqrt(std::max(0.0, lambda_max_sym(S)));
  }
  m_norm_BK = 0.0;
  for (const auto& a : pb.agents) {
    const bool identity = a.Kbar.rows() == a.Kbar.cols() && a.Kbar == Mat::Identity(a.Kbar.rows(), a.Kbar.cols());
    const double nk = identity ? dynamics::spectral_norm(pb.B)
                               : std::sqrt(std::max(0.0, lambda_max_sym(a.Kbar.transpose() * G * a.Kbar)));
    m_norm_BK = std::max(m_norm_BK, nk);
  }
  m_theta_hat_bound = m_norm_QA * m_norm_BK;
}

double Constants::eta(double omega) const {
  check_omega(omega, "eta");
  return eta_of(m_M, m_D, omega);
}

double Constants::ell(double omega) const {
  check_omega(omega, "ell");
  const Mat J = omega * omega * m_M + m_D_track;
  Eigen::JacobiSVD<Mat> svd(J);
  return svd.singularValues()(0) + m_L_expr;  // triangle inequality over F_track + col(grad f_i)
}

double Constants::theta(double omega) const {
  check_omega(omega, "theta");
  return std::abs(omega) * m_theta_hat;  // dF/dx = omega T
}

std::function<double(double)> Constants::eta_function() const {
  return [M = m_M, D = m_D](double omega) { return eta_of(M, D, omega); };
}

gne::MonotonicityConstants Constants::at(double omega) const {
  gne::MonotonicityConstants c;
  c.eta = eta(omega);
  c.ell = ell(omega);
  c.theta = theta(omega);
  c.exact = m_exact;
  return c;
}

}  // namespace coevo::problem
