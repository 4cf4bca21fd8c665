#pragma once
// Comparisons of OEM messages for tests/reports/oem_test.cc and oem_reader_test.cc: bit for bit,
// except for the doubles whose shortest exact text needs 17 digits, which the writer rounds to
// the 16 CCSDS 502.0 allows: those within one unit of their 16th digit (half a unit when
// rounded; one when truncated, as the largest doubles are to stay finite), plus one ulp for the
// parser's own rounding (a writer of 15 digits would be off by up to 5 units).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <string>

#include "reports/oem.h"

namespace lincov::reports::oem_test {

inline std::uint64_t Bits(double value) {
  std::uint64_t bits = 0;
  std::memcpy(&bits, &value, sizeof(bits));
  return bits;
}

inline ::testing::AssertionResult SameTo16Digits(double a, double b) {
  if (Bits(a) == Bits(b)) return ::testing::AssertionSuccess();
  if (std::isfinite(a) && a != 0.0) {
    const double unit16 = std::pow(10.0, std::floor(std::log10(std::abs(a))) - 15.0);
    const double ulp = std::abs(std::nextafter(b, 2.0 * b) - b);
    if (std::abs(a - b) <= unit16 + ulp) return ::testing::AssertionSuccess();
  }
  return ::testing::AssertionFailure() << std::hexfloat << a << " != " << b;
}

inline void ExpectSameState(const OemEpochState& a, const OemEpochState& b) {
  EXPECT_EQ(a.epoch, b.epoch);
  EXPECT_TRUE(SameTo16Digits(a.x, b.x));
  EXPECT_TRUE(SameTo16Digits(a.y, b.y));
  EXPECT_TRUE(SameTo16Digits(a.z, b.z));
  EXPECT_TRUE(SameTo16Digits(a.vx, b.vx));
  EXPECT_TRUE(SameTo16Digits(a.vy, b.vy));
  EXPECT_TRUE(SameTo16Digits(a.vz, b.vz));
  ASSERT_EQ(a.acceleration.has_value(), b.acceleration.has_value());
  if (a.acceleration) {
    for (int i = 0; i < 3; ++i)
      EXPECT_TRUE(SameTo16Digits((*a.acceleration)[i], (*b.acceleration)[i]));
  }
}

inline void ExpectSameMessage(const Oem& a, const Oem& b) {
  EXPECT_EQ(a.originator, b.originator);
  EXPECT_EQ(a.creation_date, b.creation_date);
  EXPECT_EQ(a.comments, b.comments);
  ASSERT_EQ(a.segments.size(), b.segments.size());
  for (std::size_t s = 0; s < a.segments.size(); ++s) {
    SCOPED_TRACE("segment " + std::to_string(s));
    const OemSegment& x = a.segments[s];
    const OemSegment& y = b.segments[s];
    EXPECT_EQ(x.object_name, y.object_name);
    EXPECT_EQ(x.object_id, y.object_id);
    EXPECT_EQ(x.center_name, y.center_name);
    EXPECT_EQ(x.ref_frame, y.ref_frame);
    EXPECT_EQ(x.time_system, y.time_system);
    EXPECT_EQ(x.start_time, y.start_time);
    EXPECT_EQ(x.stop_time, y.stop_time);
    EXPECT_EQ(x.comments, y.comments);
    EXPECT_EQ(x.ref_frame_epoch, y.ref_frame_epoch);
    EXPECT_EQ(x.useable_start_time, y.useable_start_time);
    EXPECT_EQ(x.useable_stop_time, y.useable_stop_time);
    EXPECT_EQ(x.interpolation, y.interpolation);
    EXPECT_EQ(x.interpolation_degree, y.interpolation_degree);
    EXPECT_EQ(x.data_comments, y.data_comments);
    ASSERT_EQ(x.states.size(), y.states.size());
    for (std::size_t i = 0; i < x.states.size(); ++i) {
      SCOPED_TRACE("state " + std::to_string(i));
      ExpectSameState(x.states[i], y.states[i]);
    }
    ASSERT_EQ(x.covariances.size(), y.covariances.size());
    for (std::size_t i = 0; i < x.covariances.size(); ++i) {
      SCOPED_TRACE("covariance " + std::to_string(i));
      EXPECT_EQ(x.covariances[i].epoch, y.covariances[i].epoch);
      EXPECT_EQ(x.covariances[i].ref_frame, y.covariances[i].ref_frame);
      EXPECT_EQ(x.covariances[i].comment, y.covariances[i].comment);
      for (std::size_t k = 0; k < 21; ++k) {
        EXPECT_TRUE(SameTo16Digits(x.covariances[i].lower[k], y.covariances[i].lower[k])) << k;
      }
    }
  }
}

}  // namespace lincov::reports::oem_test
