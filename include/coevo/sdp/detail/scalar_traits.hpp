// The scalar types the SDP interior-point code is instantiated for, and the few functions it needs
// of them (issue 16 item 1): double, long double (x87: 64-bit mantissa) and binary128
// (__float128: 113 bits, software arithmetic).
//
// For binary128 only +, -, *, / and comparisons are used (GCC and Clang implement them without
// libquadmath); the square root is two Newton steps from the double one. -Wpedantic rejects the
// keyword __float128 in our code unless it is introduced under __extension__, once, here.
#pragma once
#include <cfloat>
#include <cmath>

namespace coevo::sdp::detail {

#if defined(__SIZEOF_FLOAT128__)
__extension__ typedef __float128 binary128;  ///< IEEE binary128 (113-bit mantissa)
inline constexpr bool kHasBinary128 = true;
#else
typedef long double binary128;  ///< no binary128 on this compiler: the widest type there is
inline constexpr bool kHasBinary128 = false;
#endif

/// ScalarTraits<S>: mantissa bits, a name for messages, abs, and sqrt correct to the last bits of S
/// (0 for arguments that are not > 0, +inf for +inf).
template <class S>
struct ScalarTraits;

template <>
struct ScalarTraits<double> {
  static constexpr int digits = DBL_MANT_DIG;
  static constexpr const char* name = "double";
  static double sqrt(double a) { return a > 0 ? std::sqrt(a) : 0.0; }
  static double abs(double a) { return std::abs(a); }
};

template <>
struct ScalarTraits<long double> {
  static constexpr int digits = LDBL_MANT_DIG;
  static constexpr const char* name = "long double";
  static long double sqrt(long double a) { return a > 0 ? std::sqrt(a) : 0.0L; }
  static long double abs(long double a) { return std::abs(a); }
};

#if defined(__SIZEOF_FLOAT128__)
template <>
struct ScalarTraits<binary128> {
  static constexpr int digits = 113;
  static constexpr const char* name = "binary128";
  static binary128 abs(binary128 a) { return a < 0 ? -a : a; }
  /// Two Newton steps from the double square root (53 -> 106 -> 212
  /// correct bits) after exact scaling by powers of 4 into the range of double.
  static binary128 sqrt(binary128 a) {
    if (!(a > 0)) return 0;
    if (a - a != 0) return a;  // +inf (the scaling loops below would never end)
    const binary128 up = binary128(1ULL << 50) * binary128(1ULL << 50);  // 2^100
    binary128 scale = 1;
    while (a < binary128(1e-280)) {
      a *= up * up;
      scale /= up;
    }
    while (a > binary128(1e280)) {
      a /= up * up;
      scale *= up;
    }
    binary128 y = std::sqrt(static_cast<double>(a));
    y = (y + a / y) / 2;
    y = (y + a / y) / 2;
    return y * scale;
  }
};
#endif

}  // namespace coevo::sdp::detail
