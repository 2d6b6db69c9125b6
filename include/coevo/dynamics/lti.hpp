// The LTI layer x+ = A x + B u (paper eq:linear_dynamics) with dense or sparse A, B, and the
// steady state x* = (I - A)^{-1} B u* of Definition def:e_GNEP (i): CHOLMOD when I - A is sparse
// symmetric positive definite (the case study: A_F symmetric and Schur), a sparse LU otherwise.
#pragma once
#include <memory>
#include <string>

#include "coevo/core/types.hpp"

namespace coevo::dynamics {

class LtiSystem {
 public:
  LtiSystem() = default;
  /// Throws invalid_input unless A is n x n, B is n x m, all entries finite.
  LtiSystem(SpMat A, SpMat B);
  LtiSystem(const Mat& A, const Mat& B);

  [[nodiscard]] Index n() const { return m_A.rows(); }
  [[nodiscard]] Index m() const { return m_B.cols(); }
  [[nodiscard]] const SpMat& A() const { return m_A; }
  [[nodiscard]] const SpMat& B() const { return m_B; }

  /// x+ = A x + B u (paper eq:linear_dynamics).
  [[nodiscard]] Vec step(const Vec& x, const Vec& u) const;
  /// Spectral radius of A (dense eigensolver or Lanczos/Arnoldi).
  [[nodiscard]] double spectral_radius() const;
  [[nodiscard]] bool is_schur() const { return spectral_radius() < 1.0; }

 private:
  SpMat m_A;
  SpMat m_B;
};

/// Solves (I - A) x = b repeatedly with one factorization of I - A.
class SteadyStateSolver {
 public:
  enum class Method { Cholmod, ConjugateGradient, SparseLU };
  /// Factorizes I - A: CHOLMOD LL^T if A is symmetric and I - A is positive definite (and
  /// CHOLMOD is in the build); conjugate gradients for symmetric A when CHOLMOD cannot factor it
  /// (catastrophic fill on a large random graph: I - A_F is then well conditioned, kappa <=
  /// (1 + sr) / (1 - sr)); sparse LU otherwise. Throws invalid_input if I - A is singular
  /// (A has an eigenvalue 1: no unique equilibrium).
  explicit SteadyStateSolver(const SpMat& A);
  ~SteadyStateSolver();
  SteadyStateSolver(SteadyStateSolver&&) noexcept;
  SteadyStateSolver& operator=(SteadyStateSolver&&) noexcept;

  /// x = (I - A)^{-1} b.
  [[nodiscard]] Vec solve(const Vec& b) const;
  [[nodiscard]] Method method() const { return m_method; }
  [[nodiscard]] std::string method_name() const {
    return m_method == Method::Cholmod ? "cholmod" : m_method == Method::ConjugateGradient ? "conjugate_gradient" : "sparse_lu";
  }

 private:
  struct Impl;
  std::unique_ptr<Impl> m_impl;
  Method m_method = Method::SparseLU;
};

/// x* = (I - A)^{-1} B u (paper def:e_GNEP (i): B u* = (I - A) x*).
[[nodiscard]] Vec equilibrium_state(const LtiSystem& sys, const Vec& u);

}  // namespace coevo::dynamics
