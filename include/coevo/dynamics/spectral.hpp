// Extreme eigenvalues, spectral radius and 2-norm of (large, sparse) matrices: a dense
// eigensolver below `dense_threshold`; above it, for symmetric matrices coevo's one Lanczos
// (linalg::lanczos_largest, linalg/lanczos.hpp) and for non-symmetric ones Spectra's Arnoldi
// (GenEigsSolver, in spectral_radius only: the one use of Spectra in coevo).
#pragma once
#include "coevo/core/types.hpp"

namespace coevo::dynamics {

struct SpectralSettings {
  Index dense_threshold = 300;  ///< n <= this: dense eigensolver (exact to rounding)
  /// Lanczos / Arnoldi relative tolerance: the residual of the Ritz pair is at most
  /// eps_rel * max(|lambda|, eps^(2/3)) of the shifted operator (see symmetric_extreme_eigenvalues).
  double eps_rel = 1e-12;
  Index max_iter = 3000;        ///< Lanczos / Arnoldi restarts
  bool operator==(const SpectralSettings&) const = default;
};

/// lambda_min and lambda_max of a symmetric matrix (reads both triangles; the caller guarantees
/// symmetry). Throws invalid_input if A is not square or empty, coevo::invalid_input if Lanczos
/// does not converge (message says so).
struct SymmetricSpectrum {
  double lambda_min = 0.0;
  double lambda_max = 0.0;
};
[[nodiscard]] SymmetricSpectrum symmetric_extreme_eigenvalues(const SpMat& A,
                                                              const SpectralSettings& s = {});
[[nodiscard]] SymmetricSpectrum symmetric_extreme_eigenvalues(const Mat& A);
/// lambda_max alone (one Lanczos run instead of two). The top of a graph Laplacian is set by
/// its hubs and well separated, so this converges in a few restarts even at 10^6 nodes, where
/// lambda_min (a cluster near 0) can take thousands.
[[nodiscard]] double symmetric_lambda_max(const SpMat& A, const SpectralSettings& s = {});

/// max |lambda| of a symmetric matrix (= its 2-norm).
[[nodiscard]] double spectral_radius_symmetric(const SpMat& A, const SpectralSettings& s = {});
/// max |lambda| of a general square matrix (dense eigensolver or Arnoldi).
[[nodiscard]] double spectral_radius(const SpMat& A, const SpectralSettings& s = {});
/// ||A||_2 = sqrt(lambda_max(A^T A)) for any (rectangular) A.
[[nodiscard]] double spectral_norm(const SpMat& A, const SpectralSettings& s = {});
/// True when A is symmetric to tol * max|A| (sparse check, no densification).
[[nodiscard]] bool is_symmetric(const SpMat& A, double tol = 1e-12);

}  // namespace coevo::dynamics
