// A Problem as a certificate::LightTouchProblem (eq:LMI_test with Bbar = B Kbar).
#include "coevo/problem/light_touch.hpp"

#include <cmath>
#include <sstream>

#include "coevo/core/errors.hpp"
#include "coevo/core/validate.hpp"
#include "coevo/problem/constants.hpp"

namespace coevo::problem {

certificate::LightTouchProblem to_light_touch(const Problem& problem, const LightTouchOptions& options) {
  const auto props = problem.validate();
  if (props.n > options.max_dense_n)
    validate::fail("to_light_touch: A", "n <= max_dense_n = " + std::to_string(options.max_dense_n) +
                                            " (LightTouchProblem holds A densely)",
                   "n = " + std::to_string(props.n));
  if (!props.schur) validate::fail("to_light_touch: A", "a Schur matrix (spectral radius < 1)", props.message);
  const Constants c(problem);
  for (double w : {0.0, 1.0}) {
    const double e = c.eta(w);
    if (!(e > 0)) {
      std::ostringstream os;
      os << "eta(" << w << ") = " << e
         << " (lambda_min of sym(omega^2 M + blkdiag(R_i))): the game is not strongly monotone, so "
            "no light-touch design applies (Standing Assumption standing:strong_monotonicity; "
            "at omega = 0 this needs every R_i positive definite)";
      validate::fail("to_light_touch: eta", "eta(omega) > 0 on [0, 1]", os.str());
    }
  }
  certificate::LightTouchProblem lt;
  lt.A = Mat(problem.closed_loop_A());  // A + B H with a pre-stabilizing H
  if (props.kbar_uniform) {
    // Bbar = [B G ... B G] (N copies of B G, G = Kbar_1): the certificate module's N-copy form
    lt.B = props.kbar_identity ? Mat(problem.B) : Mat(problem.B * problem.agents.front().Kbar);
    lt.N = props.N;
  } else {
    // Bbar = B Kbar = [B Kbar_1 ... B Kbar_N] as a single block (N = 1): the same eq:LMI_test
    lt.B = Mat(problem.B * problem.Kbar());
    lt.N = 1;
  }
  lt.theta_hat = options.theta_hat == ThetaHat::Exact ? c.theta_hat() : c.theta_hat_bound();
  lt.eta = c.eta_function();
  lt.constants_source =
      std::string(options.theta_hat == ThetaHat::Exact ? "theta_hat = ||col(Kbar_i' B' Q_i A)|| (exact)"
                                                       : "theta_hat = ||col(Q_i A)|| max_i ||B Kbar_i|| (prop:controller-omega-BMI)") +
      "; eta(omega) = lambda_min(sym dF/dy) at K_i = omega Kbar_i (problem::Constants)";
  lt.validate();
  return lt;
}

}  // namespace coevo::problem
