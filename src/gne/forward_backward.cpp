// Non-template helpers of gne/forward_backward.hpp.
#include "coevo/gne/forward_backward.hpp"

#include "coevo/linalg/symmetric_eigen.hpp"

namespace coevo::gne {

double shared_constraint_norm(const SharedConstraints& S) {
  const Index p = std::max(S.C.cols(), S.C_eq.cols());
  if (p == 0) return 0.0;
  Vec v = Vec::Ones(p) / std::sqrt(static_cast<double>(p));
  for (Index k = 0; k < p; ++k) v(k) += 1e-3 * static_cast<double>(k % 7) / std::sqrt(static_cast<double>(p));
  // lambda_max(C^T C + C_eq^T C_eq) = ||[C; C_eq]||_2^2 by the power iteration.
  const auto pw = linalg::power_iteration(
      [&](const Vec& x, Vec& w) {
        w.setZero();
        if (S.rows() > 0) w.noalias() += S.C.transpose() * (S.C * x);
        if (S.rows_eq() > 0) w.noalias() += S.C_eq.transpose() * (S.C_eq * x);
      },
      v, 500, 1e-8);
  const double lam = pw.lambda;
  return 1.01 * std::sqrt(lam);
}

}  // namespace coevo::gne
