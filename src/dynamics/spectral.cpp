// Extreme eigenvalues by a dense eigensolver (small n) or Spectra's Lanczos / Arnoldi (large n).
#include "coevo/dynamics/spectral.hpp"

// GCC 12 reports a false -Wuse-after-free inside Spectra's UpperHessenbergEigen (inlined Eigen
// destructors); the pragma covers the Spectra headers only.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wuse-after-free"
#include <Spectra/GenEigsSolver.h>
#include <Spectra/MatOp/SparseGenMatProd.h>
#include <Spectra/MatOp/SparseSymMatProd.h>
#include <Spectra/SymEigsSolver.h>
#pragma GCC diagnostic pop

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <sstream>
#include <string>

#include "coevo/core/errors.hpp"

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

// Largest eigenvalue of the positive semidefinite M by Lanczos (Spectra, implicitly restarted).
// First with a small basis (ncv = 16): a well separated top eigenvalue (a graph Laplacian's,
// set by its hubs) converges in one cycle, and the n x ncv basis and its full
// reorthogonalisation dominate the cost at 10^6 nodes (ncv = 60: 17 s and 480 MB; ncv = 16:
// under 3 s). Only when that does not converge in a few restarts, the larger basis for the
// clustered case with the full restart budget.
double lanczos_top(const SpMat& M, const SpectralSettings& s, const char* which) {
  const Index n = M.rows();
  Spectra::SparseSymMatProd<double, Eigen::Lower, Eigen::ColMajor, int> op(M);
  if (n > 64) {
    Spectra::SymEigsSolver<decltype(op)> small(op, 1, 16);
    small.init();
    small.compute(Spectra::SortRule::LargestAlge, std::min<Index>(s.max_iter, 20), s.eps_rel);
    if (small.info() == Spectra::CompInfo::Successful) return small.eigenvalues()(0);
  }
  const Index ncv = std::min<Index>(n, 60);
  Spectra::SymEigsSolver<decltype(op)> eig(op, 1, ncv);
  eig.init();
  eig.compute(Spectra::SortRule::LargestAlge, s.max_iter, s.eps_rel);
  if (eig.info() != Spectra::CompInfo::Successful) {
    std::ostringstream os;
    os << "symmetric_extreme_eigenvalues: Lanczos for " << which << " did not converge on a " << n << " x " << n
       << " matrix in " << s.max_iter << " restarts (eps_rel " << s.eps_rel << ")";
    throw invalid_input(os.str());
  }
  return eig.eigenvalues()(0);
}

SpMat shifted(const SpMat& A, double c, double sign) {
  SpMat I(A.rows(), A.cols());
  I.setIdentity();
  return SpMat(c * I + sign * A);
}

}  // namespace

SymmetricSpectrum symmetric_extreme_eigenvalues(const SpMat& A, const SpectralSettings& s) {
  require_square(A, "symmetric_extreme_eigenvalues");
  const Index n = A.rows();
  if (n <= std::max<Index>(s.dense_threshold, 3)) return symmetric_extreme_eigenvalues(Mat(A));
  // Lanczos on the shifted, positive semidefinite operators c I + A and c I - A, c = a
  // Gershgorin bound: their largest eigenvalues c + lambda_max and c - lambda_min are >= 0 and of
  // size ~c, so Spectra's relative test gives an absolute accuracy ~ eps_rel * c on both ends (a
  // Laplacian's lambda_min = 0 is then no problem).
  const double c = gershgorin_bound(A);
  if (c == 0.0) return {0.0, 0.0};
  return {c - lanczos_top(shifted(A, c, -1.0), s, "lambda_min"), lanczos_top(shifted(A, c, 1.0), s, "lambda_max") - c};
}

double symmetric_lambda_max(const SpMat& A, const SpectralSettings& s) {
  require_square(A, "symmetric_lambda_max");
  if (A.rows() <= std::max<Index>(s.dense_threshold, 3)) return symmetric_extreme_eigenvalues(Mat(A)).lambda_max;
  const double c = gershgorin_bound(A);
  if (c == 0.0) return 0.0;
  return lanczos_top(shifted(A, c, 1.0), s, "lambda_max") - c;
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
