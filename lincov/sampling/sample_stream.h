#pragma once
// The random stream of Monte Carlo sample i: std::mt19937_64 seeded by
// std::seed_seq{seed_lo, seed_hi, i_lo, i_hi, tag} (32-bit halves), so that a sample's draws
// depend only on (seed, i, tag), not on threads or on other samples. Normal deviates come from
// boost::random::normal_distribution (one algorithm on every standard library).
#include <boost/random/normal_distribution.hpp>
#include <cstdint>
#include <random>

namespace lincov {

class SampleStream {
 public:
  SampleStream(std::uint64_t seed, std::uint64_t i, std::uint32_t tag) {
    std::seed_seq seq{
        static_cast<std::uint32_t>(seed & 0xffffffffULL), static_cast<std::uint32_t>(seed >> 32),
        static_cast<std::uint32_t>(i & 0xffffffffULL), static_cast<std::uint32_t>(i >> 32), tag};
    engine_.seed(seq);
  }
  /// A standard normal deviate.
  double Normal() { return normal_(engine_); }

 private:
  std::mt19937_64 engine_;
  boost::random::normal_distribution<double> normal_{0.0, 1.0};
};

}  // namespace lincov
