// Settings of the interior-point SDP solver (docs/sdp.md has the table).
#pragma once
#include <functional>
#include <iosfwd>
#include <limits>
#include <optional>
#include <string>

namespace coevo::sdp {

/// What the solver reports to Settings::callback and prints per iteration when verbose.
/// "Primal" and "dual" refer to the SDPA pair of problem.hpp: (P) in x, (D) in Y.
struct IterationInfo {
  int iteration = 0;
  double primal_objective = 0.0;      ///< c^T x
  double dual_objective = 0.0;        ///< <F_0, Y>
  double rel_gap = 0.0;               ///< |c^T x - <F_0,Y>| / (1 + |c^T x| + |<F_0,Y>|)
  /// An iterate's ||sum x_i F_i - F_0 - X||_F / (1 + ||F_0||_F). Where the numbers are those of an
  /// independent check (detail::info_from_check: the self-dual embedding's pairs, a best pair
  /// classed by its check) the larger of that slack residual and the primal cone violation
  /// max(0, -lambda_min(X)) / (1 + ||F_0||_F), X recomputed from x (the embedding's X is the
  /// recomputed one: there it is the cone violation).
  double primal_infeasibility = 0.0;
  double dual_infeasibility = 0.0;    ///< ||(<F_i,Y> - c_i)_i||_2 / (1 + ||c||_2)
  double mu = 0.0;                    ///< <X, Y> / n
  double step_primal = 0.0;           ///< step length taken on (x, X) to reach this iterate
  double step_dual = 0.0;             ///< step length taken on Y to reach this iterate
  double sigma = 0.0;                 ///< centring parameter used for that step
  double time_s = 0.0;                ///< seconds since solve() started
};

/// Which kernel forms the Schur matrix of dense blocks. Auto picks per constraint by a flop
/// estimate; the others force one kernel everywhere (for testing and profiling). LowRank uses
/// F_j = sum_t lam_t u_t u_t' (eigenvectors of F_j on its support) wherever those factors exist
/// and Sparse elsewhere; Factored uses Problem::factors wherever Auto would, and Sparse elsewhere
/// (Auto also picks LowRank or Factored where they are cheapest).
enum class SchurKernel { Auto, Dense, Mixed, Sparse, LowRank, Factored };

/// Facial reduction (Settings::facial_reduction): Auto runs it when the runs end without an
/// optimal pair and a verified exposing vector exists; Off never.
enum class FacialReduction { Auto, Off };

struct Settings {
  /// Stop (Status::Solved) when the relative primal and dual infeasibilities are <= eps_feas ...
  double eps_feas = 1e-8;
  /// ... and the relative gap is <= eps_gap.
  double eps_gap = 1e-8;
  /// A Farkas certificate is accepted when its normalised residual is <= eps_infeas.
  double eps_infeas = 1e-8;
  /// When the method cannot make progress, tolerances times this give Status::AlmostSolved.
  double reduced_factor = 100.0;
  /// Fraction of the step to the boundary of the cone that is taken, in (0, 1).
  double step_to_boundary = 0.95;
  /// Project Y onto {<F_i, Y> = c_i} (least squares, kept only if Y stays positive definite)
  /// once the dual infeasibility is below 1e-4 (docs/sdp.md: why the dual residual stalls).
  bool dual_projection = true;
  SchurKernel schur_kernel = SchurKernel::Auto;
  /// When the method stalls (Stalled, NumericalError) on a problem with m <= 500, solve again
  /// after a diagonal scaling of the data (docs/sdp.md) and keep that answer only if it checks out
  /// on the original data. Off by default: the certificate searches solve many near-boundary LMIs
  /// that stall by nature, and a second solve of each tripled their time.
  bool rescale_on_failure = false;
  /// When the method fails (Stalled, NumericalError) after its iterates outgrew the initial point
  /// tenfold (lambda_max of X or Y), solve again from an initial point of that observed size and
  /// keep that answer if it is optimal, almost optimal or a certificate (docs/sdp.md, hinf2).
  bool restart_on_growth = true;
  /// When the method ends AlmostSolved, Stalled or NumericalError on a tiny problem (one
  /// quad-precision iteration <= 5e5 flops, e.g. m and the block sizes <= ~30), solve it again in
  /// binary128 arithmetic and keep that answer only if its pair, rounded to double, passes
  /// check_solution at these tolerances (docs/sdp.md, "Quad precision re-solve"). When none passes,
  /// its best checked pair over its attempts (it restarts from the size reached) is returned if
  /// check_solution finds it better than the other runs' (the rule of hsd_on_failure below).
  bool quad_precision_on_failure = true;
  /// When the method still ends AlmostSolved, Stalled or NumericalError on such a tiny problem
  /// after its iterates outgrew their start tenfold (typically an optimum approached only as x
  /// grows without bound, as in SDPLIB's ill-posed hinf problems), solve the homogeneous self-dual
  /// embedding in binary128 (detail/hsd.hpp) and keep its pair (x, Y) / tau only if, rounded to
  /// double, it passes check_solution at these tolerances (docs/sdp.md, "Ill-posed hinf"). When no
  /// rounded pair passes, its best one is returned if check_solution finds it better than the
  /// other runs' (AlmostSolved when every checked error is within reduced_factor x its tolerance).
  bool hsd_on_failure = true;
  /// Above that tiny size, on problems with one binary128 iteration <= 1e7 flops
  /// (detail::kQuadAffordableFlops: SDPLIB's hinf10..15 sizes, m <= ~91, blocks <= ~20), the
  /// embedding still runs under these conditions, with a cost cap of hsd_cost times the counted
  /// work of the double runs before it (the flop model of extended_endgame_cost; deterministic):
  /// measured it needs 10-20x on ill-posed hinf LMIs with state dimension 6..9 (docs/sdp.md,
  /// "hinf at SDPLIB's larger sizes"). The binary128 re-solve is not run there.
  double hsd_cost = 50.0;
  /// When the method ends AlmostSolved although its Schur matrix was already in long double
  /// (control-type LMIs larger than control3) on a problem too large for the quad-precision re-solve
  /// (one binary128 iteration > 5e5 flops), continue from that pair with the whole method in
  /// binary128 for at most 6 iterations, and keep that answer only if its pair, rounded to double,
  /// passes check_solution at these tolerances (docs/sdp.md, issue 17 item 4).
  bool extended_endgame = true;
  /// Cost cap of that endgame (issue 17): extended_endgame_cost times the counted work of the
  /// double runs before it (flops of one model, a binary128 flop = 180, a long double one 24: not
  /// load-dependent). Past the cap it goes on only while the checked merit of its rounded iterate
  /// progresses (10% below its value at the last progress within the last 3 iterations; session 13),
  /// and never beyond extended_endgame_max_iter iterations; when it ends without a passing pair, its
  /// last pair is returned if the independent check finds it better, else the double answer.
  double extended_endgame_cost = 4.0;
  int extended_endgame_max_iter = 6;
  /// When the double run ends AlmostSolved or NumericalError with X = sum x_i F_i - F_0
  /// and Y positive definite, continue from its pair with the orthogonal NT polish
  /// (detail/polish.hpp: NT directions in double from a QR factorisation of the square root B' of
  /// the Schur matrix M = B B', never M itself; docs/sdp.md, "control: the orthogonal NT polish"),
  /// before facial reduction and the binary128 endgame; its first iterate that passes
  /// check_solution at these tolerances is returned as optimal. When none passes, its best checked
  /// iterate is returned if check_solution finds it better than the double run's.
  bool orthogonal_polish = true;
  /// At most this many polish iterations (it also stops when its checked merit does not fall by
  /// 10 % within 3 iterations).
  int orthogonal_polish_max_iter = 10;
  /// Not started when B' has more than this many entries (m x D, D = sum n (n + 1) / 2 over the
  /// blocks; 8 bytes each: 2e7 = 160 MB; SDPLIB's control11 has 1.2e7).
  double orthogonal_polish_max_entries = 2e7;
  /// Not started when one polish iteration (mostly the QR of B', 2 m^2 D flops) costs more than
  /// this many iterations of the double run (Ipm::iteration_work; control6: 2.6, control11: 3.9,
  /// SDPLIB-size arch: 15-20). Its iterations together are also capped at twice the double run's
  /// counted work.
  double orthogonal_polish_cost = 30.0;
  /// When the runs end AlmostSolved, Stalled or NumericalError (before the binary128 endgame),
  /// look for an exposing vector in the near-null space of the returned Y, verify it, and solve the
  /// problem reduced to the face it exposes; an optimal reduced pair that checks out on the
  /// original data is returned as optimal with Result::facial_reduction filled
  /// (facial_reduction.hpp, docs/sdp.md "Facial reduction"). At most facial_reduction_max rounds.
  FacialReduction facial_reduction = FacialReduction::Auto;
  int facial_reduction_max = 3;
  int max_iter = 100;
  double time_limit_s = std::numeric_limits<double>::infinity();
  bool verbose = false;
  /// Where the iteration log goes when verbose; null means standard output (coevo::log_stream,
  /// core/log.hpp). Never stderr.
  std::ostream* log = nullptr;
  /// Called after every iteration's residuals are computed (also when not verbose), in every run
  /// of solve() (double run, restarts, quad re-solve, rescaled run). Returning false stops the
  /// solve with Status::Interrupted and the current iterate (core/log.hpp conventions).
  std::function<bool(const IterationInfo&)> callback;

  /// Empty when valid; otherwise names the first bad field and its value.
  [[nodiscard]] std::optional<std::string> validate() const {
    if (!(eps_feas > 0)) return "eps_feas must be > 0, got " + std::to_string(eps_feas);
    if (!(eps_gap > 0)) return "eps_gap must be > 0, got " + std::to_string(eps_gap);
    if (!(eps_infeas > 0)) return "eps_infeas must be > 0, got " + std::to_string(eps_infeas);
    if (!(reduced_factor >= 1))
      return "reduced_factor must be >= 1, got " + std::to_string(reduced_factor);
    if (!(step_to_boundary > 0 && step_to_boundary < 1))
      return "step_to_boundary must lie in (0, 1), got " + std::to_string(step_to_boundary);
    if (!(extended_endgame_cost > 0))
      return "extended_endgame_cost must be > 0, got " + std::to_string(extended_endgame_cost);
    if (!(hsd_cost > 0)) return "hsd_cost must be > 0, got " + std::to_string(hsd_cost);
    if (extended_endgame_max_iter < 1)
      return "extended_endgame_max_iter must be >= 1, got " + std::to_string(extended_endgame_max_iter);
    if (orthogonal_polish_max_iter < 1)
      return "orthogonal_polish_max_iter must be >= 1, got " + std::to_string(orthogonal_polish_max_iter);
    if (!(orthogonal_polish_max_entries > 0))
      return "orthogonal_polish_max_entries must be > 0, got " + std::to_string(orthogonal_polish_max_entries);
    if (!(orthogonal_polish_cost > 0))
      return "orthogonal_polish_cost must be > 0, got " + std::to_string(orthogonal_polish_cost);
    if (facial_reduction != FacialReduction::Auto && facial_reduction != FacialReduction::Off)
      return "facial_reduction must be Auto or Off, got " + std::to_string(static_cast<int>(facial_reduction));
    if (facial_reduction_max < 1)
      return "facial_reduction_max must be >= 1, got " + std::to_string(facial_reduction_max);
    if (max_iter < 1) return "max_iter must be >= 1, got " + std::to_string(max_iter);
    if (!(time_limit_s > 0)) return "time_limit_s must be > 0, got " + std::to_string(time_limit_s);
    return std::nullopt;
  }
};

}  // namespace coevo::sdp
