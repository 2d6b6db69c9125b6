// One number formatted for the solvers' messages and logs (printf-style, one double).
#pragma once
#include <cstdio>
#include <string>

namespace coevo::sdp::detail {

/// fmt("%.2e", 1.5e-9) == "1.50e-09"; f must take exactly one double (at most 63 characters out).
inline std::string fmt(const char* f, double a) {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, a);
  return buf;
}

}  // namespace coevo::sdp::detail
