#include "lincov/sampling/sample_stream.h"

#include <gtest/gtest.h>

#include <random>

namespace lincov {
namespace {

// A stream is a function of (seed, i, tag) only; the untagged stream is the four-word seed_seq
// of the entry-phase Monte Carlo (its numbers must not change: the lunar report depends on them).
TEST(SampleStream, IsAFunctionOfSeedIndexAndTag) {
  SampleStream a(7, 3, 1), b(7, 3, 1), c(7, 4, 1), d(7, 3, 2), e(8, 3, 1);
  const double va = a.Normal();
  EXPECT_EQ(va, b.Normal());
  EXPECT_NE(va, c.Normal());
  EXPECT_NE(va, d.Normal());
  EXPECT_NE(va, e.Normal());
}

TEST(SampleStream, UntaggedIsTheFourWordSeedSequence) {
  const std::uint64_t seed = 0x123456789abcdefULL, i = 0x100000002ULL;
  std::seed_seq seq{0x89abcdefu, 0x01234567u, 0x2u, 0x1u};
  std::mt19937_64 engine(seq);
  boost::random::normal_distribution<double> normal(0.0, 1.0);
  SampleStream s = SampleStream::Untagged(seed, i);
  for (int k = 0; k < 10; ++k) EXPECT_EQ(s.Normal(), normal(engine)) << k;
  EXPECT_EQ(s.Engine()(), engine());  // the engine is the same one, at the same position
}

}  // namespace
}  // namespace lincov
