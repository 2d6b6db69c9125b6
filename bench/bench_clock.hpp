// The benches' clock and their unit of work (bench/reduced_1e6.cpp, bench/exact_design_scaling.cpp):
// CPU (user + sys of the process) and wall seconds, and the median time of one sparse product
// y = A x measured in the same run, so that a time on the shared machine is read as a ratio.
#pragma once
#include <benchmark/benchmark.h>

#include <algorithm>
#include <ctime>
#include <vector>

#include "coevo/core/types.hpp"

namespace coevo::bench {

/// (CPU = user + sys of the process, wall) seconds since construction or reset().
class Clock {
 public:
  Clock() { reset(); }
  void reset() {
    m_cpu = now(CLOCK_PROCESS_CPUTIME_ID);
    m_wall = now(CLOCK_MONOTONIC);
  }
  [[nodiscard]] double cpu() const { return now(CLOCK_PROCESS_CPUTIME_ID) - m_cpu; }
  [[nodiscard]] double wall() const { return now(CLOCK_MONOTONIC) - m_wall; }

 private:
  static double now(clockid_t id) {
    timespec t{};
    clock_gettime(id, &t);
    return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
  }
  double m_cpu = 0.0, m_wall = 0.0;
};

/// A (CPU, wall) pair of seconds.
struct Times {
  double cpu = 0.0, wall = 0.0;
};

inline double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t k = v.size() / 2;
  return v.size() % 2 ? v[k] : 0.5 * (v[k - 1] + v[k]);
}

/// Median (CPU, wall) seconds of `count` products y = A x (Eigen's product, the benches' unit).
inline Times product_time(const SpMat& A, const Vec& x, int count) {
  Vec y(A.rows());
  std::vector<double> cpu, wall;
  for (int k = 0; k < count; ++k) {
    Clock c;
    y.noalias() = A * x;
    benchmark::DoNotOptimize(y.data());
    cpu.push_back(c.cpu());
    wall.push_back(c.wall());
  }
  return {median(cpu), median(wall)};
}

}  // namespace coevo::bench
