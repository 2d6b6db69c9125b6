// A Problem as the certificate module's certificate::LightTouchProblem, so that the exact (KYP)
// and full (SDP, eq:LMI_test) designs, Algorithm 2 and the frontier run on a general problem.
//
// eq:LMI_test only sees A, Bbar (the input matrix of omega y: x+ = A x + omega Bbar y) and the
// constants theta_hat, eta(omega). With K = omega Kbar, Bbar = B Kbar = [B Kbar_1 ... B Kbar_N].
// LightTouchProblem stores Bbar as N copies of one n x m' block ([B ... B]), so:
//  - every Kbar_i equal to one G (Kbar_i = I_m included): LightTouchProblem{B = B G, N};
//  - otherwise: LightTouchProblem{B = B Kbar (n x p), N = 1}, the same Bbar and so the same LMI
//    (the "N copies" structure is only a saving: h = sqrt(N) ||(zI - A)^{-1} B G||).
// theta_hat: the paper's bound ||col(Q_i A)|| max_i ||B Kbar_i|| by default (what the market path
// uses, so market-as-Problem designs agree with it), or the exact ||col(Kbar_i' B' Q_i A)||.
// eta(omega) = lambda_min(sym(omega^2 M + D)) exactly (problem/constants.hpp).
//
//   auto lt = coevo::problem::to_light_touch(pb);                        // pb Schur, eta(.) > 0
//   auto w = coevo::certificate::largest_omega(lt, 0.9);                  // full LMI design
//   coevo::certificate::ExactDesigner d; d.setup(lt.A, lt.B, int(lt.N), lt.theta_hat, lt.eta);
#pragma once
#include "coevo/certificate/light_touch.hpp"
#include "coevo/problem/problem.hpp"

namespace coevo::problem {

enum class ThetaHat {
  PaperBound,  ///< ||col(Q_i A)|| max_i ||B Kbar_i|| (prop:controller-omega-BMI; the market's)
  Exact        ///< ||col(Kbar_i' B' Q_i A)|| (the smallest valid theta_hat)
};

struct LightTouchOptions {
  ThetaHat theta_hat = ThetaHat::PaperBound;
  /// LightTouchProblem holds A and Bbar's block densely: refuse n above this (coevo::invalid_input).
  Index max_dense_n = 20000;
};

/// Throws coevo::invalid_input when the problem is invalid, A is not Schur (the message carries
/// the pre-stabilizing remedy), eta(omega) <= 0 at omega = 0 or 1 (no design: the game is not
/// strongly monotone), or n > max_dense_n.
[[nodiscard]] certificate::LightTouchProblem to_light_touch(const Problem& problem,
                                                            const LightTouchOptions& options = {});

}  // namespace coevo::problem
