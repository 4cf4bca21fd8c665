#pragma once
// The tests' own deterministic random matrices, in place of std::rand (whose sequence differs
// between C libraries) and Eigen's ::Random (which calls it): one SampleStream
// (lincov/sampling/sample_stream.h: std::mt19937_64, whose sequence the standard fixes) per
// test program, reseeded by SeedTestRandom(n); entries are U[-1, 1) from the engine's top 53
// bits (no std::uniform_real_distribution, which is library-specific too).
#include <Eigen/Core>
#include <cstdint>

#include "lincov/sampling/sample_stream.h"

namespace lincov::testing {

inline constexpr std::uint32_t kTestStreamTag = 0x7e57u;  // "test": a tag no Monte Carlo uses

inline SampleStream& TestStream() {
  static SampleStream s(0, 0, kTestStreamTag);
  return s;
}

/// Restarts the draws at stream `seed` (each test seeds, so tests do not depend on their order).
inline void SeedTestRandom(unsigned seed) { TestStream() = SampleStream(seed, 0, kTestStreamTag); }

/// U[-1, 1).
inline double TestUniform() {
  constexpr double kTwoToMinus53 = 1.0 / 9007199254740992.0;  // 2^-53
  return 2.0 * static_cast<double>(TestStream().Engine()() >> 11) * kTwoToMinus53 - 1.0;
}

/// A fixed-size matrix of independent U[-1, 1) entries, drawn column by column.
template <typename M>
M RandomMatrix() {
  M m;
  for (Eigen::Index j = 0; j < m.cols(); ++j)
    for (Eigen::Index i = 0; i < m.rows(); ++i) m(i, j) = TestUniform();
  return m;
}

}  // namespace lincov::testing
