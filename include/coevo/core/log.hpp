// The house conventions for solver output and progress, shared by sdp, gne, coevolution and the
// designs (issue 16):
//  - every Settings struct has `bool verbose` and `std::ostream* log = nullptr`; verbose output
//    goes to *log, or to standard output when log is null (log_stream below);
//  - every Settings struct has `callback`, a std::function<bool(const Info&)> called once per
//    iteration (or per solve, for the designs); returning false stops the run with
//    Status::Interrupted.
// Public headers include <iosfwd>/<ostream> only, never <iostream>.
#pragma once
#include <iosfwd>

namespace coevo {

/// Where a solver's verbose output goes: *log when set, standard output otherwise.
std::ostream& log_stream(std::ostream* log) noexcept;

}  // namespace coevo
