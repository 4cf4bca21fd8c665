#pragma once
// The random stream of Monte Carlo sample i: std::mt19937_64 seeded by
// std::seed_seq{seed_lo, seed_hi, i_lo, i_hi, tag} (32-bit halves), so that a sample's draws
// depend only on (seed, i, tag), not on threads or on other samples. Normal deviates come from
// boost::random::normal_distribution (one algorithm on every standard library), never from
// std::normal_distribution (whose numbers differ between standard libraries). This is the one
// way lincov draws (issue 13 item 3).
//
// Example:
//   SampleStream rng(seed, i, kStreamTag);   // one stream per sample, tagged per Monte Carlo
//   Vector6d z;
//   for (int k = 0; k < 6; ++k) z(k) = rng.Normal();
//   const Vector6d dx = CovarianceFactor<6>(W, "W") * z;
#include <boost/random/normal_distribution.hpp>
#include <cstdint>
#include <random>

namespace lincov {

class SampleStream {
 public:
  /// The stream of sample i of the Monte Carlo tagged `tag` seeded with `seed`.
  SampleStream(std::uint64_t seed, std::uint64_t i, std::uint32_t tag) {
    std::seed_seq seq{Lo(seed), Hi(seed), Lo(i), Hi(i), tag};
    engine_.seed(seq);
  }
  /// The untagged stream, std::seed_seq{seed_lo, seed_hi, i_lo, i_hi} (four words, no tag): the
  /// entry-phase Monte Carlo's stream since before tags existed, kept so that its numbers (and
  /// the lunar-return report) stay the same. New Monte Carlos use the tagged constructor.
  static SampleStream Untagged(std::uint64_t seed, std::uint64_t i) {
    std::seed_seq seq{Lo(seed), Hi(seed), Lo(i), Hi(i)};
    return SampleStream(seq);
  }
  /// A standard normal deviate.
  double Normal() { return normal_(engine_); }
  /// The underlying engine, for the models' templated draws (models::ExecutedCorrection takes
  /// any UniformRandomBitGenerator). Draws from it advance this stream.
  std::mt19937_64& Engine() { return engine_; }

 private:
  explicit SampleStream(std::seed_seq& seq) : engine_(seq) {}
  static std::uint32_t Lo(std::uint64_t v) { return static_cast<std::uint32_t>(v & 0xffffffffULL); }
  static std::uint32_t Hi(std::uint64_t v) { return static_cast<std::uint32_t>(v >> 32); }

  std::mt19937_64 engine_;
  boost::random::normal_distribution<double> normal_{0.0, 1.0};
};

}  // namespace lincov
