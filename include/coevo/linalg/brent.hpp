// Scalar root finding: Brent's method (inverse quadratic interpolation, secant, bisection).
// Header-only: the function is a template parameter, so a lambda is called without indirection.
#pragma once
#include <algorithm>
#include <cmath>
#include <limits>

namespace coevo::linalg {

/// A root of f in [a, b] with f(a) f(b) <= 0 (fa = f(a), fb = f(b) given by the caller, who
/// usually has them already); stops when the bracket is narrower than `width_tol` or after
/// `max_iter` evaluations of f. On return *iterations (if given) is the number of evaluations and
/// *other_end (if given) the other end of the final bracket, f(result) f(*other_end) <= 0.
template <typename F>
[[nodiscard]] double brent(F&& f, double a, double b, double fa, double fb, double width_tol, int max_iter,
                           int* iterations = nullptr, double* other_end = nullptr);

// ---------------------------------------------------------------------------------------------

template <typename F>
double brent(F&& f, double a, double b, double fa, double fb, double width_tol, int max_iter, int* iterations,
             double* other_end) {
  // Written from the description in Brent (1973), ch. 4.
  int it = 0;
  if (other_end != nullptr) *other_end = a;
  if (iterations != nullptr) *iterations = 0;
  if (fa == 0.0) return a;
  if (fb == 0.0) return b;
  double c = a, fc = fa, d = b - a, e = d;
  for (; it < max_iter; ++it) {
    if ((fb > 0) == (fc > 0)) {
      c = a;
      fc = fa;
      d = e = b - a;
    }
    if (std::abs(fc) < std::abs(fb)) {
      a = b;
      b = c;
      c = a;
      fa = fb;
      fb = fc;
      fc = fa;
    }
    const double tol1 = 2.0 * std::numeric_limits<double>::epsilon() * std::abs(b) + 0.5 * width_tol;
    const double xm = 0.5 * (c - b);
    if (std::abs(xm) <= tol1 || fb == 0.0) break;
    if (std::abs(e) >= tol1 && std::abs(fa) > std::abs(fb)) {
      double p, q, r;
      const double s = fb / fa;
      if (a == c) {
        p = 2.0 * xm * s;
        q = 1.0 - s;
      } else {
        q = fa / fc;
        r = fb / fc;
        p = s * (2.0 * xm * q * (q - r) - (b - a) * (r - 1.0));
        q = (q - 1.0) * (r - 1.0) * (s - 1.0);
      }
      if (p > 0) q = -q;
      p = std::abs(p);
      if (2.0 * p < std::min(3.0 * xm * q - std::abs(tol1 * q), std::abs(e * q))) {
        e = d;
        d = p / q;
      } else {
        d = xm;
        e = d;
      }
    } else {
      d = xm;
      e = d;
    }
    a = b;
    fa = fb;
    b += std::abs(d) > tol1 ? d : (xm > 0 ? tol1 : -tol1);
    fb = f(b);
  }
  if (iterations != nullptr) *iterations = it;
  if (other_end != nullptr) *other_end = c;
  return b;
}

}  // namespace coevo::linalg
