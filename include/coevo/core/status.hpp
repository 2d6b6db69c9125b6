// One status vocabulary for every iterative solver in coevo (house style §3.4).
#pragma once
#include <string_view>

namespace coevo {

/// What an iterative solver found. Invalid *input* never gets here: it throws
/// coevo::invalid_input (core/errors.hpp).
enum class Status {
  Unsolved,          ///< solve() not called yet
  Solved,            ///< every termination test met at the Settings tolerances
  AlmostSolved,      ///< met only at the tolerances times Settings::reduced_factor
  PrimalInfeasible,  ///< the result carries a primal infeasibility certificate
  DualInfeasible,    ///< the result carries a dual infeasibility certificate
  MaxIterations,     ///< iteration limit reached before the tests were met
  TimeLimit,         ///< time limit reached before the tests were met
  Stalled,           ///< no progress for several iterations
  NumericalError,    ///< a factorization or step failed after every remedy
  Interrupted,       ///< Settings::callback returned false (core/log.hpp)
};

constexpr std::string_view to_string(Status s) noexcept {
  switch (s) {
    case Status::Unsolved: return "unsolved";
    case Status::Solved: return "solved";
    case Status::AlmostSolved: return "solved to reduced accuracy";
    case Status::PrimalInfeasible: return "primal infeasible";
    case Status::DualInfeasible: return "dual infeasible";
    case Status::MaxIterations: return "iteration limit reached";
    case Status::TimeLimit: return "time limit reached";
    case Status::Stalled: return "stalled";
    case Status::NumericalError: return "numerical error";
    case Status::Interrupted: return "stopped by the callback";
  }
  return "unknown";
}

/// May the returned iterate be used as an answer?
constexpr bool is_usable(Status s) noexcept { return s == Status::Solved || s == Status::AlmostSolved; }

}  // namespace coevo
