// Row kernels of the block Lanczos step (declared in coevo/linalg/detail/row_kernels.hpp): each
// kernel is a template on the block width R, compiled twice, with AVX2 + FMA (chosen at run time
// when the CPU has them) and for the baseline ISA. These passes do ~650 flops per row at R = 9
// and were compute-bound in the portable build (4 GFlop/s, 0.29 s of a 0.4 s step at n = 1e6).
// Rounding differs from the Eigen path only in the order of the sums (and FMA contraction).
#include "coevo/linalg/detail/row_kernels.hpp"

#include <type_traits>

namespace coevo::linalg::detail {
namespace {

template <int R>
[[gnu::always_inline]] inline void kernel_prev_ak(double* w, const double* prev, const double* q, const double* bt,
                                                double* ak, Index len) {
  for (Index i = 0; i < len; ++i) {
    double t[R];
    for (int b = 0; b < R; ++b) t[b] = w[i * R + b];
    if (prev != nullptr)
      for (int c = 0; c < R; ++c) {
        const double pc = prev[i * R + c];
        for (int b = 0; b < R; ++b) t[b] -= pc * bt[c * R + b];
      }
    for (int b = 0; b < R; ++b) w[i * R + b] = t[b];
    for (int c = 0; c < R; ++c) {
      const double qc = q[i * R + c];
      for (int b = 0; b < R; ++b) ak[c * R + b] += qc * t[b];
    }
  }
}

template <int R>
[[gnu::always_inline]] inline void kernel_project(double* w, const double* q, const double* a, double* cacc,
                                                double* gacc, Index len) {
  for (Index i = 0; i < len; ++i) {
    double t[R];
    for (int b = 0; b < R; ++b) t[b] = w[i * R + b];
    for (int c = 0; c < R; ++c) {
      const double qc = q[i * R + c];
      for (int b = 0; b < R; ++b) t[b] -= qc * a[c * R + b];
    }
    for (int b = 0; b < R; ++b) w[i * R + b] = t[b];
    for (int c = 0; c < R; ++c) {
      const double qc = q[i * R + c], tc = t[c];
      for (int b = 0; b < R; ++b) {
        cacc[c * R + b] += qc * t[b];
        gacc[c * R + b] += tc * t[b];
      }
    }
  }
}

/// x <- (x - q C) T, G += x^T x (q may be null: x <- x T).
template <int R>
[[gnu::always_inline]] inline void kernel_update(double* x, const double* q, const double* cm, const double* tm,
                                               double* gacc, Index len) {
  for (Index i = 0; i < len; ++i) {
    double t[R], u[R];
    for (int b = 0; b < R; ++b) t[b] = x[i * R + b];
    if (q != nullptr)
      for (int c = 0; c < R; ++c) {
        const double qc = q[i * R + c];
        for (int b = 0; b < R; ++b) t[b] -= qc * cm[c * R + b];
      }
    for (int b = 0; b < R; ++b) u[b] = 0.0;
    for (int c = 0; c < R; ++c) {
      const double tc = t[c];
      for (int b = 0; b < R; ++b) u[b] += tc * tm[c * R + b];
    }
    for (int b = 0; b < R; ++b) x[i * R + b] = u[b];
    if (gacc != nullptr)
      for (int c = 0; c < R; ++c) {
        const double uc = u[c];
        for (int b = 0; b < R; ++b) gacc[c * R + b] += uc * u[b];
      }
  }
}

/// Each kernel K<R> twice: avx2() compiled for AVX2 + FMA, base() for the baseline ISA (the
/// always-inline kernel is inlined into both).
template <int R>
struct PrevAk {
  [[gnu::target("avx2,fma")]] static void avx2(double* w, const double* p, const double* q, const double* bt,
                                               double* ak, Index len) { kernel_prev_ak<R>(w, p, q, bt, ak, len); }
  static void base(double* w, const double* p, const double* q, const double* bt, double* ak, Index len) {
    kernel_prev_ak<R>(w, p, q, bt, ak, len);
  }
};
template <int R>
struct Project {
  [[gnu::target("avx2,fma")]] static void avx2(double* w, const double* q, const double* a, double* c, double* g,
                                               Index len) { kernel_project<R>(w, q, a, c, g, len); }
  static void base(double* w, const double* q, const double* a, double* c, double* g, Index len) {
    kernel_project<R>(w, q, a, c, g, len);
  }
};
template <int R>
struct Update {
  [[gnu::target("avx2,fma")]] static void avx2(double* x, const double* q, const double* cm, const double* tm,
                                               double* g, Index len) { kernel_update<R>(x, q, cm, tm, g, len); }
  static void base(double* x, const double* q, const double* cm, const double* tm, double* g, Index len) {
    kernel_update<R>(x, q, cm, tm, g, len);
  }
};

/// Calls f(std::integral_constant<int, R>) for the block widths with compiled row kernels.
template <typename F>
bool with_width(Index r, F&& f) {
  switch (r) {
    case 2: f(std::integral_constant<int, 2>{}); return true;
    case 3: f(std::integral_constant<int, 3>{}); return true;
    case 4: f(std::integral_constant<int, 4>{}); return true;
    case 5: f(std::integral_constant<int, 5>{}); return true;
    case 6: f(std::integral_constant<int, 6>{}); return true;
    case 7: f(std::integral_constant<int, 7>{}); return true;
    case 8: f(std::integral_constant<int, 8>{}); return true;
    case 9: f(std::integral_constant<int, 9>{}); return true;
    case 10: f(std::integral_constant<int, 10>{}); return true;
    case 11: f(std::integral_constant<int, 11>{}); return true;
    case 12: f(std::integral_constant<int, 12>{}); return true;
    case 16: f(std::integral_constant<int, 16>{}); return true;
    default: return false;
  }
}

}  // namespace

bool has_row_kernels(Index r) {
  return with_width(r, [](auto) {});
}

bool cpu_has_avx2_fma() {
  static const bool yes = __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
  return yes;
}

namespace {
/// K<r>::avx2 or K<r>::base by the CPU, for a width r with compiled kernels (else nothing).
template <template <int> class K, typename... Args>
void dispatch(Index r, Args... args) {
  const bool avx = cpu_has_avx2_fma();
  (void)with_width(r, [&](auto rc) {
    constexpr int R = decltype(rc)::value;
    if (avx) K<R>::avx2(args...);
    else K<R>::base(args...);
  });
}
}  // namespace

void rows_prev_ak(Index r, double* w, const double* prev, const double* q, const double* bt, double* ak, Index len) {
  dispatch<PrevAk>(r, w, prev, q, bt, ak, len);
}

void rows_project(Index r, double* w, const double* q, const double* a, double* cacc, double* gacc, Index len) {
  dispatch<Project>(r, w, q, a, cacc, gacc, len);
}

void rows_update(Index r, double* x, const double* q, const double* cm, const double* tm, double* gacc, Index len) {
  dispatch<Update>(r, x, q, cm, tm, gacc, len);
}

}  // namespace coevo::linalg::detail
