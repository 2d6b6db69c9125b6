// Facial reduction before the runs (include/coevo/sdp/detail/facial_reduction_sparse.hpp, docs/sdp.md
// "Facial reduction at scale (session 13)"): a face the data expose exactly costs one eigen-
// decomposition to verify and a sparse reduction, where the double run on the full problem spends
// its iterations stalling ((P)'s optimum is not attained) before facial reduction after it.
#include <optional>
#include <string>

#include "coevo/core/timer.hpp"
#include "coevo/sdp/detail/facial_reduction_sparse.hpp"
#include "coevo/sdp/detail/trivial_problems.hpp"
#include "coevo/sdp/solver.hpp"

namespace coevo::sdp::detail::fr {

namespace {

thread_local bool t_full_solve = false;  // the fallback's own Solver::solve() must not come back here

std::string runs_of(const FacialReductionOutcome& fr) {
  std::string s;
  for (std::size_t i = 0; i < fr.runs.size(); ++i)
    s += std::string(i ? ";" : "") + " (" + std::to_string(i + 1) + ") " + fr.runs[i].what + ": " + fr.runs[i].outcome +
         ", " + std::to_string(fr.runs[i].iterations) + " iterations";
  return s;
}

}  // namespace

std::optional<Result> solve_before_the_run(const Problem& p, const Settings& settings) {
  if (auto exact = solve_without_variables(p, settings)) return exact;
  if (settings.facial_reduction != FacialReduction::Auto || t_full_solve) return std::nullopt;
  Timer timer;
  Result failed;
  failed.status = Status::NumericalError;
  FacialReductionOutcome fr = solve_on_face(p, failed, settings, 0.0, 0, /*data_only=*/true);
  if (!fr.attempted && fr.result.status != Status::Interrupted) return std::nullopt;  // nothing ran
  const std::string note = " (facial reduction before the runs on the full problem: the data expose the face) [runs:" +
                           runs_of(fr) + "]";
  if (fr.result.status == Status::Solved || fr.result.status == Status::Interrupted) {
    fr.result.message += note;
    fr.result.info.iterations = fr.iterations;
    fr.result.info.solve_time_s = timer.seconds();
    return std::move(fr.result);
  }
  // refused: the full solve (its runs and facial reduction after them), these iterations added
  Settings st = settings;
  st.time_limit_s = settings.time_limit_s - timer.seconds();
  if (!(st.time_limit_s > 0.0)) {
    fr.result.message += note;
    fr.result.info.iterations = fr.iterations;
    return std::move(fr.result);
  }
  t_full_solve = true;
  Result r;
  try {
    r = solve(p, st);
  } catch (...) {
    t_full_solve = false;
    throw;
  }
  t_full_solve = false;
  r.info.iterations += fr.iterations;
  r.info.solve_time_s = timer.seconds();
  r.message += " (before it: facial reduction on the face the data expose, " + fr.why + ":" + runs_of(fr) + ")";
  return r;
}

}  // namespace coevo::sdp::detail::fr
