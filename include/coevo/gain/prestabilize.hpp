// Pre-stabilizing state feedback for a non-Schur A (remark after Theorem th:stability): the
// regulator applies u = H x + K y through the input matrix B it already drives, so the loop is
// x+ = (A + B H) x + B K y and every certificate of the light-touch family applies to A + B H.
// It is implementable because the regulator observes the state x (it needs x for Algorithm
// alg:two_layer's GNE(x_k) anyway) and acts only through B; an output injection L C x would need
// an observer and act outside B, which the regulator does not own (docs/gains.md section 4).
//
// Design: the discrete LQR gain of the scaled system (A / r, B / r) with weights (q I, s I),
//   P = Ahat' P (I + G P)^{-1} Ahat + q I,  Ahat = A / r,  G = B B' / (s r^2)  (DARE, doubling),
//   H = -(s I + B' P B / r^2)^{-1} B' P A / r^2,
// whose closed loop (A + B H) / r is Schur when (A / r, B) is stabilizable: sr(A + B H) < r, the
// margin. The spectral radius is recomputed (eigenvalues) and reported; nothing is claimed when
// the doubling does not converge or the radius is not below r.
//
//   auto s = coevo::gain::prestabilize(pb.A, pb.B);          // s.H, s.spectral_radius_after
//   pb.H = s.H;                                              // the problem now sees A + B H
#pragma once
#include <optional>
#include <string>

#include "coevo/core/status.hpp"
#include "coevo/core/types.hpp"

namespace coevo::gain {

struct PrestabilizeSettings {
  double target_radius = 0.9;  ///< r: the design aims at sr(A + B H) < r (in (0, 1))
  double state_weight = 1.0;   ///< q > 0
  double input_weight = 1.0;   ///< s > 0
  int max_doublings = 200;
  double tol = 1e-13;
  [[nodiscard]] std::optional<std::string> validate() const;
};

struct PrestabilizeResult {
  Status status = Status::Unsolved;  ///< Solved: sr(A + B H) < target_radius (eigenvalues)
  std::string message;
  Mat H;  ///< m x n
  double spectral_radius_before = 0.0;
  double spectral_radius_after = 0.0;
  int doublings = 0;
  double riccati_residual = 0.0;
};

/// Throws coevo::invalid_input for bad sizes, non-finite data or bad settings. Dense (n^3).
[[nodiscard]] PrestabilizeResult prestabilize(const SpMat& A, const SpMat& B, const PrestabilizeSettings& settings = {});

}  // namespace coevo::gain
