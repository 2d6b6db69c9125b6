// The LTI layer and the steady-state solve (CHOLMOD or sparse LU).
#include "coevo/dynamics/lti.hpp"

#include <Eigen/IterativeLinearSolvers>
#include <Eigen/SparseLU>
#include <optional>
#include <stdexcept>
#include <sstream>

#include "coevo/core/errors.hpp"
#include "coevo/core/validate.hpp"
#include "coevo/dynamics/spectral.hpp"
#include "coevo/linalg/cholmod.hpp"

namespace coevo::dynamics {

LtiSystem::LtiSystem(SpMat A, SpMat B) : m_A(std::move(A)), m_B(std::move(B)) {
  validate::square(m_A, "A");
  if (m_B.rows() != m_A.rows()) {
    std::ostringstream os;
    os << "B must have n = " << m_A.rows() << " rows (A is " << m_A.rows() << " x " << m_A.cols()
       << "), got " << m_B.rows() << " x " << m_B.cols();
    throw invalid_input(os.str());
  }
  validate::finite(m_A, "A");
  validate::finite(m_B, "B");
  m_A.makeCompressed();
  m_B.makeCompressed();
}

LtiSystem::LtiSystem(const Mat& A, const Mat& B) : LtiSystem(SpMat(A.sparseView()), SpMat(B.sparseView())) {}

Vec LtiSystem::step(const Vec& x, const Vec& u) const {
  if (x.size() != n() || u.size() != m()) {
    std::ostringstream os;
    os << "LtiSystem::step: x must have " << n() << " entries and u " << m() << ", got " << x.size()
       << " and " << u.size();
    throw invalid_input(os.str());
  }
  return m_A * x + m_B * u;  // paper eq:linear_dynamics
}

double LtiSystem::spectral_radius() const { return dynamics::spectral_radius(m_A); }

struct SteadyStateSolver::Impl {
  std::optional<linalg::CholmodLLT> chol;
  SpMat M;  // I - A, for conjugate gradients
  Eigen::SparseLU<SpMat, Eigen::COLAMDOrdering<int>> lu;
};

SteadyStateSolver::SteadyStateSolver(const SpMat& A) : m_impl(std::make_unique<Impl>()) {
  validate::square(A, "A");
  SpMat I(A.rows(), A.cols());
  I.setIdentity();
  const SpMat M = I - A;
  if (is_symmetric(A)) {
    try {
      m_impl->chol.emplace();
      if (m_impl->chol->factorize(M) == linalg::FactorStatus::Ok) {
        m_method = Method::Cholmod;
        return;
      }
    } catch (const backend_unavailable&) {
    } catch (const std::runtime_error&) {
      // CHOLMOD could not analyze or factor (memory, size): I - A is symmetric, so use CG
      m_impl->chol.reset();
      m_impl->M = M;
      m_method = Method::ConjugateGradient;
      return;
    }
    m_impl->chol.reset();
  }
  m_impl->lu.compute(M);
  if (m_impl->lu.info() != Eigen::Success)
    throw invalid_input("SteadyStateSolver: I - A is singular (A has an eigenvalue 1), so the "
                        "equilibrium x* = (I - A)^{-1} B u* is not unique: " +
                        m_impl->lu.lastErrorMessage());
  m_method = Method::SparseLU;
}

SteadyStateSolver::~SteadyStateSolver() = default;
SteadyStateSolver::SteadyStateSolver(SteadyStateSolver&&) noexcept = default;
SteadyStateSolver& SteadyStateSolver::operator=(SteadyStateSolver&&) noexcept = default;

Vec SteadyStateSolver::solve(const Vec& b) const {
  Vec x;
  if (m_method == Method::Cholmod) {
    m_impl->chol->solve(b, x);
  } else if (m_method == Method::ConjugateGradient) {
    Eigen::ConjugateGradient<SpMat, Eigen::Lower | Eigen::Upper> cg(m_impl->M);
    cg.setTolerance(1e-14);
    cg.setMaxIterations(static_cast<Index>(10000));
    x = cg.solve(b);
    if (cg.info() != Eigen::Success) {
      std::ostringstream os;
      os << "SteadyStateSolver: conjugate gradients on I - A did not reach 1e-14 relative residual in "
         << cg.iterations() << " iterations (error " << cg.error() << "): I - A is not positive definite "
         << "or is badly conditioned (is A Schur?)";
      throw invalid_input(os.str());
    }
  } else {
    x = m_impl->lu.solve(b);
  }
  return x;
}

Vec equilibrium_state(const LtiSystem& sys, const Vec& u) {
  return SteadyStateSolver(sys.A()).solve(sys.B() * u);  // paper def:e_GNEP (i)
}

}  // namespace coevo::dynamics
