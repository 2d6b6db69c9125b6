// The one (omega, rho) search of the library, shared by every design method: the full SDP
// (eq:LMI_test), the reduced (th:decomposition), the exact (KYP), the stability test and the
// design-method registry (certificate/methods.hpp). Header-only templates on the oracle type.
//
// An oracle answers "does the method certify (omega, rho)?": any callable bool(double omega,
// double rho). Certification is monotone (docs/certificates.md): decreasing in omega, increasing
// in rho. Every function counts its oracle calls (`solves`); an oracle that memoizes or stops
// early (Settings::callback) keeps its own count. The registry's rho scan and frontier have
// stoppable forms (scan_rho: the step answers Verdict::Stop; frontier_until), used by
// certificate::design / frontier when DesignSettings::callback returns false.
//
//   auto lmi = [&](double w, double r) { return certify_light_touch(p, w, r).verified; };
//   auto w = coevo::certificate::search::largest_omega(lmi, 0.8, 1e-6);        // w.value
//   auto a = coevo::certificate::search::algorithm2(lmi, 0.01, 0.01);          // as printed
//
// Solve bounds (tests/unit/certificate/search_test.cpp checks them):
//  - largest_omega: <= 2 + ceil(log2((hi - lo) / tol)) calls (in omega; in omega^2 the interval
//    in omega^2 is halved, the same count to within the square root's distortion near 0);
//  - smallest_rho: <= 1 + ceil(log2((1 - rho_lo) / tol));
//  - algorithm2_grid: <= 1 + ceil(log2 |rhos|) + ceil(log2 |omegas|);
//  - algorithm2 (as printed): (k |omegas|) + j + 1 for the answer (rho_k, omega_j).
#pragma once
#include <algorithm>
#include <cmath>
#include <concepts>
#include <cstddef>
#include <optional>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "coevo/core/errors.hpp"

namespace coevo::certificate::search {

/// bool(double omega, double rho): does the method certify (omega, rho)?
template <class F>
concept Oracle = std::invocable<F&, double, double> &&
                 std::convertible_to<std::invoke_result_t<F&, double, double>, bool>;

/// std::optional<double>(double rho): a method's continuous boundary omega*(rho) in [0, 1] (e.g.
/// the exact KYP level, docs/exact-design.md), a guide only; empty when it cannot answer.
template <class G>
concept Level = std::invocable<G&, double> &&
                std::convertible_to<std::invoke_result_t<G&, double>, std::optional<double>>;

/// A Level that never answers (no guide).
inline constexpr auto no_level = [](double) { return std::optional<double>{}; };

/// Bisection in omega or in s = omega^2 (midpoint sqrt((lo^2 + hi^2) / 2)).
enum class Scale { Omega, OmegaSquared };

/// Known facts about the omega interval: `lo` certified (0: nothing known), `hi` the upper end,
/// `hi_checked`: hi is known not certified (else it is tried first).
struct Bracket {
  double lo = 0.0;
  double hi = 1.0;
  bool hi_checked = false;
};

struct Outcome {
  double value = 0.0;  ///< the last certified point found (omega or rho)
  bool found = false;
  int solves = 0;  ///< oracle calls
};

/// Largest omega in [b.lo, b.hi] certified at rho, to |omega_hi - omega_lo| <= tol. b.hi is tried
/// first (unless hi_checked); with nothing known certified, omega = tol decides "none" at once.
template <Oracle F>
Outcome largest_omega(F&& certified, double rho, double tol, Scale scale = Scale::Omega, Bracket b = {});

/// Smallest rho in (rho_lo, 1] certified at omega, to tol; rho = 1 is tried first.
template <Oracle F>
Outcome smallest_rho(F&& certified, double omega, double rho_lo, double tol);

/// Largest certified omega at rho, guided by a predicted boundary `level` (omega* of a guide):
/// omega = level (1 - delta) is tried for delta = tol, 10 tol, ..., 1e-2 (omega = 1 first when
/// level >= 1); a failure followed by a success is closed by bisection, all failures fall back to
/// bisection below the last failure. Since nothing above omega* is certified, a success at
/// omega*(1 - tol) is within tol of the best.
template <Oracle F>
Outcome largest_omega_below(F&& certified, double rho, double level, double tol, Bracket b = {});

/// Smallest certified rho at omega guided by a predicted rho_min: rho = max(guess, rho_floor) +
/// delta for delta = tol / 2, 5 tol, ..., 1e-2 (capped at 1). Each failure raises *rho_lo (the
/// lower end a fallback bisection may start from).
template <Oracle F>
Outcome smallest_rho_above(F&& certified, double omega, double guess, double rho_floor, double tol,
                           double* rho_lo);

/// Smallest rho > rho_floor with level(rho) <= 0 for a continuous level, increasing in rho (the
/// exact method's log(h(rho) / L)): bracket expansion and Brent in t = log(rho - rho_floor),
/// where the level is close to linear. `found`: some rho satisfied it; `at_floor`: it holds down to
/// rho_floor (to ~1e-15 relative). The answer is the smallest rho at which an evaluation found the
/// level <= 0.
struct ContinuousOutcome {
  double rho = 0.0;
  bool found = false;
  bool at_floor = false;
};
template <class L>
ContinuousOutcome smallest_rho_continuous(L&& level, double rho_floor, double root_tol, int max_iter);

/// The grids Algorithm alg:bisection visits, with its own floating-point arithmetic:
/// rho_0 = epsilon, rho_{k+1} = min(rho_k + varsigma, 1) up to 1; omega_0 = 1,
/// omega_{j+1} = max(omega_j - varsigma, epsilon) down to the first value <= epsilon.
/// Throws coevo::invalid_input unless epsilon, varsigma lie in (0, 1).
inline std::vector<double> algorithm2_rho_grid(double epsilon, double varsigma);
inline std::vector<double> algorithm2_omega_grid(double epsilon, double varsigma);

/// Algorithm alg:bisection exactly as printed: rho = epsilon, omega = 1; on failure
/// omega <- max(omega - varsigma, epsilon), or when omega <= epsilon: omega <- 1,
/// rho <- min(rho + varsigma, 1); stop at the first certified point. Added stops (the paper's loop
/// would not end): not certified at rho = 1 and omega <= epsilon, or max_solves calls.
struct Algorithm2Outcome {
  bool certified = false;
  double omega = 0.0;
  double rho = 1.0;
  int solves = 0;
  bool hit_max_solves = false;
};
template <Oracle F>
Algorithm2Outcome algorithm2(F&& certified, double epsilon, double varsigma, int max_solves = 1000000);

/// Algorithm 2's grid answer (rho_k, omega_j) by binary search over its own grids (monotone):
/// k the first rho index certified at omega_min = omegas.back(), j the first omega index
/// certified at rho_k. Equal to algorithm2()'s answer in O(log) calls.
struct GridAnswer {
  bool certified = false;
  double rho = 1.0;
  double omega = 0.0;
  std::size_t rho_index = 0;
  std::size_t omega_index = 0;
  int solves = 0;
};
template <Oracle F>
GridAnswer algorithm2_grid(F&& certified, const std::vector<double>& rhos, const std::vector<double>& omegas);

/// The same answer predicted by a Level (certified iff omega < omega*, or omega* >= 1) and
/// confirmed by four oracle calls: certified at (omega_min, rho_k) and (omega_j, rho_k), not at
/// (omega_min, rho_{k-1}) and (omega_{j-1}, rho_k). Empty when the level fails or a call disagrees.
template <Oracle F, Level G>
std::optional<GridAnswer> algorithm2_grid_from_level(F&& certified, G&& level, const std::vector<double>& rhos,
                                                     const std::vector<double>& omegas);

/// The first rho of an increasing grid certified at omega, by binary search with nothing known
/// at either end (<= ceil(log2(|rhos| + 1)) calls); empty when none is.
template <Oracle F>
std::optional<std::size_t> first_certified_rho(F&& certified, double omega, const std::vector<double>& rhos);

/// The improved search: Algorithm 2's grid answer (from the level when it can, else by
/// algorithm2_grid), then omega refined between the grid answer and the next grid omega above at
/// that rho (largest_omega_below when the level predicts more, else largest_omega in `scale`).
struct ImprovedOutcome {
  GridAnswer grid;
  double omega = 0.0;  ///< refined (>= grid.omega): the last certified omega of the refinement
  int solves = 0;
};
template <Oracle F, Level G = decltype(no_level)>
ImprovedOutcome improved_search(F&& certified, const std::vector<double>& rhos, const std::vector<double>& omegas,
                                double tol, Scale scale = Scale::Omega, G&& level = G{});

/// The design-method registry's rho scan (certificate/methods.hpp): rho = r0, r0 + step, ... while
/// rho < 1 + 1e-12 (each clamped to 1), the first rho where `accept(rho)` holds.
template <class P>
  requires std::predicate<P&, double>
std::optional<double> first_rho_on_scan(double r0, double step, P&& accept);

/// An answer of a scan step that may stop the search (a design's callback returned false).
enum class Verdict { Reject, Accept, Stop };

/// The stoppable scan's outcome: the accepted rho (empty when none), whether a step said Stop
/// (then no later rho was tried), and the steps taken (the stopping one included).
struct ScanOutcome {
  std::optional<double> rho;
  bool stopped = false;
  int tests = 0;
};

/// first_rho_on_scan with a step that answers Verdict: Accept ends the scan at that rho, Stop
/// ends it with nothing accepted.
template <class P>
  requires std::invocable<P&, double> && std::same_as<std::invoke_result_t<P&, double>, Verdict>
ScanOutcome scan_rho(double r0, double step, P&& verdict);

/// The scan's start above a spectral radius sr: r0 + step ceil((sr - r0) / step + 1e-12) when
/// sr >= r0 (no rho <= sr is certified), else r0.
inline double scan_start(double r0, double step, double sr) {
  return sr >= r0 ? r0 + step * std::ceil((sr - r0) / step + 1e-12) : r0;
}

/// The frontier: `at(rho)` (a method's largest certified omega at rho, with whatever it
/// reports) for each rho, in order.
template <class F>
  requires std::invocable<F&, double>
auto frontier(const std::vector<double>& rhos, F&& at) -> std::vector<std::invoke_result_t<F&, double>>;

/// The frontier that may stop: `at(rho)` for each rho in order until `keep_going(point)` is false
/// for the point just computed (that point is kept); fewer points than rhos means it stopped.
template <class F, class K>
  requires std::invocable<F&, double> && std::predicate<K&, const std::invoke_result_t<F&, double>&>
auto frontier_until(const std::vector<double>& rhos, F&& at, K&& keep_going)
    -> std::vector<std::invoke_result_t<F&, double>>;

}  // namespace coevo::certificate::search

#include "coevo/certificate/detail/search.hpp"
