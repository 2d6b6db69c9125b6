// Extreme eigenvalues by a dense eigensolver (small n), coevo's Lanczos (linalg/lanczos.hpp)
// for symmetric and Spectra's Arnoldi for non-symmetric large matrices.
#include "coevo/dynamics/spectral.hpp"

// GCC 12 reports a false -Wuse-after-free inside Spectra's UpperHessenbergEigen (inlined Eigen
// destructors); the pragma covers the Spectra headers only. The one use of Spectra in coevo:
// GenEigsSolver (Arnoldi) in spectral_radius of a non-symmetric matrix.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wuse-after-free"
#include <Spectra/GenEigsSolver.h>
#include <Spectra/MatOp/SparseGenMatProd.h>
#pragma GCC diagnostic pop

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <string>

#include "coevo/core/errors.hpp"
#include "coevo/linalg/lanczos.hpp"

namespace coevo::dynamics {
namespace {

void require_square(const SpMat& A, const char* who) {
  if (A.rows() != A.cols() || A.rows() == 0) {
    std::ostringstream os;
    os << who << ": A must be square and non-empty, got " << A.rows() << " x " << A.cols();
    throw invalid_input(os.str());
  }
}

}  // namespace

SymmetricSpectrum symmetric_extreme_eigenvalues(const Mat& A) {
  if (A.rows() != A.cols() || A.rows() == 0) {
    std::ostringstream os;
    os << "symmetric_extreme_eigenvalues: A must be square and non-empty, got " << A.rows() << " x "
       << A.cols();
    throw invalid_input(os.str());
  }
  Eigen::SelfAdjointEigenSolver<Mat> es(A, Eigen::EigenvaluesOnly);
  if (es.info() != Eigen::Success)
    throw invalid_input("symmetric_extreme_eigenvalues: dense eigensolver failed (non-finite entries?)");
  return {es.eigenvalues()(0), es.eigenvalues()(A.rows() - 1)};
}

namespace {

// c = a Gershgorin bound on |lambda|: c I + A and c I - A are positive semidefinite.
double gershgorin_bound(const SpMat& A) {
  Vec rowsum = Vec::Zero(A.rows());
  for (int k = 0; k < A.outerSize(); ++k)
    for (SpMat::InnerIterator it(A, k); it; ++it) rowsum(it.row()) += std::abs(it.value());
  return rowsum.maxCoeff();
}

// Largest eigenvalue of the positive semidefinite c I + sign A by Lanczos (linalg::lanczos_largest,
// thick restart). First with a small basis (16): a well separated top eigenvalue (a graph
// Laplacian's, set by its hubs) converges in one or two cycles, and the n x basis block and its
// full reorthogonalisation dominate the cost at 10^6 nodes. Only when that does not converge
// in 20 restarts, the larger basis (60) for the clustered case with the full restart budget.
double lanczos_top(const SpMat& A, double c, double sign, const SpectralSettings& s, const char* which) {
  const Index n = A.rows();
  const int restarts = static_cast<int>(std::min<Index>(s.max_iter, std::numeric_limits<int>::max()));
  if (n > 64) {
    const linalg::LanczosTop small = linalg::lanczos_largest(A, c, sign, 16, std::min(restarts, 20), s.eps_rel);
    if (small.converged) return small.lambda;
  }
  const linalg::LanczosTop top = linalg::lanczos_largest(A, c, sign, 60, restarts, s.eps_rel);
  if (!top.converged) {
    std::ostringstream os;
    os << "symmetric_extreme_eigenvalues: Lanczos for " << which << " did not converge on a " << n << " x " << n
       << " matrix in " << s.max_iter << " restarts (eps_rel " << s.eps_rel << ", residual " << top.residual << ")";
    throw invalid_input(os.str());
  }
  return top.lambda;
}

// A in compressed storage (ShiftedSymmetric reads the CSC arrays directly).
const SpMat& compressed(const SpMat& A, SpMat& copy) {
  if (A.isCompressed()) return A;
  copy = A;
  copy.makeCompressed();
  return copy;
}

}  // namespace

SymmetricSpectrum symmetric_extreme_eigenvalues(const SpMat& A, const SpectralSettings& s) {
  require_square(A, "symmetric_extreme_eigenvalues");
  const Index n = A.rows();
  if (n <= std::max<Index>(s.dense_threshold, 3)) return symmetric_extreme_eigenvalues(Mat(A));
  // Lanczos on the shifted, positive semidefinite operators c I + A and c I - A, c = a
  // Gershgorin bound: their largest eigenvalues c + lambda_max and c - lambda_min are >= 0 and of
  // size ~c, so the relative residual test gives an absolute accuracy ~ eps_rel * c on both ends (a
  // Laplacian's lambda_min = 0 is then no problem).
  const double c = gershgorin_bound(A);
  if (c == 0.0) return {0.0, 0.0};
  SpMat copy;
  const SpMat& Ac = compressed(A, copy);
  return {c - lanczos_top(Ac, c, -1.0, s, "lambda_min"), lanczos_top(Ac, c, 1.0, s, "lambda_max") - c};
}

double symmetric_lambda_max(const SpMat& A, const SpectralSettings& s) {
  require_square(A, "symmetric_lambda_max");
  if (A.rows() <= std::max<Index>(s.dense_threshold, 3)) return symmetric_extreme_eigenvalues(Mat(A)).lambda_max;
  const double c = gershgorin_bound(A);
  if (c == 0.0) return 0.0;
  SpMat copy;
  return lanczos_top(compressed(A, copy), c, 1.0, s, "lambda_max") - c;
}

double spectral_radius_symmetric(const SpMat& A, const SpectralSettings& s) {
  const auto sp = symmetric_extreme_eigenvalues(A, s);
  return std::max(std::abs(sp.lambda_min), std::abs(sp.lambda_max));
}

double spectral_radius(const SpMat& A, const SpectralSettings& s) {
  require_square(A, "spectral_radius");
  if (is_symmetric(A)) return spectral_radius_symmetric(A, s);
  const Index n = A.rows();
  if (n <= std::max<Index>(s.dense_threshold, 3)) {
    Eigen::EigenSolver<Mat> es(Mat(A), false);
    if (es.info() != Eigen::Success)
      throw invalid_input("spectral_radius: dense eigensolver failed (non-finite entries?)");
    return es.eigenvalues().cwiseAbs().maxCoeff();
  }
  Spectra::SparseGenMatProd<double, Eigen::ColMajor, int> op(A);
  const Index ncv = std::min<Index>(n, 40);
  Spectra::GenEigsSolver<decltype(op)> eig(op, 3, ncv);
  eig.init();
  eig.compute(Spectra::SortRule::LargestMagn, s.max_iter, s.eps_rel);
  if (eig.info() != Spectra::CompInfo::Successful) {
    std::ostringstream os;
    os << "spectral_radius: Arnoldi did not converge on a " << n << " x " << n << " matrix";
    throw invalid_input(os.str());
  }
  return eig.eigenvalues().cwiseAbs().maxCoeff();
}

double spectral_norm(const SpMat& A, const SpectralSettings& s) {
  if (A.rows() == 0 || A.cols() == 0) return 0.0;
  if (A.rows() == A.cols() && is_symmetric(A)) return spectral_radius_symmetric(A, s);
  // The smaller Gram matrix has the same nonzero eigenvalues.
  const SpMat G = A.rows() >= A.cols() ? SpMat(A.transpose() * A) : SpMat(A * A.transpose());
  const double lmax = symmetric_extreme_eigenvalues(G, s).lambda_max;
  return std::sqrt(std::max(0.0, lmax));
}

bool is_symmetric(const SpMat& A, double tol) {
  if (A.rows() != A.cols()) return false;
  double scale = 0.0;
  for (int k = 0; k < A.outerSize(); ++k)
    for (SpMat::InnerIterator it(A, k); it; ++it) scale = std::max(scale, std::abs(it.value()));
  const SpMat D = A - SpMat(A.transpose());
  for (int k = 0; k < D.outerSize(); ++k)
    for (SpMat::InnerIterator it(D, k); it; ++it)
      if (std::abs(it.value()) > tol * std::max(1.0, scale)) return false;
  return true;
}

}  // namespace coevo::dynamics
