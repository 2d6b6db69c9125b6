// Dense linear algebra of the scalar-generic interior-point method (detail/dense_ipm.hpp): a
// row-major square matrix of any scalar of scalar_traits.hpp, its products, Cholesky factor,
// triangular inverse and the step to the boundary of the cone. Written with +, -, *, / and
// comparisons only, so that it runs in binary128 without libquadmath.
#pragma once
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cstddef>
#include <limits>
#include <type_traits>
#include <vector>

#include "coevo/core/types.hpp"
#include "coevo/sdp/detail/scalar_traits.hpp"

namespace coevo::sdp::detail {

/// Dense square matrix, row-major.
template <class S>
struct DenseMat {
  int n = 0;
  std::vector<S> a;
  DenseMat() = default;
  explicit DenseMat(int size)
      : n(size), a(static_cast<std::size_t>(size) * static_cast<std::size_t>(size), S(0)) {}
  S& operator()(int i, int j) { return a[static_cast<std::size_t>(i) * static_cast<std::size_t>(n) + static_cast<std::size_t>(j)]; }
  S operator()(int i, int j) const { return a[static_cast<std::size_t>(i) * static_cast<std::size_t>(n) + static_cast<std::size_t>(j)]; }
  void set_zero() { std::fill(a.begin(), a.end(), S(0)); }
};

template <class S>
DenseMat<S> identity(int n, S s) {
  DenseMat<S> I(n);
  for (int i = 0; i < n; ++i) I(i, i) = s;
  return I;
}

template <class S>
DenseMat<S> mul(const DenseMat<S>& A, const DenseMat<S>& B) {
  DenseMat<S> C(A.n);
  for (int i = 0; i < A.n; ++i)
    for (int k = 0; k < A.n; ++k) {
      const S aik = A(i, k);
      if (aik == 0) continue;
      for (int j = 0; j < A.n; ++j) C(i, j) += aik * B(k, j);
    }
  return C;
}

template <class S>
void axpy(std::type_identity_t<S> w, const DenseMat<S>& B, DenseMat<S>& A) {  // A += w B
  for (std::size_t t = 0; t < A.a.size(); ++t) A.a[t] += w * B.a[t];
}

template <class S>
DenseMat<S> sym(const DenseMat<S>& A) {
  DenseMat<S> M(A.n);
  for (int i = 0; i < A.n; ++i)
    for (int j = 0; j < A.n; ++j) M(i, j) = (A(i, j) + A(j, i)) / 2;
  return M;
}

template <class S>
S dot(const DenseMat<S>& A, const DenseMat<S>& B) {
  S s = 0;
  for (std::size_t t = 0; t < A.a.size(); ++t) s += A.a[t] * B.a[t];
  return s;
}

/// Lower Cholesky factor of a symmetric matrix; false if it is not positive definite.
template <class S>
bool cholesky(const DenseMat<S>& A, DenseMat<S>& L) {
  L = DenseMat<S>(A.n);
  for (int j = 0; j < A.n; ++j) {
    S d = A(j, j);
    for (int k = 0; k < j; ++k) d -= L(j, k) * L(j, k);
    if (!(d > 0)) return false;
    const S ljj = ScalarTraits<S>::sqrt(d);
    L(j, j) = ljj;
    for (int i = j + 1; i < A.n; ++i) {
      S s = A(i, j);
      for (int k = 0; k < j; ++k) s -= L(i, k) * L(j, k);
      L(i, j) = s / ljj;
    }
  }
  return true;
}

/// Solves L L' v = b in place.
template <class S>
void cholesky_solve(const DenseMat<S>& L, std::vector<S>& b) {
  const int n = L.n;
  for (int i = 0; i < n; ++i) {
    S s = b[static_cast<std::size_t>(i)];
    for (int k = 0; k < i; ++k) s -= L(i, k) * b[static_cast<std::size_t>(k)];
    b[static_cast<std::size_t>(i)] = s / L(i, i);
  }
  for (int i = n - 1; i >= 0; --i) {
    S s = b[static_cast<std::size_t>(i)];
    for (int k = i + 1; k < n; ++k) s -= L(k, i) * b[static_cast<std::size_t>(k)];
    b[static_cast<std::size_t>(i)] = s / L(i, i);
  }
}

/// L^{-1} (lower triangular inverse).
template <class S>
DenseMat<S> lower_inverse(const DenseMat<S>& L) {
  const int n = L.n;
  DenseMat<S> Li(n);
  for (int j = 0; j < n; ++j) {
    Li(j, j) = 1 / L(j, j);
    for (int i = j + 1; i < n; ++i) {
      S s = 0;
      for (int k = j; k < i; ++k) s -= L(i, k) * Li(k, j);
      Li(i, j) = s / L(i, i);
    }
  }
  return Li;
}

/// Largest step a in (0, inf] with V + a dV positive definite, from the eigenvalues (in double) of
/// Li dV Li' where Li = L^{-1}, V = L L' (they only decide how far to step: the new iterate must
/// then pass a Cholesky factorization in S).
template <class S>
double step_to_boundary(const DenseMat<S>& Li, const DenseMat<S>& dV) {
  const int n = Li.n;
  DenseMat<S> T(n);  // Li dV
  for (int i = 0; i < n; ++i)
    for (int k = 0; k <= i; ++k) {
      const S lik = Li(i, k);
      if (lik == 0) continue;
      for (int j = 0; j < n; ++j) T(i, j) += lik * dV(k, j);
    }
  Mat W(n, n);  // T Li'
  for (int i = 0; i < n; ++i)
    for (int j = 0; j <= i; ++j) {
      S s = 0;
      for (int k = 0; k <= j; ++k) s += T(i, k) * Li(j, k);
      W(i, j) = W(j, i) = static_cast<double>(s);
    }
  double lmin = W(0, 0);
  if (n > 1) {
    Eigen::SelfAdjointEigenSolver<Mat> es(W, Eigen::EigenvaluesOnly);
    if (es.info() != Eigen::Success) return 0.0;
    lmin = es.eigenvalues()(0);
  }
  return lmin < 0 ? -1.0 / lmin : std::numeric_limits<double>::infinity();
}

}  // namespace coevo::sdp::detail
