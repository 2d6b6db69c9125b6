// Rounding-error constants of floating-point arithmetic (Higham, "Accuracy and Stability of
// Numerical Algorithms", sec. 3.1), used by the rigorous certificates' error allowances.
#pragma once
#include <limits>

namespace coevo::linalg {

/// Unit roundoff u of double (half the machine epsilon).
inline constexpr double kUnitRoundoff = std::numeric_limits<double>::epsilon() / 2;

/// gamma_k = k u / (1 - k u), the rounding constant of a length-k sum or dot product.
inline double gamma_k(double k) { return k * kUnitRoundoff / (1.0 - k * kUnitRoundoff); }

}  // namespace coevo::linalg
