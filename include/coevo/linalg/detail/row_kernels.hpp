// Row kernels of the block Lanczos step (linalg/lanczos.hpp), compiled in
// src/linalg/row_kernels.cpp twice, for AVX2 + FMA and for the baseline ISA, and chosen at run time
// by the CPU. Row-major n x r blocks, r x r matrices row-major; `len` rows from the given pointers.
#pragma once
#include "coevo/core/types.hpp"

namespace coevo::linalg::detail {

/// True when the kernels below are compiled for block width r (2..12 and 16); callers use the
/// Eigen path for other widths.
[[nodiscard]] bool has_row_kernels(Index r);

/// True when the running CPU has AVX2 and FMA (the kernels then use them).
[[nodiscard]] bool cpu_has_avx2_fma();

/// w <- w - prev B^T (prev may be null: w unchanged), then ak += q^T w.
void rows_prev_ak(Index r, double* w, const double* prev, const double* q, const double* bt, double* ak, Index len);

/// w <- w - q a, then cacc += q^T w and gacc += w^T w.
void rows_project(Index r, double* w, const double* q, const double* a, double* cacc, double* gacc, Index len);

/// x <- (x - q C) T, gacc += x^T x (q may be null: x <- x T; gacc may be null: no Gram matrix).
void rows_update(Index r, double* x, const double* q, const double* cm, const double* tm, double* gacc, Index len);

}  // namespace coevo::linalg::detail
