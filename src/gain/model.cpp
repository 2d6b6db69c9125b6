// GainModel: dF/dy(K), dF/dx(K), eta(K), theta(K) for a general gain K (coevo/gain/model.hpp).
#include "coevo/gain/model.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>

#include "coevo/core/validate.hpp"
#include "coevo/dynamics/spectral.hpp"
#include "coevo/problem/constants.hpp"

namespace coevo::gain {
namespace {

Mat weighted(const gne::Weight& Q, const Mat& W) {
  switch (Q.kind) {
    case gne::Weight::Kind::Scalar: return Q.s * W;
    case gne::Weight::Kind::Diagonal: return Q.diag.asDiagonal() * W;
    case gne::Weight::Kind::Dense: return Q.dense * W;
  }
  return {};
}

double spectral_norm_dense(const Mat& M) {
  if (M.size() == 0) return 0.0;
  // ||M||^2 = lambda_max of the smaller Gram matrix
  const Mat G = M.rows() <= M.cols() ? Mat(M * M.transpose()) : Mat(M.transpose() * M);
  Eigen::SelfAdjointEigenSolver<Mat> es(G, Eigen::EigenvaluesOnly);
  return std::sqrt(std::max(0.0, es.eigenvalues()(es.eigenvalues().size() - 1)));
}

}  // namespace

std::string to_string(ThetaMode m) { return m == ThetaMode::Exact ? "exact" : "paper_bound"; }

ThetaMode theta_mode_from_string(const std::string& s) {
  if (s == "exact") return ThetaMode::Exact;
  if (s == "paper_bound") return ThetaMode::PaperBound;
  validate::fail("gain: theta mode", "\"exact\" or \"paper_bound\"", "\"" + s + "\"");
}

GainModel::GainModel(const problem::Problem& pb, Index max_n) {
  pb.check();
  if (pb.has_expression_costs())
    validate::fail("gain::GainModel: agents[].cost", "quadratic f_i (eta(K) exactly)",
                   "an expression cost (eta would only be a bound from the supplied mu_i)");
  if (pb.n() > max_n)
    validate::fail("gain::GainModel: n", "n <= " + std::to_string(max_n), std::to_string(pb.n()));
  m_pb = pb;
  m_pb.A = pb.closed_loop_A();
  m_pb.H.reset();
  m_n = pb.n();
  m_m = pb.m();
  m_A = m_pb.A;
  m_B = Mat(pb.B);
  m_symmetric = dynamics::is_symmetric(m_A);
  m_Kbar = m_pb.Kbar();
  const Index N = pb.N();
  m_off.assign(static_cast<std::size_t>(N) + 1, 0);
  for (Index i = 0; i < N; ++i)
    m_off[static_cast<std::size_t>(i) + 1] = m_off[static_cast<std::size_t>(i)] + pb.agents[static_cast<std::size_t>(i)].p();
  m_R.setZero(p(), p());
  for (Index i = 0; i < N; ++i) {
    const auto& a = pb.agents[static_cast<std::size_t>(i)];
    const Mat QB = weighted(a.Q, m_B);  // Q_i B (n x m)
    m_P.push_back(m_B.transpose() * QB);
    m_P.back() = 0.5 * (m_P.back() + m_P.back().transpose());
    m_PA.push_back(Mat((m_A.transpose() * QB).transpose()));  // B' Q_i A
    const auto& c = std::get<problem::QuadraticCost>(a.cost);
    if (c.R.size() > 0) m_R.block(offset(i), offset(i), size(i), size(i)) = c.R;
  }
  m_norm_QA = problem::Constants(m_pb).norm_QA();
  m_PP.reserve(static_cast<std::size_t>(N * N));
  for (Index i = 0; i < N; ++i)
    for (Index j = 0; j < N; ++j) m_PP.push_back(m_PA[static_cast<std::size_t>(i)] * m_PA[static_cast<std::size_t>(j)].transpose());
}

double GainModel::spectral_radius_estimate() const {
  if (m_sr < 0.0) {
    if (m_symmetric) m_sr = dynamics::spectral_radius_symmetric(m_A);
    else m_sr = dynamics::spectral_radius(m_A);
  }
  return m_sr;
}

Mat GainModel::theta_gram(const Mat& K) const {
  check_gain(K, "gain::GainModel::theta_gram");
  Mat TT(p(), p());
  for (Index i = 0; i < N(); ++i) {
    const Mat left = K.middleCols(offset(i), size(i)).transpose();
    for (Index j = 0; j < N(); ++j)
      TT.block(offset(i), offset(j), size(i), size(j)) = left * PAPA(i, j) * K.middleCols(offset(j), size(j));
  }
  return 0.5 * (TT + TT.transpose());
}

void GainModel::check_gain(const Mat& K, const char* where) const {
  if (K.rows() != m_m || K.cols() != p())
    validate::fail(std::string(where) + ": K", "an m x p = " + std::to_string(m_m) + " x " + std::to_string(p()) + " matrix",
                   std::to_string(K.rows()) + " x " + std::to_string(K.cols()));
  validate::finite(K, std::string(where) + ": K");
}

Mat GainModel::per_agent_gain(const Vec& omega) const {
  if (omega.size() != N())
    validate::fail("gain::GainModel::per_agent_gain: omega", std::to_string(N()) + " entries (one per agent)",
                   std::to_string(omega.size()));
  validate::finite(omega, "gain::GainModel::per_agent_gain: omega");
  Mat K = m_Kbar;
  for (Index i = 0; i < N(); ++i) K.middleCols(offset(i), size(i)) *= omega(i);
  return K;
}

problem::Problem GainModel::problem_at(const Mat& K) const {
  check_gain(K, "gain::GainModel::problem_at");
  problem::Problem q = m_pb;
  for (Index i = 0; i < N(); ++i) q.agents[static_cast<std::size_t>(i)].Kbar = K.middleCols(offset(i), size(i));
  return q;
}

Mat GainModel::dFdy(const Mat& K) const {
  check_gain(K, "gain::GainModel::dFdy");
  Mat J = m_R;
  for (Index i = 0; i < N(); ++i) {
    const Mat left = K.middleCols(offset(i), size(i)).transpose() * P(i);  // K_i' P_i
    J.middleRows(offset(i), size(i)).noalias() += left * K;               // [K_i' P_i K_j]_j
  }
  return J;
}

Mat GainModel::dFdx(const Mat& K) const {
  check_gain(K, "gain::GainModel::dFdx");
  Mat T(p(), m_n);
  for (Index i = 0; i < N(); ++i) T.middleRows(offset(i), size(i)) = K.middleCols(offset(i), size(i)).transpose() * PA(i);
  return T;
}

double GainModel::eta(const Mat& K, Vec* u) const {
  const Mat J = dFdy(K);
  Eigen::SelfAdjointEigenSolver<Mat> es(0.5 * (J + J.transpose()), u ? Eigen::ComputeEigenvectors : Eigen::EigenvaluesOnly);
  if (u) *u = es.eigenvectors().col(0);
  return es.eigenvalues()(0);
}

double GainModel::theta(const Mat& K, ThetaMode mode) const {
  check_gain(K, "gain::GainModel::theta");
  if (mode == ThetaMode::Exact) {  // ||dF/dx(K)||^2 = lambda_max(dF/dx dF/dx')
    Eigen::SelfAdjointEigenSolver<Mat> es(theta_gram(K), Eigen::EigenvaluesOnly);
    return std::sqrt(std::max(0.0, es.eigenvalues()(es.eigenvalues().size() - 1)));
  }
  double nb = 0.0;
  for (Index i = 0; i < N(); ++i) nb = std::max(nb, spectral_norm_dense(m_B * K.middleCols(offset(i), size(i))));
  return m_norm_QA * nb;
}

}  // namespace coevo::gain
