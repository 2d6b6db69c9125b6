// Scalar root finding: Brent's method (inverse quadratic interpolation, secant, bisection).
// Header-only: the function is a template parameter, so a lambda is called without indirection.
#pragma once
#include <algorithm>
#include <cmath>
#include <limits>
#include <type_traits>

namespace coevo::linalg {

/// A root of f in [a, b] with f(a) f(b) <= 0 (fa = f(a), fb = f(b) given by the caller, who
/// usually has them already); stops when the bracket is narrower than `width_tol` or after
/// `max_iter` evaluations of f. On return *iterations (if given) is the number of evaluations and
/// *other_end (if given) the other end of the final bracket, f(result) f(*other_end) <= 0.
/// T is the scalar of a (double, long double, ...).
template <typename F, typename T>
[[nodiscard]] T brent(F&& f, T a, std::type_identity_t<T> b, std::type_identity_t<T> fa, std::type_identity_t<T> fb,
                      std::type_identity_t<T> width_tol, int max_iter, int* iterations = nullptr,
                      std::type_identity_t<T>* other_end = nullptr);

// ---------------------------------------------------------------------------------------------

template <typename F, typename T>
T brent(F&& f, T a, std::type_identity_t<T> b, std::type_identity_t<T> fa, std::type_identity_t<T> fb,
        std::type_identity_t<T> width_tol, int max_iter, int* iterations, std::type_identity_t<T>* other_end) {
  // Written from the description in Brent (1973), ch. 4.
  int it = 0;
  if (other_end != nullptr) *other_end = a;
  if (iterations != nullptr) *iterations = 0;
  if (fa == T(0)) return a;
  if (fb == T(0)) return b;
  T c = a, fc = fa, d = b - a, e = d;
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
    const T tol1 = T(2) * std::numeric_limits<T>::epsilon() * std::abs(b) + T(0.5) * width_tol;
    const T xm = T(0.5) * (c - b);
    if (std::abs(xm) <= tol1 || fb == T(0)) break;
    if (std::abs(e) >= tol1 && std::abs(fa) > std::abs(fb)) {
      T p, q, r;
      const T s = fb / fa;
      if (a == c) {
        p = T(2) * xm * s;
        q = T(1) - s;
      } else {
        q = fa / fc;
        r = fb / fc;
        p = s * (T(2) * xm * q * (q - r) - (b - a) * (r - T(1)));
        q = (q - T(1)) * (r - T(1)) * (s - T(1));
      }
      if (p > T(0)) q = -q;
      p = std::abs(p);
      if (T(2) * p < std::min(T(3) * xm * q - std::abs(tol1 * q), std::abs(e * q))) {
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
    b += std::abs(d) > tol1 ? d : (xm > T(0) ? tol1 : -tol1);
    fb = f(b);
  }
  if (iterations != nullptr) *iterations = it;
  if (other_end != nullptr) *other_end = c;
  return b;
}

}  // namespace coevo::linalg
