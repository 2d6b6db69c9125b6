// sdp::Solver (include/coevo/sdp/solver.hpp, docs/sdp.md): setup, and solve() with its runs:
// the interior-point method of detail/ipm.hpp from CSDP's start, the restart from a larger start,
// the binary128 re-solve (detail/resolve.hpp: Ipm<binary128> with IpmPolicy::resolve()) and the
// diagonally rescaled run.
#include "coevo/sdp/solver.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "coevo/core/log.hpp"
#include "coevo/core/timer.hpp"
#include "coevo/sdp/certificate.hpp"
#include "coevo/sdp/detail/hsd.hpp"
#include "coevo/sdp/detail/ipm.hpp"
#include "coevo/sdp/detail/polish.hpp"
#include "coevo/sdp/detail/rescale.hpp"
#include "coevo/sdp/detail/resolve.hpp"
#include "coevo/sdp/detail/trivial_problems.hpp"
#include "coevo/sdp/detail/facial_reduction_sparse.hpp"  // (includes facial_reduction.hpp)

namespace coevo::sdp {

struct Solver::Impl : detail::Ipm<double> {};

using detail::Scaling;
using detail::congruence;
using detail::make_scaling;

using detail::fmt;

// ----------------------------------------------------------------------------------------------
// public

Solver::Solver(Settings settings) : m_settings(std::move(settings)) {}
Solver::~Solver() = default;
Solver::Solver(Solver&&) noexcept = default;
Solver& Solver::operator=(Solver&&) noexcept = default;

void Solver::setup(const Problem& problem) {
  problem.validate();
  Timer t;
  m_impl = std::make_unique<Impl>();
  m_impl->build(problem);
  m_impl->original = problem;
  m_result = Result{};
  m_result.info.setup_time_s = t.seconds();
}

const char* status_code(Status s) noexcept {
  switch (s) {
    case Status::Solved: return "optimal";
    case Status::AlmostSolved: return "reduced_accuracy";
    case Status::PrimalInfeasible: return "primal_infeasible";
    case Status::DualInfeasible: return "dual_infeasible";
    case Status::MaxIterations: return "max_iterations";
    case Status::TimeLimit: return "time_limit";
    case Status::Interrupted: return "interrupted";
    default: return "numerical_error";
  }
}

namespace {

// Largest eigenvalue over the blocks of M (0 if M does not have the structure of `blocks`).
double max_eigenvalue(const std::vector<BlockSpec>& blocks, const BlockMatrix& M) {
  if (M.blocks.size() != blocks.size()) return 0.0;
  double v = 0.0;
  for (std::size_t k = 0; k < blocks.size(); ++k) {
    if (M.blocks[k].size() == 0 || !M.blocks[k].allFinite()) return 0.0;
    if (blocks[k].kind == BlockKind::Diagonal) {
      v = std::max(v, M.blocks[k].maxCoeff());
    } else {
      Eigen::SelfAdjointEigenSolver<Mat> es(M.blocks[k], Eigen::EigenvaluesOnly);
      if (es.info() == Eigen::Success) v = std::max(v, es.eigenvalues().maxCoeff());
    }
  }
  return v;
}

// An answer a caller can use as it stands: optimal, optimal at reduced accuracy, or a certificate.
bool is_answer(Status s) {
  return s == Status::Solved || s == Status::AlmostSolved || s == Status::PrimalInfeasible ||
         s == Status::DualInfeasible;
}

}  // namespace

const Result& Solver::solve() {
  if (auto bad = m_settings.validate()) throw invalid_input("sdp::Solver settings: " + *bad);
  if (!m_impl) throw invalid_input("sdp::Solver::solve: setup() was not called");
  if (auto exact = detail::fr::solve_before_the_run(m_impl->original, m_settings)) {  // m = 0; a data face (sdp.md)
    exact->info.setup_time_s = m_result.info.setup_time_s;
    return m_result = std::move(*exact);
  }
  const Settings& st = m_settings;
  Timer timer;
  m_impl->start_X = 1.0;
  m_impl->start_Y = 1.0;
  m_impl->first_iteration = 0;
  m_impl->work = 0.0;  // (counted over the double runs: the endgame's cost cap)
  // (a run at reduced accuracy that stops progressing hands over to the orthogonal NT polish after
  // 3 iterations, not 10, when the polish can start: docs/sdp.md "control: the orthogonal NT polish")
  m_impl->policy.stall_window_almost =
      st.orthogonal_polish && detail::orthogonal_polish_refusal(m_impl->original, st, m_impl->iteration_work()).empty() ? 3 : 0;
  // (the polish's work cap: kPolishWorkShare x the double run's counted work; the hand-over waits until it affords one iteration)
  constexpr double kPolishWorkShare = 2.0;
  m_impl->policy.handover_min_work = detail::orthogonal_polish_iteration_flops(m_impl->original) / kPolishWorkShare;
  m_impl->run(st, m_result);
  m_impl->policy.stall_window_almost = 0;  // (the polish follows the first run only: the restarts keep 10)
  // (the returned run used the long double M, or handed over to the polish where it would have)
  auto reached_extended = [&] { return m_impl->extended_since >= 0 || m_impl->handed_over >= 0; };
  bool returned_extended = reached_extended();
  // Every run is counted (Info::iterations) and named in the message, whichever one is returned.
  struct Run {
    std::string what;
    std::string outcome;
    int iterations;
  };
  auto outcome = [](const Result& r) { return std::string(coevo::to_string(r.status)); };
  std::vector<Run> runs{{"double run from CSDP's start", outcome(m_result), m_result.info.iterations}};
  std::size_t returned = 0;  // index into runs of the run whose pair is returned
  auto total_iterations = [&] {
    int n = 0;
    for (const Run& r : runs) n += r.iterations;
    return n;
  };
  // The message ends with the list of runs when there was more than one.
  auto runs_note = [&] {
    if (runs.size() < 2) return std::string();
    std::string s = " [runs:";
    for (std::size_t i = 0; i < runs.size(); ++i)
      s += std::string(i ? ";" : "") + " (" + std::to_string(i + 1) + ") " + runs[i].what + ": " +
           runs[i].outcome + ", " + std::to_string(runs[i].iterations) + " iterations";
    return s + "; returned: run (" + std::to_string(returned + 1) + ")]";
  };
  // Restart from a larger initial point when the run failed after its iterates outgrew the start
  // tenfold. The infeasible-start method needs X0, Y0 that dominate a solution (Kojima-Megiddo-
  // Mizuno; SDPA's manual asks for lambda* with X*, Y* below lambda* I): CSDP's start is scaled
  // by the data only, and when the solution is much larger (hinf2: X0 = 9 I, lambda_max(X) of the
  // stalled iterate 6e2 and growing) the iterates must grow at small mu, where the Schur matrix is
  // singular, and they stall (SDPA 7.3 stalls the same way on hinf2 with lambda* = 10 instead of
  // its default 100). The restart starts at the observed size, X0 = lambda_max(X) I and
  // Y0 = lambda_max(Y) I of the returned iterate (the old start times its growth, never smaller
  // than the old start). Its answer replaces the first one when it is an answer (optimal, almost
  // optimal or a certificate) or, when both runs failed, when its pair is better by the
  // independent check (detail::checked_tolerance_merit): the best checked iterate over both runs is returned.
  // A restart that fails again after outgrowing its own start tenfold is restarted in turn from
  // the size it reached (at most kMaxRestarts in all: planted pairs 1e8 times the data scale
  // outgrow CSDP's start only ~30x before the first run stalls).
  // A fallback run's pair that passed the check (the binary128 re-solve, the self-dual embedding)
  // becomes the answer: the run is listed, the counts and times set, the message composed.
  auto accept_fallback = [&](const std::string& name, const std::string& why, int iterations, Result& r,
                             const char* checked = "its rounded pair checked") -> const Result& {
    runs.push_back({name, "passed the check", iterations});
    returned = runs.size() - 1;
    r.info.iterations = total_iterations();
    r.info.setup_time_s = m_result.info.setup_time_s;
    r.info.solve_time_s = timer.seconds();
    r.message = "optimal (" + name + ", " + checked + " at the tolerances: " + why + "; double run: " +
                m_result.message + ")" + runs_note();
    m_result = std::move(r);
    return m_result;
  };
  // Facial reduction (issue 17 item 4, facial_reduction.hpp): runs that ended without an optimal
  // pair on a problem whose (D) has no strictly feasible Y; only when a verified exposing vector exists.
  // On tiny problems (those the binary128 re-solve below takes) it runs after that re-solve failed:
  // the re-solve answers merely ill-conditioned problems exactly and at less cost (hinf1: 20
  // re-solve iterations, against 19 + 175 for an auxiliary and a reduced problem whose face the
  // acceptance rule then refuses); on larger ones it runs first, before the restarts from growth and
  // the endgame (docs/sdp.md, "QAP: the face before the restart": a restart runs only when the face
  // was not found or refused, saving qap9's ~25 restart iterations).
  // (tiny_problem: binary128 is available and one of its iterations costs at most
  // kQuadMaxIterationFlops; the re-solve below runs only there, the self-dual embedding also above
  // it under a cost cap)
  const bool tiny_problem = detail::quad_mantissa_bits() > 53 &&
                            detail::quad_iteration_flops(m_impl->original) <= detail::kQuadMaxIterationFlops;
  const bool tiny = st.quad_precision_on_failure && tiny_problem;
  // (true when m_result is the final answer: the face's, or the callback stopped a run)
  auto try_facial_reduction = [&]() -> bool {
    if (st.facial_reduction != FacialReduction::Auto || !(timer.seconds() < st.time_limit_s) ||
        !(m_result.status == Status::AlmostSolved || m_result.status == Status::Stalled ||
          m_result.status == Status::NumericalError))
      return false;
    // (the answer is accepted inside solve_on_face, by its rule on the original data; every
    // auxiliary and reduced run is counted and named)
    FacialReductionOutcome fr = solve_on_face(m_impl->original, m_result, st, timer.seconds(), total_iterations());
    for (const auto& run : fr.runs) runs.push_back({run.what, run.outcome, run.iterations});
    if (fr.result.status == Status::Solved) {
      fr.result.message += " (the runs before: " + m_result.message + ")";
      fr.result.info.setup_time_s = m_result.info.setup_time_s;
      m_result = std::move(fr.result);
      returned = runs.size() - 1;
      m_result.info.iterations = total_iterations();
      m_result.info.solve_time_s = timer.seconds();
      m_result.message += runs_note();
      return true;
    }
    if (fr.attempted || !fr.runs.empty()) m_result.message += " (facial reduction: " + fr.why + ")";
    m_result.info.iterations = total_iterations();
    if (fr.result.status == Status::Interrupted) {  // checkpoint: the callback stopped a facial reduction run
      m_result.status = Status::Interrupted;
      m_result.message += runs_note();
      return true;
    }
    return false;
  };
  // The orthogonal NT polish in double from the double run's pair (detail/polish.hpp, docs/sdp.md
  // "control: the orthogonal NT polish"), before facial reduction and the extended-precision runs;
  // its best checked pair, when none passed, is offered to adopt_best below.
  detail::PolishOutcome polish;
  std::size_t polish_run = 0;
  // (not after Stalled: far from the optimum, where a local Newton polish gains nothing)
  if (st.orthogonal_polish && (m_result.status == Status::AlmostSolved || m_result.status == Status::NumericalError) &&
      timer.seconds() < st.time_limit_s) {
    polish = detail::orthogonal_polish(m_impl->original, m_result.x, m_result.Y, st, m_impl->iteration_work(),
                                       total_iterations(), timer.seconds(), kPolishWorkShare * m_impl->work);
    const std::string name = "orthogonal NT polish from run (1)'s pair";
    if (polish.accepted) return accept_fallback(name, polish.why, polish.iterations, polish.result, "its pair checked");
    if (polish.started) {
      runs.push_back({name, polish.interrupted ? "stopped by the callback" : "no iterate passed the check", polish.iterations});
      polish_run = runs.size() - 1;
      m_result.info.iterations = total_iterations();
      m_result.message += " (orthogonal NT polish did not pass: " + polish.why + ")";
      if (polish.interrupted) {  // checkpoint: the caller stopped it
        m_result.status = Status::Interrupted;
        m_result.message += runs_note();
        return m_result;
      }
    }
  }
  if (!tiny && try_facial_reduction()) return m_result;
  // A run that handed its pair to the polish (ipm_run.hpp) resumes from it when the polish did not
  // pass, on the path the polish replaced: the long double Schur matrix (docs/sdp.md, session 15).
  if (m_impl->handed_over >= 0 && timer.seconds() < st.time_limit_s) {
    if (!polish.started) m_result.message += " (orthogonal NT polish not started: " + polish.why + ")";
    Result r2;
    r2.info.setup_time_s = m_result.info.setup_time_s;
    m_impl->run_from(m_result, st, total_iterations(), timer.seconds(), r2);
    runs.push_back({"double run resumed from run (1)'s pair", outcome(r2), r2.info.iterations});
    const double merit1 = detail::checked_tolerance_merit(m_impl->original, m_result, st);
    const double merit2 = detail::checked_tolerance_merit(m_impl->original, r2, st);
    // (an answer replaces a non-answer, never the reverse; otherwise the check decides)
    const bool answer1 = is_answer(m_result.status), answer2 = is_answer(r2.status);
    const bool better = r2.status == Status::Interrupted || r2.status == Status::Solved || (answer2 && !answer1) ||
                        (merit2 < merit1 && (answer2 || !answer1));
    if (better) {
      r2.message += " (resumed from the pair the first run handed to the polish: " + m_result.message + ")";
      m_result = std::move(r2);
      returned = runs.size() - 1;
      returned_extended = true;
    } else {
      m_result.message += " (the resumed run ended with a worse checked pair: " + fmt("%.2g", merit2) + " against " +
                          fmt("%.2g", merit1) + ": " + r2.message + ")";
    }
    m_result.info.iterations = total_iterations();
    m_result.info.solve_time_s = timer.seconds();
    if (m_result.status == Status::Solved || m_result.status == Status::Interrupted) {
      m_result.message += runs_note();
      return m_result;
    }
  }
  constexpr double kRestartGrowth = 10.0;
  constexpr int kMaxRestarts = 3;
  double merit_best = std::numeric_limits<double>::quiet_NaN();  // checked merit of m_result, once needed
  Status latest = m_result.status;
  bool restarted = false;  // a restart from growth ran (the self-dual embedding below needs growth)
  for (int k = 0; k < kMaxRestarts && st.restart_on_growth &&
                  (latest == Status::Stalled || latest == Status::NumericalError) &&
                  std::max(m_impl->growth_X, m_impl->growth_Y) >= kRestartGrowth && timer.seconds() < st.time_limit_s;
       ++k) {
    // growth_* is relative to the start of the latest run: the new start is that start times it.
    m_impl->start_X = std::max(m_impl->start_X, m_impl->start_X * m_impl->growth_X);
    m_impl->start_Y = std::max(m_impl->start_Y, m_impl->start_Y * m_impl->growth_Y);
    if (!std::isfinite(m_impl->start_X) || !std::isfinite(m_impl->start_Y)) break;
    Settings st2 = st;
    st2.time_limit_s = st.time_limit_s - timer.seconds();
    Result r2;
    r2.info.setup_time_s = m_result.info.setup_time_s;
    m_impl->first_iteration = total_iterations();
    m_impl->run(st2, r2);
    restarted = true;
    latest = r2.status;
    const bool interrupted = r2.status == Status::Interrupted;
    runs.push_back({"restart from a " + fmt("%.3g", m_impl->start_X) + " x / " + fmt("%.3g", m_impl->start_Y) +
                        " x larger initial X / Y",
                    outcome(r2), r2.info.iterations});
    if (std::isnan(merit_best)) merit_best = detail::checked_tolerance_merit(m_impl->original, m_result, st);
    const double merit2 = detail::checked_tolerance_merit(m_impl->original, r2, st);
    if (interrupted) {
      // Checkpoint: the callback stopped the restart; its iterate is the one being worked on.
      r2.message += " (in restart " + std::to_string(k + 1) + "; the earlier run stopped: " + m_result.message + ")";
      m_result = std::move(r2);
      returned = runs.size() - 1;
      m_result.info.solve_time_s = timer.seconds();
      break;
    }
    if (is_answer(r2.status) || merit2 < merit_best) {
      r2.message += " (restarted, restart " + std::to_string(k + 1) + ", after runs that outgrew their start and stopped: " +
                    m_result.message + "; checked worst error " + fmt("%.2g", merit_best) + " x the tolerances there, " +
                    fmt("%.2g", merit2) + " here)";
      m_result = std::move(r2);
      merit_best = merit2;
      returned = runs.size() - 1;
      returned_extended = reached_extended();
    } else {
      m_result.message += " (restart " + std::to_string(k + 1) + " also stopped, with a worse checked pair: " +
                          fmt("%.2g", merit2) + " against " + fmt("%.2g", merit_best) + " here: " + r2.message + ")";
    }
    m_result.info.solve_time_s = timer.seconds();
  }
  m_result.info.iterations = total_iterations();
  // The best checked iterate over all runs (issue 17 item 3): a fallback's best rounded pair that
  // did not pass is returned when check_solution finds it better (checked_tolerance_merit) than the returned
  // run's and it does not lower the class (AlmostSolved only when each checked error is within
  // reduced_factor x its tolerance: the accuracy claimed is the one the check proves).
  // run: the index in runs of the fallback; which: what the pair is; merit: its worst checked
  // error / tolerance.
  auto adopt_best = [&](const std::string& name, std::size_t run, const std::string& which, double merit,
                        Result& best) -> bool {
    const Problem& p0 = m_impl->original;
    if (best.x.size() == 0 ||
        !(detail::checked_tolerance_merit(p0, best, st) < detail::checked_tolerance_merit(p0, m_result, st)) ||
        (best.status != Status::AlmostSolved && m_result.status == Status::AlmostSolved))
      return false;
    runs[run].outcome = which.substr(0, which.find(" (")) + ": " + std::string(coevo::to_string(best.status));
    returned = run;
    const Status keep = best.status == Status::AlmostSolved ? Status::AlmostSolved : m_result.status;
    const auto c = check_solution(p0, best.x, best.Y, &best.X);
    best.message = std::string(keep == Status::AlmostSolved ? "solved to reduced accuracy" : "stopped") + " (" + name +
                   ", " + which + ", checked: cone violations " + fmt("%.1e", c.primal_cone_violation) + " / " +
                   fmt("%.1e", c.dual_cone_violation) + ", dual equations " + fmt("%.1e", c.dual_equation_residual) +
                   ", relative gap " + fmt("%.1e", c.rel_gap) + ": " + fmt("%.2g", merit) +
                   " x the tolerances; the other runs: " + m_result.message + ")";
    best.status = keep;
    best.info.iterations = total_iterations();
    best.info.setup_time_s = m_result.info.setup_time_s;
    best.info.solve_time_s = timer.seconds();
    m_result = std::move(best);
    return true;
  };
  // The polish's best pair is offered after the endgame when the runs' answer is AlmostSolved (the
  // endgame continues the central path from their pair; from the polish's it can stall: docs/sdp.md,
  // session 15), before it otherwise (an AlmostSolved polish pair then starts the endgame).
  auto offer_polish_best = [&] {
    if (polish.best.x.size() > 0)
      adopt_best("orthogonal NT polish", polish_run,
                 "its best checked pair (iteration " + std::to_string(polish.best.info.iterations) + ")",
                 polish.best_merit, polish.best);
    polish.best = Result{};
  };
  if (m_result.status != Status::AlmostSolved) offer_polish_best();
  // Extended-precision endgame (issue 17 item 4): a run that ended AlmostSolved with its Schur
  // matrix already in long double (control-type LMIs above control3: the dual residual stalls at
  // ~1e-8 .. 3e-7, M's rcond below long double's precision) continues from its pair in binary128,
  // Ipm<binary128> with IpmPolicy::endgame() (control-type n = 20: 1-3 iterations of ~1 s). Not on
  // tiny problems (one binary128 iteration <= kQuadMaxIterationFlops): they take the re-solve below.
  if (st.extended_endgame && m_result.status == Status::AlmostSolved && returned_extended &&
      detail::quad_iteration_flops(m_impl->original) > detail::kQuadMaxIterationFlops &&
      total_iterations() < st.max_iter && timer.seconds() < st.time_limit_s) {
    // (the cost cap: extended_endgame_cost times the counted work of the double runs, flops in
    // double-flop equivalents, Ipm::work; deterministic, unlike a time)
    const double double_work = m_impl->work;
    Settings st2 = st;
    st2.max_iter = std::min(st.extended_endgame_max_iter, st.max_iter - total_iterations());
    detail::Ipm<detail::binary128> e;
    e.build(m_impl->original);
    e.original = m_impl->original;
    e.policy = detail::IpmPolicy::endgame();
    e.warm_x = m_result.x;
    e.warm_X = m_result.X;
    e.warm_Y = m_result.Y;
    e.first_iteration = total_iterations();
    e.time_offset = timer.seconds();
    e.policy.work_limit = st.extended_endgame_cost * double_work;
    st2.time_limit_s = st.time_limit_s - timer.seconds();
    const std::string name = std::string(detail::ScalarTraits<detail::binary128>::name) + " endgame";
    if (st.verbose)
      coevo::log_stream(st.log) << "    (double precision ended at reduced accuracy: " << m_result.message
                                << "; continuing from its pair in " << detail::ScalarTraits<detail::binary128>::name
                                << ", at most " << st2.max_iter << " iterations and " << fmt("%.3g", e.policy.work_limit)
                                << " flops; one iteration " << fmt("%.3g", e.iteration_work()) << ")\n";
    Result r3;
    r3.info.setup_time_s = m_result.info.setup_time_s;
    e.run(st2, r3);
    if (r3.status != Status::Solved && r3.status != Status::Interrupted && e.work_capped)
      r3.message = "its cost cap of " + fmt("%g", st.extended_endgame_cost) + " x the double runs' counted work (" +
                   fmt("%.3g", e.policy.work_limit) + " flops, Settings::extended_endgame_cost) was reached";
    runs.push_back({name + " from the returned pair", outcome(r3), r3.info.iterations});
    if (r3.status == Status::Solved) {
      r3.message = "optimal (" + name + ", its rounded pair checked at the tolerances: " + r3.message +
                   "; double run: " + m_result.message + ")";
      m_result = std::move(r3);
      returned = runs.size() - 1;
    } else if (r3.status == Status::Interrupted) {
      r3.message += " (in the " + name + "; the double run ended: " + m_result.message + ")";
      m_result = std::move(r3);
      returned = runs.size() - 1;
    } else {  // (its last pair, classed by its check, by adopt_best's rule: a cost cap can stop it
              // short of the tolerances far ahead of the double run; qap6-size relaxations: 1.7e-8 vs 1e-6)
      m_result.message += " (" + name + " did not pass: " + r3.message + ")";
      const double merit = detail::class_by_check(m_impl->original, r3, st);
      if (std::isfinite(merit)) adopt_best(name, runs.size() - 1, "its last pair", merit, r3);
    }
    m_result.info.iterations = total_iterations();
    m_result.info.solve_time_s = timer.seconds();
    if (m_result.status == Status::Solved || m_result.status == Status::Interrupted) {
      m_result.message += runs_note();
      return m_result;
    }
  }
  offer_polish_best();
  // (the re-solve's best checked attempt, offered by adopt_best after facial reduction, which
  // looks for its exposing vector in the double runs' Y)
  Result resolve_best;
  int resolve_best_attempt = -1;
  double resolve_best_merit = 0.0;
  std::size_t resolve_run = 0;
  // Quad-precision re-solve of tiny problems that double precision could not finish
  // (docs/sdp.md, "Quad precision re-solve"): kept only if its pair, rounded to double, passes
  // check_solution at the requested tolerances.
  {
    const Status s = m_result.status;
    // (not after MaxIterations or TimeLimit: those are the caller's limits)
    const bool unfinished = s == Status::AlmostSolved || s == Status::Stalled || s == Status::NumericalError;
    if (tiny && unfinished && timer.seconds() < st.time_limit_s) {
      // Start at ten times the size the double run reached (SDPA's rule: X0, Y0 >= the solution).
      // (an overflowing size falls back to the unit start, which the quad restarts then grow)
      auto start_of = [](double lam) { return std::isfinite(10.0 * lam) ? 10.0 * std::max(1.0, lam) : 10.0; };
      const double sx = start_of(max_eigenvalue(m_impl->original.blocks, m_result.X));
      const double sy = start_of(max_eigenvalue(m_impl->original.blocks, m_result.Y));
      Settings st2 = st;
      st2.time_limit_s = st.time_limit_s - timer.seconds();
      if (st.verbose)
        coevo::log_stream(st.log) << "    (double precision stopped: " << m_result.message << "; re-solving in "
                << detail::quad_mantissa_bits() << "-bit precision from X0 = " << fmt("%.3g", sx) << " I, Y0 = "
                << fmt("%.3g", sy) << " I)\n";
      detail::QuadOutcome q =
          detail::solve_in_quad_precision(m_impl->original, sx, sy, st2, m_result.info.iterations, timer.seconds());
      const std::string quad_name = std::to_string(detail::quad_mantissa_bits()) + "-bit re-solve";
      // (q.iterations: every quad iteration made, also those after the returned one)
      if (q.accepted) return accept_fallback(quad_name, q.why, q.iterations, q.result);
      runs.push_back({quad_name, q.interrupted ? "stopped by the callback" : "no rounded iterate passed the check",
                      q.iterations});
      if (!q.interrupted && q.best_attempt >= 0) {
        resolve_best = std::move(q.best);
        resolve_best_attempt = q.best_attempt;
        resolve_best_merit = q.best_merit;
        resolve_run = runs.size() - 1;
      }
      m_result.info.iterations = total_iterations();
      m_result.info.solve_time_s = timer.seconds();
      m_result.message += " (" + quad_name + " did not pass: " + q.why + ")";
      if (q.interrupted) m_result.status = Status::Interrupted;  // checkpoint: the caller stopped it
    }
  }
  if (tiny && try_facial_reduction()) return m_result;
  if (resolve_best_attempt >= 0 && m_result.status != Status::Interrupted) {
    const std::string quad_name = std::to_string(detail::quad_mantissa_bits()) + "-bit re-solve";
    adopt_best(quad_name, resolve_run,
               "its best checked pair over its attempts (attempt " + std::to_string(resolve_best_attempt + 1) +
                   (resolve_best_attempt == 0 ? ", from the first start)" : ", a restart from the grown size)"),
               resolve_best_merit, resolve_best);
  }
  // Homogeneous self-dual embedding in binary128 (issue 17 item 3, detail/hsd.hpp): on tiny problems,
  // and under a cost cap on those up to kQuadAffordableFlops per binary128 iteration (SDPLIB's
  // hinf10..15 sizes, docs/sdp.md "hinf at SDPLIB's larger sizes"), whose runs outgrew their start
  // tenfold (a restart ran, or the returned run grew) and still failed. Its iterates stay bounded when the optimum is approached only as x grows (tau -> 0
  // instead): generated ill-posed H-infinity LMIs end there with pairs that pass at 1e-8 where the
  // restarts and the re-solve stop at reduced accuracy or a numerical error (docs/sdp.md,
  // "Ill-posed hinf"). Kept only if its rounded pair passes check_solution.
  {
    const Status s = m_result.status;
    const bool unfinished = s == Status::AlmostSolved || s == Status::Stalled || s == Status::NumericalError;
    const bool grew = restarted || std::max(m_impl->growth_X, m_impl->growth_Y) >= kRestartGrowth;
    // (tiny problems without a cap, as the re-solve; up to kQuadAffordableFlops per binary128
    // iteration under the cap Settings::hsd_cost x the double runs' counted work, Ipm::work)
    const bool affordable = detail::quad_mantissa_bits() > 53 &&
                            detail::quad_iteration_flops(m_impl->original) <= detail::kQuadAffordableFlops;
    const double cap = tiny_problem ? std::numeric_limits<double>::infinity() : st.hsd_cost * m_impl->work;
    // (not started under a cap that affords fewer than the iterations it typically needs, e.g. where
    // an LP block the embedding holds dense makes each iteration expensive)
    const bool within_cap =
        tiny_problem || (affordable && cap >= detail::kHsdTypicalIterations *
                                                   detail::hsd_iteration_work<detail::binary128>(m_impl->original));
    if (st.hsd_on_failure && grew && unfinished && within_cap && timer.seconds() < st.time_limit_s) {
      Settings st2 = st;
      const std::string name = std::string(detail::ScalarTraits<detail::binary128>::name) + " self-dual embedding";
      if (st.verbose)
        coevo::log_stream(st.log) << "    (still " << coevo::to_string(s) << ": solving the homogeneous self-dual embedding in "
                                  << detail::ScalarTraits<detail::binary128>::name
                                  << (tiny_problem ? std::string() : ", cost cap " + fmt("%.3g", cap) + " flops") << ")\n";
      detail::HsdOutcome h =
          detail::hsd_in<detail::binary128>(m_impl->original, st2, total_iterations(), timer.seconds(), cap);
      if (h.accepted) return accept_fallback(name, h.why, h.iterations, h.result);
      runs.push_back({name, h.interrupted ? "stopped by the callback" : "no rounded pair passed the check", h.iterations});
      m_result.info.iterations = total_iterations();
      m_result.info.solve_time_s = timer.seconds();
      m_result.message += " (" + name + " did not pass: " + h.why + ")";
      if (h.interrupted) m_result.status = Status::Interrupted;
      // (its best rounded pair, by the rule of adopt_best)
      if (!h.interrupted)
        adopt_best(name, runs.size() - 1,
                   "its best rounded pair (x, Y) / tau, iteration " + std::to_string(h.best_iteration) +
                       ", tau = " + fmt("%.2e", h.best_tau),
                   h.best_merit, h.best);
      if (!h.interrupted) m_result.message += detail::ill_posed_note(h);
    }
  }
  // The counts and the list of runs go into every answer returned from here on.
  auto finish = [&]() -> const Result& {
    m_result.info.iterations = total_iterations();
    m_result.message += runs_note();
    return m_result;
  };
  const Status first = m_result.status;
  // (not after AlmostSolved: that answer is usually what the caller needs, and a second solve of
  // the many near-boundary LMIs of the certificate searches would double their time)
  const bool failed = first == Status::Stalled || first == Status::NumericalError;
  // Not for large problems (m > kRescaleMaxM): there a second solve would double a long run and the
  // first result stands.
  constexpr Index kRescaleMaxM = 500;
  if (!failed || !st.rescale_on_failure || m_impl->m > kRescaleMaxM || timer.seconds() > st.time_limit_s)
    return finish();
  // Fallback: solve the diagonally scaled problem and keep its pair only if the unscaled pair,
  // checked from the original data (certificate.hpp), meets the tolerances, or its certificate of
  // infeasibility checks out on the original data.
  const Problem& p = m_impl->original;
  const Scaling sc = make_scaling(p);
  if (sc.spread < 10.0) return finish();  // nothing to gain from rescaling
  Impl scaled;
  scaled.build(sc.scaled);
  Settings st2 = st;
  st2.rescale_on_failure = false;
  st2.time_limit_s = st.time_limit_s - timer.seconds();
  Result r2;
  scaled.first_iteration = total_iterations();
  scaled.run(st2, r2);
  runs.push_back({"diagonally rescaled run", outcome(r2), r2.info.iterations});
  if (r2.status == Status::Interrupted) {
    // Checkpoint: the callback stopped the rescaled run; the unscaled pair is returned.
    m_result.status = Status::Interrupted;
    m_result.message += " (the diagonally rescaled run was stopped by the callback)";
    return finish();
  }
  auto note = [&](Result& r, const std::string& what) {
    returned = runs.size() - 1;
    r.info.setup_time_s = m_result.info.setup_time_s;
    r.info.solve_time_s = timer.seconds();
    r.message = what + " after diagonal rescaling (unscaled run: " + m_result.message + ")";
    m_result = std::move(r);
  };
  if (r2.status == Status::Solved || r2.status == Status::AlmostSolved) {
    Vec x = sc.s.cwiseProduct(r2.x);
    BlockMatrix X = r2.X, Y = r2.Y;
    congruence(p.blocks, sc, true, X);
    congruence(p.blocks, sc, false, Y);
    const auto chk = check_solution(p, x, Y, &X);
    const bool ok = detail::checked_primal_error(chk) <= st.eps_feas && chk.dual_equation_residual <= st.eps_feas &&
                    chk.rel_gap <= st.eps_gap && chk.min_lambda_Y >= 0.0;
    if (ok) {
      r2.x = std::move(x);
      r2.X = std::move(X);
      r2.Y = std::move(Y);
      detail::info_from_check(chk, r2.info);
      r2.status = Status::Solved;
      note(r2, "optimal (tolerances checked on the original data)");
    }
  } else if (r2.status == Status::PrimalInfeasible) {
    BlockMatrix Yc = r2.certificate_Y;
    congruence(p.blocks, sc, false, Yc);
    const auto chk = check_primal_infeasibility(p, Yc);
    const double radius_scale = 1.0 + sc.s.cwiseProduct(r2.x).norm();
    if (chk.f0_dot_y > 0.0 && chk.lambda_min >= 0.0 && chk.equation_residual * radius_scale <= st.eps_infeas) {
      r2.certificate_Y = std::move(Yc);
      note(r2, "primal infeasible (certificate checked on the original data)");
    }
  } else if (r2.status == Status::DualInfeasible) {
    Vec xc = sc.s.cwiseProduct(r2.certificate_x);
    const auto chk = check_dual_infeasibility(p, xc);
    if (chk.valid(st.eps_infeas)) {
      r2.certificate_x = std::move(xc);
      note(r2, "dual infeasible (certificate checked on the original data)");
    }
  }
  return finish();
}

Result solve(const Problem& problem, const Settings& settings) {
  Solver s(settings);
  s.setup(problem);
  return s.solve();
}

}  // namespace coevo::sdp

