// Rounding-error constants of floating-point arithmetic (Higham, "Accuracy and Stability of
// Numerical Algorithms", sec. 3.1), used by the rigorous certificates' error allowances.
#pragma once
#include <limits>

namespace coevo::linalg {

/// Unit roundoff u of the scalar S (half its machine epsilon; round to nearest).
template <typename S>
inline constexpr S unit_roundoff = std::numeric_limits<S>::epsilon() / 2;

/// gamma_k = k u / (1 - k u) in the scalar S, the rounding constant of a length-k sum or dot product.
template <typename S>
S gamma_k_of(S k) {
  return k * unit_roundoff<S> / (S(1) - k * unit_roundoff<S>);
}

/// Unit roundoff u of double (half the machine epsilon).
inline constexpr double kUnitRoundoff = unit_roundoff<double>;

/// gamma_k = k u / (1 - k u), the rounding constant of a length-k sum or dot product (double).
inline double gamma_k(double k) { return gamma_k_of<double>(k); }

}  // namespace coevo::linalg
