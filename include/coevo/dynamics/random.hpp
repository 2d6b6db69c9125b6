// The case-study generator's random numbers, bit-for-bit reproducible on every platform:
// std::mt19937_64 (its output sequence is fixed by the C++ standard) with our own distributions,
// because std::uniform_real_distribution, std::uniform_int_distribution and std::shuffle are not
// specified bit-for-bit and differ between libstdc++, libc++ and MSVC.
#pragma once
#include <cstdint>
#include <random>
#include <utility>
#include <vector>

#include "coevo/core/types.hpp"

namespace coevo::dynamics {

class Rng {
 public:
  explicit Rng(std::uint64_t seed) : m_engine(seed) {}

  /// Uniform on [0, 1): the top 53 bits of one 64-bit draw, times 2^-53.
  double uniform01() { return static_cast<double>(m_engine() >> 11) * 0x1.0p-53; }
  /// Uniform on [a, b): a + (b - a) * uniform01().
  double uniform(double a, double b) { return a + (b - a) * uniform01(); }
  /// Uniform integer in [0, n), n >= 1: rejection of the top partial block (no modulo bias).
  Index below(Index n) {
    const auto un = static_cast<std::uint64_t>(n);
    const std::uint64_t limit = UINT64_MAX - (UINT64_MAX % un);
    std::uint64_t r = m_engine();
    while (r >= limit) r = m_engine();
    return static_cast<Index>(r % un);
  }
  /// Fisher-Yates: v[k] swapped with v[below(k + 1)] for k = size-1 down to 1.
  template <typename T>
  void shuffle(std::vector<T>& v) {
    for (std::size_t k = v.size(); k > 1; --k)
      std::swap(v[k - 1], v[static_cast<std::size_t>(below(static_cast<Index>(k)))]);
  }
  /// `count` distinct values of [0, n) (partial Fisher-Yates on 0..n-1), in draw order.
  std::vector<Index> sample(Index n, Index count) {
    std::vector<Index> pool(static_cast<std::size_t>(n));
    for (Index i = 0; i < n; ++i) pool[static_cast<std::size_t>(i)] = i;
    for (Index k = 0; k < count; ++k)
      std::swap(pool[static_cast<std::size_t>(k)], pool[static_cast<std::size_t>(k + below(n - k))]);
    pool.resize(static_cast<std::size_t>(count));
    return pool;
  }
  std::mt19937_64& engine() { return m_engine; }

 private:
  std::mt19937_64 m_engine;
};

/// Counter-based random numbers (the `counter` market generator, docs/distributed.md): every
/// draw is a pure function of (seed, stream, i, j), so any process can draw any part of an
/// instance without drawing the rest. A 64-bit key from the seed, then each word folded in with
/// one bijective multiply-xorshift mixing step.
class CounterRng {
 public:
  explicit CounterRng(std::uint64_t seed) : m_key(mix(seed ^ 0x6a09e667f3bcc909ULL)) {}

  /// 64 random bits for (stream, i, j).
  [[nodiscard]] std::uint64_t bits(std::uint64_t stream, std::uint64_t i, std::uint64_t j = 0) const {
    std::uint64_t h = mix(m_key ^ stream);
    h = mix(h ^ i);
    return mix(h ^ j);
  }
  /// Uniform on [0, 1): the top 53 bits of bits(stream, i, j), times 2^-53.
  [[nodiscard]] double uniform01(std::uint64_t stream, std::uint64_t i, std::uint64_t j = 0) const {
    return static_cast<double>(bits(stream, i, j) >> 11) * 0x1.0p-53;
  }
  [[nodiscard]] double uniform(double a, double b, std::uint64_t stream, std::uint64_t i, std::uint64_t j = 0) const {
    return a + (b - a) * uniform01(stream, i, j);
  }
  /// Uniform integer in [0, n), n >= 1, for (stream, i, j): rejection of the top partial block,
  /// the t-th retry drawn at (stream, i, j + t 2^40) (j < 2^40).
  [[nodiscard]] Index below(Index n, std::uint64_t stream, std::uint64_t i, std::uint64_t j = 0) const {
    const auto un = static_cast<std::uint64_t>(n);
    const std::uint64_t limit = UINT64_MAX - (UINT64_MAX % un);
    std::uint64_t r = bits(stream, i, j);
    for (std::uint64_t t = 1; r >= limit; ++t) r = bits(stream, i, j + (t << 40));
    return static_cast<Index>(r % un);
  }
  /// The mixing step: an odd multiply and xorshifts (each a bijection of 64-bit words).
  [[nodiscard]] static constexpr std::uint64_t mix(std::uint64_t z) {
    z += 0x9e3779b97f4a7c15ULL;
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
  }

 private:
  std::uint64_t m_key;
};

/// A pseudo-random permutation of [0, n) evaluated pointwise in O(1) expected time: a four-round
/// balanced Feistel network on 2 h bits (4^h >= n, h >= 1) with CounterRng round functions,
/// cycle-walked back into [0, n) (a permutation of [0, 4^h) restricted by iteration to [0, n) is
/// a permutation of [0, n); at most 4 n / n expected steps).
class CounterPermutation {
 public:
  CounterPermutation(const CounterRng& rng, std::uint64_t stream, Index n) : m_rng(rng), m_stream(stream), m_n(n) {
    while ((std::uint64_t{1} << (2 * m_half)) < static_cast<std::uint64_t>(n)) ++m_half;
    m_mask = (std::uint64_t{1} << m_half) - 1;
  }
  [[nodiscard]] Index operator()(Index x) const {
    std::uint64_t y = static_cast<std::uint64_t>(x);
    do y = round_trip(y);
    while (y >= static_cast<std::uint64_t>(m_n));
    return static_cast<Index>(y);
  }
  [[nodiscard]] Index size() const { return m_n; }

 private:
  [[nodiscard]] std::uint64_t round_trip(std::uint64_t y) const {
    std::uint64_t left = y >> m_half, right = y & m_mask;
    for (std::uint64_t round = 0; round < 4; ++round) {
      const std::uint64_t f = m_rng.bits(m_stream, round, right) & m_mask;
      left = std::exchange(right, left ^ f);
    }
    return (left << m_half) | right;
  }
  CounterRng m_rng;
  std::uint64_t m_stream;
  Index m_n;
  int m_half = 1;
  std::uint64_t m_mask = 1;
};

}  // namespace coevo::dynamics
