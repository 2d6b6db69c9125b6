// Input checks shared by every public entry point. Each throws coevo::invalid_input with the
// message "<argument>: expected <property>, found <what>" (docs/reliability.md lists every check
// and the test that exercises it).
//
//   coevo::validate::square(A, "A");
//   coevo::validate::schur_stable(A, "A");          // Theorem th:stability needs rho(A) < 1
//   coevo::validate::positive_definite(Q, "Q_1");   // Q_i ≻ 0
//   coevo::validate::in_half_open(rho, 0.0, 1.0, "rho");
#pragma once
#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <sstream>
#include <string>
#include <string_view>

#include "coevo/core/errors.hpp"
#include "coevo/core/types.hpp"

namespace coevo::validate {

/// Throws invalid_input("<argument>: expected <expected>, found <found>").
[[noreturn]] inline void fail(std::string_view argument, std::string_view expected, std::string_view found) {
  std::string s;
  s.reserve(argument.size() + expected.size() + found.size() + 20);
  s.append(argument).append(": expected ").append(expected).append(", found ").append(found);
  throw invalid_input(s);
}

/// The pointer that every "A is not Schur" message carries: the paper's remark after Theorem
/// th:stability (pre-stabilizing gain H).
inline constexpr std::string_view kPreStabilizingHint =
    "; Theorem th:stability needs A Schur: if it is not, choose a pre-stabilizing gain H with "
    "A + B H Schur (the remark after Theorem th:stability), use the controller "
    "kappa(x, y) = H x + K y(x) and pass A + B H in place of A";

namespace detail {
template <typename T>
std::string str(const T& v) {
  std::ostringstream os;
  os.precision(6);
  os << v;
  return os.str();
}
}  // namespace detail

/// Throws unless the scalar `value` is finite.
inline void finite(double value, std::string_view name) {
  if (!std::isfinite(value)) fail(name, "a finite value", detail::str(value));
}

/// Throws unless every entry of `m` is finite.
template <typename Derived>
void finite(const Eigen::DenseBase<Derived>& m, std::string_view name) {
  for (Index j = 0; j < m.cols(); ++j)
    for (Index i = 0; i < m.rows(); ++i)
      if (!std::isfinite(static_cast<double>(m(i, j)))) {
        std::ostringstream os;
        os << "entry (" << i << ", " << j << ") = " << m(i, j);
        fail(name, "finite entries", os.str());
      }
}

/// Throws unless every stored entry of the sparse matrix `m` is finite.
inline void finite(const SpMat& m, std::string_view name) {
  for (int k = 0; k < m.outerSize(); ++k)
    for (SpMat::InnerIterator it(m, k); it; ++it)
      if (!std::isfinite(it.value())) {
        std::ostringstream os;
        os << "entry (" << it.row() << ", " << it.col() << ") = " << it.value();
        fail(name, "finite entries", os.str());
      }
}

/// Throws unless `m` is rows x cols.
template <typename M>
void dimensions(const M& m, Index rows, Index cols, std::string_view name) {
  if (m.rows() != rows || m.cols() != cols) {
    std::ostringstream os;
    os << m.rows() << " x " << m.cols();
    fail(name, detail::str(rows) + " x " + detail::str(cols), os.str());
  }
}

/// Throws unless the vector `v` has `n` entries.
template <typename V>
void size(const V& v, Index n, std::string_view name) {
  if (v.size() != n) fail(name, detail::str(n) + " entries", detail::str(v.size()) + " entries");
}

/// Throws unless `m` is square.
template <typename M>
void square(const M& m, std::string_view name) {
  if (m.rows() != m.cols()) {
    std::ostringstream os;
    os << m.rows() << " x " << m.cols();
    fail(name, "a square matrix", os.str());
  }
}

/// Throws unless `m` has at least one row and column.
template <typename M>
void nonempty(const M& m, std::string_view name) {
  if (m.rows() < 1 || m.cols() < 1) {
    std::ostringstream os;
    os << m.rows() << " x " << m.cols();
    fail(name, "at least 1 x 1", os.str());
  }
}

/// Throws unless the dense matrix `m` is symmetric: |m(i,j) - m(j,i)| <= tol * max(1, max|m|).
template <typename Derived>
void symmetric(const Eigen::MatrixBase<Derived>& m, std::string_view name, double tol = 1e-10) {
  square(m, name);
  if (m.size() == 0) return;
  const double scale = std::max(1.0, static_cast<double>(m.cwiseAbs().maxCoeff()));
  for (Index j = 0; j < m.cols(); ++j)
    for (Index i = j + 1; i < m.rows(); ++i) {
      const double d = std::abs(static_cast<double>(m(i, j) - m(j, i)));
      if (d > tol * scale) {
        std::ostringstream os;
        os << "|" << name << "(" << i << ", " << j << ") - " << name << "(" << j << ", " << i << ")| = " << d;
        fail(name, "a symmetric matrix", os.str());
      }
    }
}

/// Smallest eigenvalue of the symmetric part of a dense square matrix (no checks).
template <typename Derived>
double lambda_min_symmetric(const Eigen::MatrixBase<Derived>& m) {
  if (m.size() == 0) return 0.0;
  const Mat S = 0.5 * (Mat(m) + Mat(m).transpose());
  Eigen::SelfAdjointEigenSolver<Mat> es(S, Eigen::EigenvaluesOnly);
  return es.eigenvalues()(0);
}

/// Throws unless the dense matrix `m` is symmetric positive definite:
/// lambda_min(m) > rel_tol * max(1, max|m|) (and finite). For Q_i ≻ 0, R_i ≻ 0, X ≻ 0.
template <typename Derived>
void positive_definite(const Eigen::MatrixBase<Derived>& m, std::string_view name, double rel_tol = 1e-12) {
  finite(m, name);
  symmetric(m, name);
  nonempty(m, name);
  const double scale = std::max(1.0, static_cast<double>(m.cwiseAbs().maxCoeff()));
  const double lmin = lambda_min_symmetric(m);
  if (!(lmin > rel_tol * scale))
    fail(name, "a symmetric positive definite matrix", "lambda_min = " + detail::str(lmin));
}

/// Throws unless the dense matrix `m` is symmetric positive semidefinite:
/// lambda_min(m) >= -rel_tol * max(1, max|m|).
template <typename Derived>
void positive_semidefinite(const Eigen::MatrixBase<Derived>& m, std::string_view name, double rel_tol = 1e-10) {
  finite(m, name);
  symmetric(m, name);
  if (m.size() == 0) return;
  const double scale = std::max(1.0, static_cast<double>(m.cwiseAbs().maxCoeff()));
  const double lmin = lambda_min_symmetric(m);
  if (!(lmin >= -rel_tol * scale))
    fail(name, "a symmetric positive semidefinite matrix", "lambda_min = " + detail::str(lmin));
}

/// Throws unless `spectral_radius` < 1 - margin; the message points to the pre-stabilizing gain.
inline void schur_radius(double spectral_radius, std::string_view name, double margin = 0.0) {
  if (!(spectral_radius < 1.0 - margin)) {
    std::ostringstream os;
    os.precision(17);
    os << "spectral radius " << spectral_radius << kPreStabilizingHint;
    fail(name, margin > 0 ? "a Schur matrix (spectral radius < 1 - " + detail::str(margin) + ")"
                          : std::string("a Schur matrix (spectral radius < 1)"),
         os.str());
  }
}

/// Spectral radius of a dense square matrix (eigenvalues; symmetric matrices by the symmetric solver).
template <typename Derived>
double spectral_radius(const Eigen::MatrixBase<Derived>& A) {
  if (A.size() == 0) return 0.0;
  const Mat M = A;
  if (M.isApprox(M.transpose(), 0.0)) {
    Eigen::SelfAdjointEigenSolver<Mat> es(M, Eigen::EigenvaluesOnly);
    return es.eigenvalues().cwiseAbs().maxCoeff();
  }
  Eigen::EigenSolver<Mat> es(M, false);
  return es.eigenvalues().cwiseAbs().maxCoeff();
}

/// Throws unless the dense square matrix A is Schur (every |eigenvalue| < 1 - margin), as
/// Theorem th:stability requires; the message names the radius and the pre-stabilizing remedy.
template <typename Derived>
void schur_stable(const Eigen::MatrixBase<Derived>& A, std::string_view name, double margin = 0.0) {
  square(A, name);
  finite(A, name);
  schur_radius(spectral_radius(A), name, margin);
}

/// Throws unless lo <= value <= hi (and value is finite).
inline void in_range(double value, double lo, double hi, std::string_view name) {
  if (!(value >= lo && value <= hi))
    fail(name, "a value in [" + detail::str(lo) + ", " + detail::str(hi) + "]", detail::str(value));
}

/// Throws unless lo <= value < hi (e.g. rho in [0, 1) of Theorem th:stability).
inline void in_half_open(double value, double lo, double hi, std::string_view name) {
  if (!(value >= lo && value < hi))
    fail(name, "a value in [" + detail::str(lo) + ", " + detail::str(hi) + ")", detail::str(value));
}

/// Throws unless value > lo (and finite).
inline void greater_than(double value, double lo, std::string_view name) {
  if (!(value > lo) || !std::isfinite(value)) fail(name, "a finite value > " + detail::str(lo), detail::str(value));
}

/// Throws unless value >= lo (and finite).
inline void at_least(double value, double lo, std::string_view name) {
  if (!(value >= lo) || !std::isfinite(value)) fail(name, "a finite value >= " + detail::str(lo), detail::str(value));
}

}  // namespace coevo::validate
