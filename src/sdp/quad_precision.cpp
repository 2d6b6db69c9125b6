// Binary128 re-solve of tiny SDPs (src/sdp/quad_precision.hpp, docs/sdp.md "Quad precision
// re-solve").
//
// A plain dense implementation of the same method as solver.cpp, written for clarity rather than
// speed: the problems it is used on have a few dozen rows. Only +, -, *, / and comparisons of the
// quad type are used (GCC and Clang implement them for __float128 without libquadmath); the
// square root is two Newton steps from the double one, and the step-length eigenvalues are taken
// in double (they only decide how far to step; definiteness of the new iterate is then verified by
// a quad Cholesky factorization).
#include "coevo/sdp/detail/quad_precision.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cfloat>
#include <cmath>
#include <cstdio>
#include <limits>
#include <vector>

#include "coevo/core/errors.hpp"
#include "coevo/core/timer.hpp"
#include "coevo/sdp/certificate.hpp"

namespace coevo::sdp::detail {
namespace {

#if defined(__SIZEOF_FLOAT128__)
__extension__ typedef __float128 real;
constexpr int kBits = 113;
#else
typedef long double real;
constexpr int kBits = LDBL_MANT_DIG;
#endif

std::string fmt_g(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g", v);
  return buf;
}

real qabs(real a) { return a < 0 ? -a : a; }

real qsqrt(real a) {
  if (!(a > 0)) return 0;
  if (a - a != 0) return a;  // +inf (the scaling loop below would never end)
  // Bring a into the range of double by exact powers of 4 (the quad exponent range is far wider).
  const real up = real(1ULL << 50) * real(1ULL << 50);  // 2^100
  real scale = 1;
  while (a < real(1e-280)) {
    a *= up * up;
    scale /= up;
  }
  while (a > real(1e280)) {
    a /= up * up;
    scale *= up;
  }
  real y = std::sqrt(static_cast<double>(a));
  y = (y + a / y) / 2;  // each Newton step doubles the correct bits: 53 -> 106 -> 212
  y = (y + a / y) / 2;
  return y * scale;
}

// Dense square matrix, row-major.
struct QMat {
  int n = 0;
  std::vector<real> a;
  QMat() = default;
  explicit QMat(int size) : n(size), a(static_cast<std::size_t>(size) * static_cast<std::size_t>(size), real(0)) {}
  real& operator()(int i, int j) { return a[static_cast<std::size_t>(i) * static_cast<std::size_t>(n) + static_cast<std::size_t>(j)]; }
  real operator()(int i, int j) const { return a[static_cast<std::size_t>(i) * static_cast<std::size_t>(n) + static_cast<std::size_t>(j)]; }
  void set_zero() { std::fill(a.begin(), a.end(), real(0)); }
};

QMat identity(int n, real s) {
  QMat I(n);
  for (int i = 0; i < n; ++i) I(i, i) = s;
  return I;
}

QMat mul(const QMat& A, const QMat& B) {
  QMat C(A.n);
  for (int i = 0; i < A.n; ++i)
    for (int k = 0; k < A.n; ++k) {
      const real aik = A(i, k);
      if (aik == 0) continue;
      for (int j = 0; j < A.n; ++j) C(i, j) += aik * B(k, j);
    }
  return C;
}

void axpy(real w, const QMat& B, QMat& A) {  // A += w B
  for (std::size_t t = 0; t < A.a.size(); ++t) A.a[t] += w * B.a[t];
}

QMat sym(const QMat& A) {
  QMat S(A.n);
  for (int i = 0; i < A.n; ++i)
    for (int j = 0; j < A.n; ++j) S(i, j) = (A(i, j) + A(j, i)) / 2;
  return S;
}

real dot(const QMat& A, const QMat& B) {
  real s = 0;
  for (std::size_t t = 0; t < A.a.size(); ++t) s += A.a[t] * B.a[t];
  return s;
}

// Lower Cholesky factor of a symmetric matrix; false if it is not positive definite.
bool cholesky(const QMat& A, QMat& L) {
  L = QMat(A.n);
  for (int j = 0; j < A.n; ++j) {
    real d = A(j, j);
    for (int k = 0; k < j; ++k) d -= L(j, k) * L(j, k);
    if (!(d > 0)) return false;
    const real ljj = qsqrt(d);
    L(j, j) = ljj;
    for (int i = j + 1; i < A.n; ++i) {
      real s = A(i, j);
      for (int k = 0; k < j; ++k) s -= L(i, k) * L(j, k);
      L(i, j) = s / ljj;
    }
  }
  return true;
}

// Solves L L' v = b in place.
void cholesky_solve(const QMat& L, std::vector<real>& b) {
  const int n = L.n;
  for (int i = 0; i < n; ++i) {
    real s = b[static_cast<std::size_t>(i)];
    for (int k = 0; k < i; ++k) s -= L(i, k) * b[static_cast<std::size_t>(k)];
    b[static_cast<std::size_t>(i)] = s / L(i, i);
  }
  for (int i = n - 1; i >= 0; --i) {
    real s = b[static_cast<std::size_t>(i)];
    for (int k = i + 1; k < n; ++k) s -= L(k, i) * b[static_cast<std::size_t>(k)];
    b[static_cast<std::size_t>(i)] = s / L(i, i);
  }
}

// L^{-1} (lower triangular inverse).
QMat lower_inverse(const QMat& L) {
  const int n = L.n;
  QMat Li(n);
  for (int j = 0; j < n; ++j) {
    Li(j, j) = 1 / L(j, j);
    for (int i = j + 1; i < n; ++i) {
      real s = 0;
      for (int k = j; k < i; ++k) s -= L(i, k) * Li(k, j);
      Li(i, j) = s / L(i, i);
    }
  }
  return Li;
}

// Largest step a in (0, inf] with V + a dV positive definite, from the eigenvalues (in double) of
// Li dV Li' where Li = L^{-1}, V = L L'.
double step_to_boundary(const QMat& Li, const QMat& dV) {
  const int n = Li.n;
  QMat T(n);  // Li dV
  for (int i = 0; i < n; ++i)
    for (int k = 0; k <= i; ++k) {
      const real lik = Li(i, k);
      if (lik == 0) continue;
      for (int j = 0; j < n; ++j) T(i, j) += lik * dV(k, j);
    }
  Mat S(n, n);  // T Li'
  for (int i = 0; i < n; ++i)
    for (int j = 0; j <= i; ++j) {
      real s = 0;
      for (int k = 0; k <= j; ++k) s += T(i, k) * Li(j, k);
      S(i, j) = S(j, i) = static_cast<double>(s);
    }
  double lmin = S(0, 0);
  if (n > 1) {
    Eigen::SelfAdjointEigenSolver<Mat> es(S, Eigen::EigenvaluesOnly);
    if (es.info() != Eigen::Success) return 0.0;
    lmin = es.eigenvalues()(0);
  }
  return lmin < 0 ? -1.0 / lmin : std::numeric_limits<double>::infinity();
}

// One stored entry of F_i in the quad problem: every LP entry becomes its own 1 x 1 block.
struct QEntry {
  int block, r, c;
  real v;
};

using Blocks = std::vector<QMat>;

struct QuadProblem {
  int m = 0;
  std::vector<int> size;                   // per quad block
  std::vector<int> base;                   // original block -> first quad block
  std::vector<std::vector<QEntry>> F;      // F[0..m]
  std::vector<real> c;
  int ntot = 0;

  explicit QuadProblem(const Problem& p) : m(static_cast<int>(p.num_variables())) {
    for (const auto& b : p.blocks) {
      base.push_back(static_cast<int>(size.size()));
      if (b.kind == BlockKind::Dense) {
        size.push_back(static_cast<int>(b.size));
      } else {
        for (Index t = 0; t < b.size; ++t) size.push_back(1);
      }
      ntot += static_cast<int>(b.size);
    }
    F.resize(static_cast<std::size_t>(m) + 1);
    for (std::size_t i = 0; i < p.F.size(); ++i)
      for (const auto& e : p.F[i]) {
        const auto k = static_cast<std::size_t>(e.block);
        if (p.blocks[k].kind == BlockKind::Dense)
          F[i].push_back({base[k], static_cast<int>(e.row), static_cast<int>(e.col), real(e.value)});
        else
          F[i].push_back({base[k] + static_cast<int>(e.row), 0, 0, real(e.value)});
      }
    for (int i = 0; i < m; ++i) c.push_back(real(p.c(i)));
    // positions (r, c) and (c, r) of every F_i, i >= 1, per block: the entries of X^{-1} F_j Y
    // that the Schur matrix reads
    needed.resize(size.size());
    std::vector<std::vector<char>> seen(size.size());
    for (std::size_t k = 0; k < size.size(); ++k)
      seen[k].assign(static_cast<std::size_t>(size[k]) * static_cast<std::size_t>(size[k]), 0);
    for (std::size_t i = 1; i < F.size(); ++i)
      for (const auto& e : F[i])
        for (const auto& [a, b] : {std::pair{e.r, e.c}, std::pair{e.c, e.r}}) {
          const auto k = static_cast<std::size_t>(e.block);
          char& flag = seen[k][static_cast<std::size_t>(a) * static_cast<std::size_t>(size[k]) + static_cast<std::size_t>(b)];
          if (!flag) needed[k].emplace_back(a, b);
          flag = 1;
        }
  }
  std::vector<std::vector<std::pair<int, int>>> needed;

  [[nodiscard]] Blocks zeros() const {
    Blocks B;
    for (int s : size) B.emplace_back(s);
    return B;
  }
  void scatter(std::size_t i, real w, Blocks& out) const {  // out += w F_i
    for (const auto& e : F[i]) {
      out[static_cast<std::size_t>(e.block)](e.r, e.c) += w * e.v;
      if (e.r != e.c) out[static_cast<std::size_t>(e.block)](e.c, e.r) += w * e.v;
    }
  }
  [[nodiscard]] real inner(std::size_t i, const Blocks& G) const {  // <F_i, G> (G need not be symmetric)
    real s = 0;
    for (const auto& e : F[i]) {
      const QMat& B = G[static_cast<std::size_t>(e.block)];
      s += e.r == e.c ? e.v * B(e.r, e.r) : e.v * (B(e.r, e.c) + B(e.c, e.r));
    }
    return s;
  }
};

real blocks_dot(const Blocks& A, const Blocks& B) {
  real s = 0;
  for (std::size_t k = 0; k < A.size(); ++k) s += dot(A[k], B[k]);
  return s;
}

// Quad blocks -> a double BlockMatrix with the original structure.
BlockMatrix to_double(const Problem& p, const QuadProblem& q, const Blocks& B) {
  BlockMatrix out = BlockMatrix::zeros(p.blocks);
  for (std::size_t k = 0; k < p.blocks.size(); ++k) {
    const int b0 = q.base[k];
    if (p.blocks[k].kind == BlockKind::Dense) {
      const QMat& Q = B[static_cast<std::size_t>(b0)];
      for (int i = 0; i < Q.n; ++i)
        for (int j = 0; j < Q.n; ++j) out.blocks[k](i, j) = static_cast<double>(Q(i, j));
    } else {
      for (Index t = 0; t < p.blocks[k].size; ++t)
        out.blocks[k](t, 0) = static_cast<double>(B[static_cast<std::size_t>(b0 + t)](0, 0));
    }
  }
  return out;
}

bool positive_definite(const std::vector<BlockSpec>& spec, const BlockMatrix& M) {
  for (std::size_t k = 0; k < spec.size(); ++k) {
    if (spec[k].kind == BlockKind::Diagonal) {
      if (!(M.blocks[k].minCoeff() > 0.0)) return false;
    } else {
      Eigen::LLT<Mat> llt(M.blocks[k]);
      if (llt.info() != Eigen::Success) return false;
    }
  }
  return true;
}

}  // namespace

int quad_mantissa_bits() { return kBits; }

double quad_iteration_flops(const Problem& p) {
  const auto m = static_cast<double>(p.num_variables());
  double f = m * m * m / 3.0;
  for (const auto& b : p.blocks) {
    const auto n = static_cast<double>(b.size);
    // per constraint: X^{-1} F_j Y (at most 2 n^3 per block), then <F_i, G_j> for all i (at most
    // m n^2); per iteration: factors, inverses, the two directions and four step lengths (~14 n^3)
    // (and ~200 flops' worth of allocations and small eigenproblems per block: LP entries are 1 x 1 blocks)
    f += b.kind == BlockKind::Dense ? m * (2.0 * n * n * n + m * n * n) + 14.0 * n * n * n + 200.0
                                    : m * n * (2.0 + m) + 214.0 * n;
  }
  return f;
}

namespace {

// Largest eigenvalue (in double) over the blocks.
double lambda_max(const Blocks& B) {
  double v = 0.0;
  for (const QMat& Q : B) {
    Mat D(Q.n, Q.n);
    for (int i = 0; i < Q.n; ++i)
      for (int j = 0; j < Q.n; ++j) D(i, j) = static_cast<double>(Q(i, j));
    Eigen::SelfAdjointEigenSolver<Mat> es(D, Eigen::EigenvaluesOnly);
    if (es.info() == Eigen::Success) v = std::max(v, es.eigenvalues().maxCoeff());
  }
  return v;
}

// One run from X0 = start_X I, Y0 = start_Y I, at most st.max_iter iterations; the log and the
// callback number its iterations from first_iteration and time them from elapsed_s plus `clock`.
// *grown_X / *grown_Y receive lambda_max of the last iterate.
QuadOutcome quad_run(const Problem& p, double start_X, double start_Y, const Settings& st, int first_iteration,
                     double elapsed_s, const Timer& clock, double* grown_X, double* grown_Y);

}  // namespace

QuadOutcome solve_in_quad_precision(const Problem& p, double start_X, double start_Y, const Settings& st,
                                    int first_iteration, double elapsed_s) {
  p.validate();
  if (!(start_X > 0 && start_Y > 0) || !std::isfinite(start_X) || !std::isfinite(start_Y))
    throw invalid_input("solve_in_quad_precision: the start scales must be finite and > 0, got " + fmt_g(start_X) +
                        " and " + fmt_g(start_Y));
  // As in Solver::solve(): when a run fails after its iterates outgrew the start tenfold, start
  // again at ten times the size reached (at most twice). st.max_iter bounds all runs together.
  Timer clock;
  QuadOutcome out;
  int iterations = 0;
  std::string restarts;
  for (int attempt = 0; attempt < 3; ++attempt) {
    double gx = 0.0, gy = 0.0;
    Settings sa = st;
    sa.time_limit_s = st.time_limit_s - clock.seconds();
    sa.max_iter = st.max_iter - iterations;
    out = quad_run(p, start_X, start_Y, sa, first_iteration + iterations, elapsed_s, clock, &gx, &gy);
    if (out.accepted) out.result.info.iterations += iterations;  // earlier attempts count too
    iterations += out.iterations;
    out.iterations = iterations;
    const bool grew = std::isfinite(gx) && std::isfinite(gy) && std::max(gx / start_X, gy / start_Y) >= 10.0;
    if (out.accepted || !grew || attempt == 2 || iterations >= st.max_iter || clock.seconds() >= st.time_limit_s)
      break;
    start_X = 10.0 * std::max(gx, start_X);
    start_Y = 10.0 * std::max(gy, start_Y);
    restarts += "; the run from the previous start stopped (" + out.why + ") after outgrowing it, restarted from X0 = " +
                fmt_g(start_X) + " I, Y0 = " + fmt_g(start_Y) + " I";
  }
  out.why += restarts;
  return out;
}

namespace {

QuadOutcome quad_run(const Problem& p, double start_X, double start_Y, const Settings& st, int first_iteration,
                     double elapsed_s, const Timer& clock, double* grown_X, double* grown_Y) {
  QuadOutcome out;
  Timer timer;
  const QuadProblem q(p);
  const int m = q.m;
  const std::size_t nb = q.size.size();
  const real n = real(std::max(q.ntot, 1));

  real norm_F0 = 0, norm_c = 0;
  {
    Blocks F0 = q.zeros();
    q.scatter(0, 1, F0);
    norm_F0 = qsqrt(blocks_dot(F0, F0));
    for (const real ci : q.c) norm_c += ci * ci;
    norm_c = qsqrt(norm_c);
  }

  std::vector<real> x(static_cast<std::size_t>(m), real(0));
  Blocks X, Y;
  for (int s : q.size) {
    X.push_back(identity(s, real(start_X)));
    Y.push_back(identity(s, real(start_Y)));
  }

  const double gamma = st.step_to_boundary;
  const int max_iterations = st.max_iter;
  constexpr int kStallIterations = 15;
  constexpr double kEndgameScore = 100.0;
  constexpr double kEndgameSigma = 0.3;
  double best_score = std::numeric_limits<double>::infinity();
  int last_progress = 0;
  double step_p = 0, step_d = 0, sigma_used = 0;
  bool have_candidate = false;
  int candidate_it = 0;

  for (int it = 0;; ++it) {
    // ---- residuals at the current iterate ----
    Blocks Rp = q.zeros();  // sum x_i F_i - F_0 - X
    q.scatter(0, -1, Rp);
    for (int i = 0; i < m; ++i) q.scatter(static_cast<std::size_t>(i) + 1, x[static_cast<std::size_t>(i)], Rp);
    for (std::size_t k = 0; k < nb; ++k) axpy(-1, X[k], Rp[k]);
    std::vector<real> rd(static_cast<std::size_t>(m));  // c - <F_i, Y>
    real rd2 = 0;
    for (int i = 0; i < m; ++i) {
      rd[static_cast<std::size_t>(i)] = q.c[static_cast<std::size_t>(i)] - q.inner(static_cast<std::size_t>(i) + 1, Y);
      rd2 += rd[static_cast<std::size_t>(i)] * rd[static_cast<std::size_t>(i)];
    }
    real pobj = 0;
    for (int i = 0; i < m; ++i) pobj += q.c[static_cast<std::size_t>(i)] * x[static_cast<std::size_t>(i)];
    const real dobj = q.inner(0, Y);
    const real mu = blocks_dot(X, Y) / n;
    const double rel_gap = static_cast<double>(qabs(pobj - dobj) / (1 + qabs(pobj) + qabs(dobj)));
    const double pinf = static_cast<double>(qsqrt(blocks_dot(Rp, Rp)) / (1 + norm_F0));
    const double dinf = static_cast<double>(qsqrt(rd2) / (1 + norm_c));
    const double score = std::max({rel_gap / st.eps_gap, pinf / st.eps_feas, dinf / st.eps_feas});

    IterationInfo ii;
    ii.iteration = first_iteration + it;
    ii.primal_objective = static_cast<double>(pobj);
    ii.dual_objective = static_cast<double>(dobj);
    ii.rel_gap = rel_gap;
    ii.primal_infeasibility = pinf;
    ii.dual_infeasibility = dinf;
    ii.mu = static_cast<double>(mu);
    ii.step_primal = step_p;
    ii.step_dual = step_d;
    ii.sigma = sigma_used;
    ii.time_s = elapsed_s + clock.seconds();
    if (st.verbose) {
      char line[200];
      std::snprintf(line, sizeof line, "%3d %+.7e %+.7e %9.2e %9.2e %9.2e %9.2e %8.2e %8.2e %7.2e\n", ii.iteration,
                    ii.primal_objective, ii.dual_objective, rel_gap, pinf, dinf, ii.mu, step_p, step_d, sigma_used);
      *st.log << line;
    }
    if (st.callback) st.callback(ii);
    out.iterations = it;

    // ---- independent check of the double rounding (tests the rounded pair, not this loop) ----
    if (score <= 1.0) {
      Vec xd(m);
      for (int i = 0; i < m; ++i) xd(i) = static_cast<double>(x[static_cast<std::size_t>(i)]);
      BlockMatrix Xd = to_double(p, q, X), Yd = to_double(p, q, Y);
      const SolutionCheck chk = check_solution(p, xd, Yd, &Xd);
      const bool pd_X = positive_definite(p.blocks, Xd), pd_Y = positive_definite(p.blocks, Yd);
      const bool pass = chk.slack_residual <= st.eps_feas && chk.dual_equation_residual <= st.eps_feas &&
                        chk.rel_gap <= st.eps_gap && chk.primal_cone_violation <= st.eps_feas &&
                        chk.min_lambda_Y >= 0.0 && pd_X && pd_Y;
      if (st.verbose) {
        char line[200];
        std::snprintf(line, sizeof line, "    (rounded to double: rel-gap %.2e, p-infeas %.2e, d-infeas %.2e, X %s, Y %s, "
                      "lambda_min(Y) %.2e)\n",
                      chk.rel_gap, chk.slack_residual, chk.dual_equation_residual, pd_X ? "PD" : "not PD",
                      pd_Y ? "PD" : "not PD", chk.min_lambda_Y);
        *st.log << line;
      }
      if (pass) {
        Result& r = out.result;
        r.status = Status::Solved;
        r.x = std::move(xd);
        r.X = std::move(Xd);
        r.Y = std::move(Yd);
        r.info.iterations = it;
        r.info.primal_objective = chk.primal_objective;
        r.info.dual_objective = chk.dual_objective;
        r.info.rel_gap = chk.rel_gap;
        r.info.primal_infeasibility = chk.slack_residual;
        r.info.dual_infeasibility = chk.dual_equation_residual;
        r.info.mu = chk.complementarity / static_cast<double>(n);
        have_candidate = true;
        candidate_it = it;
        if (score <= 1e-2) {
          out.why = "tolerances met in quad precision with 100x margin and by the rounded pair";
          break;
        }
      } else if (have_candidate && (!pd_X || !pd_Y || chk.min_lambda_Y < 0.0)) {
        // Smaller mu makes the rounded X or Y indefinite: an earlier iterate passed, keep it.
        out.why = "tolerances met by the rounded pair of quad iteration " + std::to_string(first_iteration + candidate_it) +
                  "; the next iterate rounds to an indefinite X or Y";
        break;
      }
    }
    if (score < 0.9 * best_score) {
      best_score = score;
      last_progress = it;
    }
    if (it - last_progress >= kStallIterations) {
      out.why = "no 10% progress of the worst relative error in " + std::to_string(kStallIterations) + " iterations";
      break;
    }
    if (it >= max_iterations) {
      out.why = "Settings::max_iter reached (it counts the iterations of all quad runs together)";
      break;
    }
    if (timer.seconds() > st.time_limit_s) {
      out.why = "time limit";
      break;
    }

    // ---- Schur matrix M_ij = <F_i, X^{-1} F_j Y> (HKM) ----
    // Cholesky factors of X and Y (inverse factors Li, reused by the step lengths) and X^{-1}
    Blocks Xinv, LiX, LiY;
    for (std::size_t k = 0; k < nb; ++k) {
      QMat L, LY;
      if (!cholesky(X[k], L) || !cholesky(Y[k], LY)) {
        out.why = "lost positive definiteness of X or Y";
        goto done;
      }
      const QMat Li = lower_inverse(L);
      QMat Xi(L.n);  // Li' Li
      for (int i = 0; i < L.n; ++i)
        for (int j = 0; j < L.n; ++j) {
          real s = 0;
          for (int t = std::max(i, j); t < L.n; ++t) s += Li(t, i) * Li(t, j);
          Xi(i, j) = s;
        }
      Xinv.push_back(std::move(Xi));
      LiX.push_back(Li);
      LiY.push_back(lower_inverse(LY));
    }
    {
      // M_ij = <F_i, X^{-1} F_j Y>: W = X^{-1} F_j from the entries of F_j, then W Y only at the
      // positions that some F_i reads
      QMat M(m);
      Blocks G = q.zeros(), W = q.zeros();
      std::vector<char> touched(nb);
      for (int j = 0; j < m; ++j) {
        std::fill(touched.begin(), touched.end(), 0);
        for (const auto& e : q.F[static_cast<std::size_t>(j) + 1]) touched[static_cast<std::size_t>(e.block)] = 1;
        for (std::size_t k = 0; k < nb; ++k)
          if (touched[k]) W[k].set_zero();
        for (const auto& e : q.F[static_cast<std::size_t>(j) + 1]) {
          const auto k = static_cast<std::size_t>(e.block);
          const QMat& Xi = Xinv[k];
          QMat& Wk = W[k];
          for (int a = 0; a < Xi.n; ++a) {
            Wk(a, e.c) += e.v * Xi(a, e.r);
            if (e.r != e.c) Wk(a, e.r) += e.v * Xi(a, e.c);
          }
        }
        for (std::size_t k = 0; k < nb; ++k) {
          QMat& Gk = G[k];
          if (!touched[k]) {
            for (const auto& [a, b] : q.needed[k]) Gk(a, b) = 0;
            continue;
          }
          const QMat& Wk = W[k];
          const QMat& Yk = Y[k];
          for (const auto& [a, b] : q.needed[k]) {
            real t = 0;
            for (int u = 0; u < Wk.n; ++u) t += Wk(a, u) * Yk(u, b);
            Gk(a, b) = t;
          }
        }
        for (int i = 0; i < m; ++i) M(i, j) = q.inner(static_cast<std::size_t>(i) + 1, G);
      }
      M = sym(M);
      QMat LM;
      real maxdiag = 0;
      for (int i = 0; i < m; ++i) maxdiag = std::max(maxdiag, M(i, i));
      real shift = 0;
      for (int attempt = 0; m > 0 && !cholesky(M, LM); ++attempt) {
        if (attempt >= 8) {
          out.why = "Schur matrix not positive definite after 8 shifts";
          goto done;
        }
        const real next = shift == 0 ? std::max(maxdiag, real(1)) * real(1e-28) : shift * 100;
        for (int i = 0; i < m; ++i) M(i, i) += next - shift;
        shift = next;
      }

      // One Newton direction for X^{-1} R, R = sigma mu I - X Y - dXa dYa (HKM linearisation).
      Blocks XiRpY(nb);  // X^{-1} Rp Y
      for (std::size_t k = 0; k < nb; ++k) XiRpY[k] = mul(mul(Xinv[k], Rp[k]), Y[k]);
      auto direction = [&](const Blocks& XiR, std::vector<real>& dx, Blocks& dX, Blocks& dY) {
        std::vector<real> r(static_cast<std::size_t>(m));
        Blocks T(nb);
        for (std::size_t k = 0; k < nb; ++k) {
          T[k] = XiR[k];
          axpy(-1, XiRpY[k], T[k]);
        }
        for (int i = 0; i < m; ++i)
          r[static_cast<std::size_t>(i)] = q.inner(static_cast<std::size_t>(i) + 1, T) - rd[static_cast<std::size_t>(i)];
        if (m > 0) cholesky_solve(LM, r);
        dx = r;
        dX = Rp;
        for (int i = 0; i < m; ++i) q.scatter(static_cast<std::size_t>(i) + 1, dx[static_cast<std::size_t>(i)], dX);
        dY.assign(nb, QMat());
        for (std::size_t k = 0; k < nb; ++k) {
          QMat W = XiR[k];
          axpy(-1, mul(mul(Xinv[k], dX[k]), Y[k]), W);
          dY[k] = sym(W);
        }
      };
      auto max_steps = [&](const Blocks& dX, const Blocks& dY, double& ap, double& ad) {
        ap = std::numeric_limits<double>::infinity();
        ad = ap;
        for (std::size_t k = 0; k < nb; ++k) {
          ap = std::min(ap, step_to_boundary(LiX[k], dX[k]));
          ad = std::min(ad, step_to_boundary(LiY[k], dY[k]));
        }
      };

      // predictor (sigma = 0)
      Blocks XiR(nb);
      for (std::size_t k = 0; k < nb; ++k) {
        XiR[k] = Y[k];
        for (auto& v : XiR[k].a) v = -v;
      }
      std::vector<real> dxa;
      Blocks dXa, dYa;
      direction(XiR, dxa, dXa, dYa);
      double ap = 0, ad = 0;
      max_steps(dXa, dYa, ap, ad);
      ap = std::min(1.0, ap);
      ad = std::min(1.0, ad);
      real mu_aff = 0;
      for (std::size_t k = 0; k < nb; ++k) {
        QMat Xa = X[k], Ya = Y[k];
        axpy(real(ap), dXa[k], Xa);
        axpy(real(ad), dYa[k], Ya);
        mu_aff += dot(Xa, Ya);
      }
      mu_aff /= n;
      double sigma = mu > 0 ? static_cast<double>(mu_aff / mu) : 0.0;
      sigma = std::clamp(sigma * sigma * sigma, 0.0, 1.0);
      // Near the tolerances, reduce mu by about 3x per step instead of Mehrotra's 10-100x: the
      // window of mu in which the rounded pair meets the gap tolerance and still rounds to
      // positive definite X and Y can be narrower than one full step (hinf2: mu 5.8e-9 passes,
      // the next iterate at 3.2e-10 does not).
      if (score <= kEndgameScore) sigma = std::max(sigma, kEndgameSigma);

      // corrector: X^{-1} R = sigma mu X^{-1} - Y - X^{-1} dXa dYa
      for (std::size_t k = 0; k < nb; ++k) {
        QMat W = Xinv[k];
        for (auto& v : W.a) v *= real(sigma) * mu;
        axpy(-1, Y[k], W);
        axpy(-1, mul(Xinv[k], mul(dXa[k], dYa[k])), W);
        XiR[k] = std::move(W);
      }
      std::vector<real> dx;
      Blocks dX, dY;
      direction(XiR, dx, dX, dY);
      max_steps(dX, dY, ap, ad);
      ap = std::min(1.0, gamma * ap);
      ad = std::min(1.0, gamma * ad);

      // take the step; the quad Cholesky of the new iterates is the test of definiteness
      for (int halve = 0;; ++halve) {
        Blocks Xn = X, Yn = Y;
        bool ok = true;
        for (std::size_t k = 0; k < nb && ok; ++k) {
          axpy(real(ap), dX[k], Xn[k]);
          axpy(real(ad), dY[k], Yn[k]);
          QMat L;
          ok = cholesky(Xn[k], L) && cholesky(Yn[k], L);
        }
        if (ok) {
          X = std::move(Xn);
          Y = std::move(Yn);
          for (int i = 0; i < m; ++i) x[static_cast<std::size_t>(i)] += real(ap) * dx[static_cast<std::size_t>(i)];
          break;
        }
        if (halve >= 30) {
          out.why = "no step keeps the iterates positive definite";
          goto done;
        }
        ap *= 0.5;
        ad *= 0.5;
      }
      step_p = ap;
      step_d = ad;
      sigma_used = sigma;
    }
  }
done:
  if (have_candidate && out.why.rfind("tolerances", 0) != 0)
    out.why = "tolerances met by the rounded pair of quad iteration " + std::to_string(first_iteration + candidate_it) +
              ", then: " + out.why;
  *grown_X = lambda_max(X);
  *grown_Y = lambda_max(Y);
  out.accepted = have_candidate;
  if (have_candidate) {
    out.result.info.solve_time_s = timer.seconds();
  }
  return out;
}

}  // namespace
}  // namespace coevo::sdp::detail
