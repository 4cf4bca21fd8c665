// Tests of reports/oem (CCSDS OEM 2.0 KVN writer and parser). Oracles, none sharing code with
// oem.cc:
// - the exact text of small messages, typed by hand from the layout of CCSDS 502.0 section 5
//   and the number format documented in oem.h (shortest round-trip digits, worked out by
//   hand for simple values);
// - write -> parse round trips of random doubles (every finite bit pattern, including
//   subnormals and -0), compared bit for bit;
// - hand-written sample messages in the style of the standard's annex examples, parsed and
//   compared with the values typed in the test;
// - malformed messages, whose error line numbers are counted by hand.
// All numerical comparisons are exact (no tolerance): the writer prints enough digits for an
// exact round trip, and the parser (std::from_chars) and the compiler both round a decimal
// literal to the nearest double, so a parsed "1.5e-04" equals the literal 1.5e-04 exactly.
#include "reports/oem.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <optional>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

namespace lincov::reports {
namespace {

std::uint64_t Bits(double value) {
  std::uint64_t bits = 0;
  std::memcpy(&bits, &value, sizeof(bits));
  return bits;
}

::testing::AssertionResult SameBits(double a, double b) {
  if (Bits(a) == Bits(b)) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << std::hexfloat << a << " != " << b;
}

void ExpectSameState(const OemEpochState& a, const OemEpochState& b) {
  EXPECT_EQ(a.epoch, b.epoch);
  EXPECT_TRUE(SameBits(a.x, b.x));
  EXPECT_TRUE(SameBits(a.y, b.y));
  EXPECT_TRUE(SameBits(a.z, b.z));
  EXPECT_TRUE(SameBits(a.vx, b.vx));
  EXPECT_TRUE(SameBits(a.vy, b.vy));
  EXPECT_TRUE(SameBits(a.vz, b.vz));
  ASSERT_EQ(a.acceleration.has_value(), b.acceleration.has_value());
  if (a.acceleration) {
    for (int i = 0; i < 3; ++i) EXPECT_TRUE(SameBits((*a.acceleration)[i], (*b.acceleration)[i]));
  }
}

void ExpectSameMessage(const Oem& a, const Oem& b) {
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
        EXPECT_TRUE(SameBits(x.covariances[i].lower[k], y.covariances[i].lower[k])) << k;
      }
    }
  }
}

// The message text of the exact-format test: header, one segment, two states, one
// covariance with COV_REF_FRAME and a two-line comment.
Oem TinyMessage() {
  Oem oem;
  oem.originator = "LINCOV TEST";
  oem.creation_date = "2024-03-01T12:00:00";
  oem.comments = {"Tiny message for the format test"};
  OemSegment& s = oem.segments.emplace_back();
  s.object_name = "TEST CRAFT";
  s.object_id = "2024-999A";
  s.center_name = "EARTH";
  s.ref_frame = "EME2000";
  s.time_system = "TDB";
  s.start_time = "1969-07-22T04:55:42.000000";
  s.stop_time = "1969-07-22T05:55:42.000000";
  s.comments = {"Reference trajectory"};
  s.states.push_back({"1969-07-22T04:55:42.000000", 7000.0, -0.25, 0.0, 1.5, 7.7843, -0.0});
  // 0.1 + 0.2 = 0.30000000000000004 needs 17 digits; 1/3 needs 16.
  s.states.push_back(
      {"1969-07-22T05:55:42.000000", 6578.137, 0.1 + 0.2, 1.0 / 3.0, -1.0e-6, 1.0e20, 123456789.0});
  s.covariances.push_back({"1969-07-22T05:55:42.000000",
                           "GCRF",
                           {1.0,                                    // row 1
                            0.5,  2.0,                              // row 2
                            0.0,  0.25, 3.0,                        // row 3
                            1e-3, 0.0,  0.0,  1e-4,                 // row 4
                            0.0,  1e-3, 0.0,  0.0,  1e-4,           // row 5
                            0.0,  0.0,  1e-3, 0.0,  0.0,  2.5e-5},  // row 6
                           "W after correction 1\nunits km**2, km**2/s, km**2/s**2"});
  return oem;
}

TEST(OemTest, ExactTextOfTinyMessage) {
  const std::string expected =
      "CCSDS_OEM_VERS = 2.0\n"
      "COMMENT Tiny message for the format test\n"
      "CREATION_DATE = 2024-03-01T12:00:00\n"
      "ORIGINATOR = LINCOV TEST\n"
      "\n"
      "META_START\n"
      "COMMENT Reference trajectory\n"
      "OBJECT_NAME = TEST CRAFT\n"
      "OBJECT_ID = 2024-999A\n"
      "CENTER_NAME = EARTH\n"
      "REF_FRAME = EME2000\n"
      "TIME_SYSTEM = TDB\n"
      "START_TIME = 1969-07-22T04:55:42.000000\n"
      "STOP_TIME = 1969-07-22T05:55:42.000000\n"
      "META_STOP\n"
      "\n"
      "1969-07-22T04:55:42.000000 7.0e+03 -2.5e-01 0.0e+00 1.5e+00 7.7843e+00 -0.0e+00\n"
      "1969-07-22T05:55:42.000000 6.578137e+03 3.0000000000000004e-01 3.333333333333333e-01 "
      "-1.0e-06 1.0e+20 1.23456789e+08\n"
      "\n"
      "COVARIANCE_START\n"
      "COMMENT W after correction 1\n"
      "COMMENT units km**2, km**2/s, km**2/s**2\n"
      "EPOCH = 1969-07-22T05:55:42.000000\n"
      "COV_REF_FRAME = GCRF\n"
      "1.0e+00\n"
      "5.0e-01 2.0e+00\n"
      "0.0e+00 2.5e-01 3.0e+00\n"
      "1.0e-03 0.0e+00 0.0e+00 1.0e-04\n"
      "0.0e+00 1.0e-03 0.0e+00 0.0e+00 1.0e-04\n"
      "0.0e+00 0.0e+00 1.0e-03 0.0e+00 0.0e+00 2.5e-05\n"
      "COVARIANCE_STOP\n";
  EXPECT_EQ(WriteOemKvn(TinyMessage()), expected);
}

TEST(OemTest, ExactTextWithOptionalMetadataAndAcceleration) {
  Oem oem;
  oem.originator = "X";
  oem.creation_date = "2024-061T00:00:00Z";
  OemSegment& s = oem.segments.emplace_back();
  s.object_name = "A";
  s.object_id = "B";
  s.center_name = "MOON";
  s.ref_frame = "ICRF";
  s.ref_frame_epoch = "2000-01-01T12:00:00";
  s.time_system = "UTC";
  s.start_time = "2024-01-01T00:00:00";
  s.useable_start_time = "2024-01-01T00:00:01";
  s.useable_stop_time = "2024-01-01T00:00:02";
  s.stop_time = "2024-01-01T00:00:03";
  s.interpolation = "LAGRANGE";
  s.interpolation_degree = 5;
  s.data_comments = {"data", ""};
  OemEpochState state{"2024-01-01T00:00:00", 1.0, 2.0, 3.0, 4.0, 5.0, 6.0};
  state.acceleration = std::array<double, 3>{-1e-3, 2e-3, 0.125};
  s.states.push_back(state);
  const std::string expected =
      "CCSDS_OEM_VERS = 2.0\n"
      "CREATION_DATE = 2024-061T00:00:00Z\n"
      "ORIGINATOR = X\n"
      "\n"
      "META_START\n"
      "OBJECT_NAME = A\n"
      "OBJECT_ID = B\n"
      "CENTER_NAME = MOON\n"
      "REF_FRAME = ICRF\n"
      "REF_FRAME_EPOCH = 2000-01-01T12:00:00\n"
      "TIME_SYSTEM = UTC\n"
      "START_TIME = 2024-01-01T00:00:00\n"
      "USEABLE_START_TIME = 2024-01-01T00:00:01\n"
      "USEABLE_STOP_TIME = 2024-01-01T00:00:02\n"
      "STOP_TIME = 2024-01-01T00:00:03\n"
      "INTERPOLATION = LAGRANGE\n"
      "INTERPOLATION_DEGREE = 5\n"
      "META_STOP\n"
      "\n"
      "COMMENT data\n"
      "COMMENT\n"
      "2024-01-01T00:00:00 1.0e+00 2.0e+00 3.0e+00 4.0e+00 5.0e+00 6.0e+00 -1.0e-03 2.0e-03 "
      "1.25e-01\n";
  EXPECT_EQ(WriteOemKvn(oem), expected);
}

TEST(OemTest, TinyMessageRoundTripsExactly) {
  const Oem oem = TinyMessage();
  const Oem back = ParseOemKvn(WriteOemKvn(oem));
  ExpectSameMessage(oem, back);
  // The two-line covariance comment comes back joined by '\n'.
  EXPECT_EQ(back.segments[0].covariances[0].comment,
            "W after correction 1\nunits km**2, km**2/s, km**2/s**2");
}

// Any finite double: random bit patterns (covers subnormals, huge and tiny exponents, -0).
double RandomFiniteDouble(std::mt19937_64& rng) {
  while (true) {
    const std::uint64_t bits = rng();
    double value = 0.0;
    std::memcpy(&value, &bits, sizeof(value));
    if (std::isfinite(value)) return value;
  }
}

TEST(OemTest, RandomMessagesRoundTripBitForBit) {
  std::mt19937_64 rng(20240301);  // fixed seed: the test is deterministic
  std::uniform_real_distribution<double> km(-4.0e5, 4.0e5);  // Earth-Moon distances
  const std::vector<double> edge = {0.0,
                                    -0.0,
                                    std::numeric_limits<double>::denorm_min(),
                                    -std::numeric_limits<double>::denorm_min(),
                                    std::numeric_limits<double>::min(),
                                    std::numeric_limits<double>::max(),
                                    std::numeric_limits<double>::lowest(),
                                    std::numeric_limits<double>::epsilon(),
                                    0.1 + 0.2,
                                    1.0 / 3.0};
  Oem oem;
  oem.originator = "LINCOV";
  oem.creation_date = "2024-03-01T12:00:00.123456";
  oem.comments = {"first", "", "third: with = sign and COMMENT word"};
  for (int seg = 0; seg < 3; ++seg) {
    OemSegment& s = oem.segments.emplace_back();
    s.object_name = "OBJECT " + std::to_string(seg);
    s.object_id = "2024-999A";
    s.center_name = "EARTH";
    s.ref_frame = seg == 0 ? "EME2000" : "GCRF";
    s.time_system = "TDB";
    s.start_time = "2024-01-01T00:00:00.000000";
    s.stop_time = "2024-01-02T00:00:00.000000";
    if (seg == 1) {
      s.useable_start_time = "2024-01-01T00:10:00.000000";
      s.interpolation = "HERMITE";
      s.interpolation_degree = 7;
      s.comments = {"segment comment"};
      s.data_comments = {"data comment 1", "data comment 2"};
    }
    for (int i = 0; i < 50; ++i) {
      OemEpochState st{"2024-01-01T00:00:00.000000", 0, 0, 0, 0, 0, 0};
      double* v[6] = {&st.x, &st.y, &st.z, &st.vx, &st.vy, &st.vz};
      for (int k = 0; k < 6; ++k) {
        const int pick = (i + k) % 3;
        *v[k] = pick == 0   ? RandomFiniteDouble(rng)
                : pick == 1 ? km(rng)
                            : edge[static_cast<std::size_t>(i + k) % edge.size()];
      }
      if (i % 4 == 0) {
        st.acceleration = std::array<double, 3>{RandomFiniteDouble(rng), km(rng) * 1e-9,
                                                edge[static_cast<std::size_t>(i) % edge.size()]};
      }
      s.states.push_back(st);
    }
    for (int i = 0; i < 4 * seg; ++i) {
      OemCovariance c{"2024-01-01T01:00:00.000000", i % 2 ? "RTN" : "", {}, ""};
      for (std::size_t k = 0; k < 21; ++k) {
        c.lower[k] =
            k % 2 ? RandomFiniteDouble(rng) : edge[(k + static_cast<std::size_t>(i)) % edge.size()];
      }
      if (i % 3 == 1) c.comment = i % 2 ? "P (estimation errors)" : "W\nsecond line";
      s.covariances.push_back(c);
    }
  }
  const std::string text = WriteOemKvn(oem);
  const Oem back = ParseOemKvn(text);
  ExpectSameMessage(oem, back);
  // Writing what was parsed gives the same bytes (the writer is a function of the values).
  EXPECT_EQ(WriteOemKvn(back), text);
}

// ---------------------------------------------------------------------------------------
// A sample in the style of the annex examples of CCSDS 502.0 (hand-written values): header
// comments, aligned "KEY = value" with extra blanks, all optional metadata, data comments,
// a covariance section with three matrices (section comment, per-matrix comment, blank
// lines, COV_REF_FRAME on two), a second segment with accelerations and a day-of-year epoch.
constexpr const char* kSample = R"(CCSDS_OEM_VERS = 2.0
COMMENT  Sample message in the layout of the CCSDS 502.0 annex examples.
COMMENT  Values are invented for the parser test.
CREATION_DATE = 2024-202T12:00:00Z
ORIGINATOR    = LINCOV SAMPLE

META_START
COMMENT Segment 1: coast before the maneuver
OBJECT_NAME          = LUNAR RETURN PROBE
OBJECT_ID            = 2024-999A
CENTER_NAME          = EARTH
REF_FRAME            = EME2000
TIME_SYSTEM          = UTC
START_TIME           = 2024-07-20T12:00:00.000
USEABLE_START_TIME   = 2024-07-20T12:10:00.000
USEABLE_STOP_TIME    = 2024-07-20T12:50:00.000
STOP_TIME            = 2024-07-20T13:00:00.000
INTERPOLATION        = HERMITE
INTERPOLATION_DEGREE = 7
META_STOP

COMMENT This ephemeris was produced for the parser test only. Its accuracy
COMMENT is not stated.
2024-07-20T12:00:00.000  -361234.567  120345.678  45678.9012  -0.123456  -0.987654  -0.345678
2024-07-20T12:30:00.000  -361456.789  118567.891  45056.7890  -0.123789  -0.988012  -0.345901
2024-07-20T13:00:00.000  -361679.012  116789.012  44434.5678  -0.124122  -0.988370  -0.346124

COVARIANCE_START
COMMENT Navigation solutions at the start and the end of the segment
EPOCH = 2024-07-20T12:00:00.000
COV_REF_FRAME = EME2000
 2.5000000e-01
 1.2000000e-02  3.6000000e-01
-7.5000000e-03 -2.1000000e-02  4.9000000e-01
 1.1000000e-06  2.2000000e-06 -3.3000000e-06  4.0000000e-09
-4.4000000e-06  5.5000000e-06  6.6000000e-06  1.0000000e-10  9.0000000e-09
 7.7000000e-06 -8.8000000e-06  9.9000000e-06 -2.0000000e-10  3.0000000e-10  1.6000000e-08

EPOCH = 2024-07-20T12:30:00.000
 1.0 2.0 3.0 4.0 5.0 6.0 7.0
 8.0 9.0 10.0 11.0 12.0 13.0 14.0
 15.0 16.0 17.0 18.0 19.0 20.0 21.0
COMMENT Propagated, in the radial-transverse-normal frame
EPOCH          =  2024-07-20T13:00:00.000
COV_REF_FRAME  =  RTN
+1.0E+00
0.0 1.0E+00
0.0 0.0 1.0E+00
0.0 0.0 0.0 1.0E-06
0.0 0.0 0.0 0.0 1.0E-06
0.0 0.0 0.0 0.0 0.0 1.0E-06
COVARIANCE_STOP

META_START
COMMENT Segment 2: after the maneuver, with accelerations
OBJECT_NAME = LUNAR RETURN PROBE
OBJECT_ID = 2024-999A
CENTER_NAME = EARTH
REF_FRAME = EME2000
TIME_SYSTEM = UTC
START_TIME = 2024-07-20T13:00:00.000
STOP_TIME = 2024-202T13:30:00Z
META_STOP
2024-07-20T13:00:00.000 -361679.012 116789.012 44434.5678 -0.125 -0.99 -0.35 1.0e-6 -2.0e-6 3.0E-07
2024-202T13:30:00Z -361904.012 115007.012 43804.5678 -0.125 -0.99 -0.35 1.0e-6 -2.0e-6 3.0E-07
)";

TEST(OemTest, ParsesSampleInTheStandardsStyle) {
  const Oem oem = ParseOemKvn(kSample);
  EXPECT_EQ(oem.originator, "LINCOV SAMPLE");
  EXPECT_EQ(oem.creation_date, "2024-202T12:00:00Z");
  EXPECT_EQ(oem.comments, (std::vector<std::string>{
                              "Sample message in the layout of the CCSDS 502.0 annex examples.",
                              "Values are invented for the parser test."}));
  ASSERT_EQ(oem.segments.size(), 2u);

  const OemSegment& s1 = oem.segments[0];
  EXPECT_EQ(s1.object_name, "LUNAR RETURN PROBE");
  EXPECT_EQ(s1.object_id, "2024-999A");
  EXPECT_EQ(s1.center_name, "EARTH");
  EXPECT_EQ(s1.ref_frame, "EME2000");
  EXPECT_EQ(s1.time_system, "UTC");
  EXPECT_EQ(s1.start_time, "2024-07-20T12:00:00.000");
  EXPECT_EQ(s1.useable_start_time, "2024-07-20T12:10:00.000");
  EXPECT_EQ(s1.useable_stop_time, "2024-07-20T12:50:00.000");
  EXPECT_EQ(s1.stop_time, "2024-07-20T13:00:00.000");
  EXPECT_EQ(s1.ref_frame_epoch, "");
  EXPECT_EQ(s1.interpolation, "HERMITE");
  EXPECT_EQ(s1.interpolation_degree, std::optional<int>(7));
  EXPECT_EQ(s1.comments, std::vector<std::string>{"Segment 1: coast before the maneuver"});
  EXPECT_EQ(
      s1.data_comments,
      (std::vector<std::string>{
          "This ephemeris was produced for the parser test only. Its accuracy", "is not stated."}));
  ASSERT_EQ(s1.states.size(), 3u);
  ExpectSameState(s1.states[0], {"2024-07-20T12:00:00.000", -361234.567, 120345.678, 45678.9012,
                                 -0.123456, -0.987654, -0.345678});
  ExpectSameState(s1.states[2], {"2024-07-20T13:00:00.000", -361679.012, 116789.012, 44434.5678,
                                 -0.124122, -0.988370, -0.346124});

  ASSERT_EQ(s1.covariances.size(), 3u);
  const OemCovariance& c1 = s1.covariances[0];
  EXPECT_EQ(c1.epoch, "2024-07-20T12:00:00.000");
  EXPECT_EQ(c1.ref_frame, "EME2000");
  EXPECT_EQ(c1.comment, "Navigation solutions at the start and the end of the segment");
  const std::array<double, 21> c1_lower = {
      2.5e-01,                                                    // row 1
      1.2e-02,  3.6e-01,                                          // row 2
      -7.5e-03, -2.1e-02, 4.9e-01,                                // row 3
      1.1e-06,  2.2e-06,  -3.3e-06, 4.0e-09,                      // row 4
      -4.4e-06, 5.5e-06,  6.6e-06,  1.0e-10,  9.0e-09,            // row 5
      7.7e-06,  -8.8e-06, 9.9e-06,  -2.0e-10, 3.0e-10, 1.6e-08};  // row 6
  for (std::size_t k = 0; k < 21; ++k) EXPECT_TRUE(SameBits(c1.lower[k], c1_lower[k])) << k;

  // Second matrix: 21 values in a non-standard layout (7 a line), no frame, no comment.
  const OemCovariance& c2 = s1.covariances[1];
  EXPECT_EQ(c2.epoch, "2024-07-20T12:30:00.000");
  EXPECT_EQ(c2.ref_frame, "");
  EXPECT_EQ(c2.comment, "");
  for (std::size_t k = 0; k < 21; ++k) EXPECT_EQ(c2.lower[k], static_cast<double>(k + 1)) << k;

  const OemCovariance& c3 = s1.covariances[2];
  EXPECT_EQ(c3.epoch, "2024-07-20T13:00:00.000");
  EXPECT_EQ(c3.ref_frame, "RTN");
  EXPECT_EQ(c3.comment, "Propagated, in the radial-transverse-normal frame");
  const Eigen::Matrix<double, 6, 6> m3 = UnpackLowerTriangle(c3.lower);
  Eigen::Matrix<double, 6, 6> expected3 = Eigen::Matrix<double, 6, 6>::Zero();
  expected3.diagonal() << 1.0, 1.0, 1.0, 1e-6, 1e-6, 1e-6;
  EXPECT_EQ(m3, expected3);

  const OemSegment& s2 = oem.segments[1];
  EXPECT_EQ(s2.comments,
            std::vector<std::string>{"Segment 2: after the maneuver, with accelerations"});
  EXPECT_EQ(s2.stop_time, "2024-202T13:30:00Z");
  EXPECT_TRUE(s2.data_comments.empty());
  EXPECT_TRUE(s2.covariances.empty());
  ASSERT_EQ(s2.states.size(), 2u);
  OemEpochState last{
      "2024-202T13:30:00Z", -361904.012, 115007.012, 43804.5678, -0.125, -0.99, -0.35};
  last.acceleration = std::array<double, 3>{1.0e-6, -2.0e-6, 3.0e-7};
  ExpectSameState(s2.states[1], last);

  // What was parsed can be written and parsed again without change.
  ExpectSameMessage(ParseOemKvn(WriteOemKvn(oem)), oem);
}

TEST(OemTest, ToleratesCrLfTabsAndLeadingBlankLines) {
  const std::string text =
      "\r\n\r\nCCSDS_OEM_VERS=1.0\r\n"
      "CREATION_DATE=2024-01-01T00:00:00\r\n"
      "ORIGINATOR=\tX Y\t\r\n"
      "META_START\r\n"
      "OBJECT_NAME=A\r\nOBJECT_ID=B\r\nCENTER_NAME=EARTH\r\nREF_FRAME=GCRF\r\n"
      "TIME_SYSTEM=TDB\r\nSTART_TIME=2024-01-01T00:00:00\r\nSTOP_TIME=2024-01-01T00:00:00\r\n"
      "META_STOP\r\n"
      "2024-01-01T00:00:00\t1.5\t-2\t3e3\t+4.0\t5.\t.5";  // no final line end
  const Oem oem = ParseOemKvn(text);
  EXPECT_EQ(oem.originator, "X Y");
  ASSERT_EQ(oem.segments.size(), 1u);
  ASSERT_EQ(oem.segments[0].states.size(), 1u);
  ExpectSameState(oem.segments[0].states[0],
                  {"2024-01-01T00:00:00", 1.5, -2.0, 3000.0, 4.0, 5.0, 0.5});
}

// ---------------------------------------------------------------------------------------
// Parser errors. The message (or the empty string if nothing was thrown).
std::string ParseError(const std::string& text) {
  try {
    ParseOemKvn(text);
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "";
}

// Lines 1-4.
const std::string kHeader =
    "CCSDS_OEM_VERS = 2.0\n"
    "CREATION_DATE = 2024-03-01T12:00:00\n"
    "ORIGINATOR = TEST\n"
    "\n";
// Lines 5-12 after kHeader (META_START ... STOP_TIME, no META_STOP).
const std::string kMetaOpen =
    "META_START\n"
    "OBJECT_NAME = X\n"
    "OBJECT_ID = 2024-999A\n"
    "CENTER_NAME = EARTH\n"
    "REF_FRAME = EME2000\n"
    "TIME_SYSTEM = TDB\n"
    "START_TIME = 2024-01-01T00:00:00\n"
    "STOP_TIME = 2024-01-01T00:01:00\n";
// Lines 13-15: META_STOP and two states.
const std::string kMetaStopAndStates =
    "META_STOP\n"
    "2024-01-01T00:00:00 1 2 3 4 5 6\n"
    "2024-01-01T00:01:00 1 2 3 4 5 6\n";
// Lines 16-17; then six rows of the identity (lines 18-23) and COVARIANCE_STOP (line 24).
const std::string kCovarianceOpen =
    "COVARIANCE_START\n"
    "EPOCH = 2024-01-01T00:00:00\n";
const std::string kIdentityRows = "1\n0 1\n0 0 1\n0 0 0 1\n0 0 0 0 1\n0 0 0 0 0 1\n";

#define EXPECT_PARSE_ERROR(text, line, fragment)                                            \
  do {                                                                                      \
    const std::string message = ParseError(text);                                           \
    EXPECT_NE(message.find("OEM line " #line ": "), std::string::npos)                      \
        << "message: '" << message << "'";                                                  \
    EXPECT_NE(message.find(fragment), std::string::npos) << "message: '" << message << "'"; \
  } while (false)

TEST(OemParseErrorTest, TheValidBaseParses) {
  // The pieces below assemble a valid message; each error test breaks one thing.
  const Oem oem = ParseOemKvn(kHeader + kMetaOpen + kMetaStopAndStates + kCovarianceOpen +
                              kIdentityRows + "COVARIANCE_STOP\n");
  ASSERT_EQ(oem.segments.size(), 1u);
  EXPECT_EQ(oem.segments[0].states.size(), 2u);
  ASSERT_EQ(oem.segments[0].covariances.size(), 1u);
  EXPECT_EQ(UnpackLowerTriangle(oem.segments[0].covariances[0].lower),
            (Eigen::Matrix<double, 6, 6>::Identity()));
}

TEST(OemParseErrorTest, MissingMetaStop) {
  // A data line at line 13 where META_STOP should be.
  EXPECT_PARSE_ERROR(kHeader + kMetaOpen + "2024-01-01T00:00:00 1 2 3 4 5 6\n", 13,
                     "missing META_STOP (META_START at line 5)");
  // A second META_START at line 13.
  EXPECT_PARSE_ERROR(kHeader + kMetaOpen + "META_START\n", 13, "missing META_STOP");
  // End of message inside the metadata: reported at the last non-blank line, 12.
  EXPECT_PARSE_ERROR(kHeader + kMetaOpen + "\n\n", 12, "missing META_STOP");
}

TEST(OemParseErrorTest, WrongNumberOfNumbersOnADataLine) {
  EXPECT_PARSE_ERROR(kHeader + kMetaOpen + "META_STOP\n2024-01-01T00:00:00 1 2 3 4 5\n", 14,
                     "has 5 numbers after the epoch, expected 6");
  EXPECT_PARSE_ERROR(kHeader + kMetaOpen +
                         "META_STOP\n\n2024-01-01T00:00:00 1 2 3 4 5 6\n"
                         "2024-01-01T00:01:00 1 2 3 4 5 6 7\n",
                     16, "has 7 numbers");
  EXPECT_PARSE_ERROR(kHeader + kMetaOpen + "META_STOP\n2024-01-01T00:00:00\n", 14, "has 0 numbers");
}

TEST(OemParseErrorTest, BadNumbersAndEpochs) {
  EXPECT_PARSE_ERROR(kHeader + kMetaOpen + "META_STOP\n2024-01-01T00:00:00 1 2 3 4 1.2.3 6\n", 14,
                     "'1.2.3' is not a finite number");
  EXPECT_PARSE_ERROR(kHeader + kMetaOpen + "META_STOP\n2024-01-01T00:00:00 1 2 nan 4 5 6\n", 14,
                     "'nan' is not a finite number");
  EXPECT_PARSE_ERROR(kHeader + kMetaOpen + "META_STOP\n2024-01-01T00:00:00 1 2 3 4 5 1e999\n", 14,
                     "'1e999' is not a finite number");
  EXPECT_PARSE_ERROR(kHeader + kMetaOpen + "META_STOP\n2024-13-01T00:00:00 1 2 3 4 5 6\n", 14,
                     "'2024-13-01T00:00:00' is not a 502.0 epoch");
  EXPECT_PARSE_ERROR(kHeader + kMetaOpen + "META_STOP\nX 1 2 3 4 5 6\n", 14,
                     "'X' is not a 502.0 epoch");
}

TEST(OemParseErrorTest, UnknownOrRepeatedKeywords) {
  EXPECT_PARSE_ERROR(kHeader + "META_START\nOBJECT_NAME = X\nORBIT_TYPE = HALO\n", 7,
                     "unknown metadata keyword ORBIT_TYPE");
  EXPECT_PARSE_ERROR(kHeader + "META_START\nOBJECT_NAME = X\nOBJECT_NAME = Y\n", 7,
                     "repeated keyword OBJECT_NAME");
  EXPECT_PARSE_ERROR("CCSDS_OEM_VERS = 2.0\nMESSAGE_ID = 12\n", 2,
                     "unknown header keyword MESSAGE_ID");
  EXPECT_PARSE_ERROR(kHeader + "META_START\nobject_name = X\n", 6, "malformed keyword");
  EXPECT_PARSE_ERROR(kHeader + "META_START\nOBJECT_NAME =\n", 6, "empty value for OBJECT_NAME");
}

TEST(OemParseErrorTest, MissingMandatoryItems) {
  // No OBJECT_ID: reported at META_STOP (line 12).
  EXPECT_PARSE_ERROR(kHeader +
                         "META_START\nOBJECT_NAME = X\nCENTER_NAME = EARTH\nREF_FRAME = GCRF\n"
                         "TIME_SYSTEM = TDB\nSTART_TIME = 2024-01-01T00:00:00\n"
                         "STOP_TIME = 2024-01-01T00:00:00\nMETA_STOP\n",
                     12, "has no OBJECT_ID");
  EXPECT_PARSE_ERROR("CCSDS_OEM_VERS = 2.0\nCREATION_DATE = 2024-01-01T00:00:00\nMETA_START\n", 3,
                     "header has no ORIGINATOR");
  // A segment without ephemeris lines, followed by another segment (line 14).
  EXPECT_PARSE_ERROR(kHeader + kMetaOpen + "META_STOP\nMETA_START\n", 14,
                     "segment starting at line 5 has no ephemeris data lines");
  EXPECT_PARSE_ERROR(kHeader + kMetaOpen + "META_STOP\n", 13, "has no ephemeris data lines");
  EXPECT_PARSE_ERROR(kHeader, 3, "no segment");
}

TEST(OemParseErrorTest, VersionLine) {
  EXPECT_PARSE_ERROR("\n\nCREATION_DATE = 2024-01-01T00:00:00\n", 3,
                     "the first line must be 'CCSDS_OEM_VERS = 2.0'");
  EXPECT_PARSE_ERROR("CCSDS_OEM_VERS = 3.0\n", 1, "unsupported CCSDS_OEM_VERS '3.0'");
  EXPECT_PARSE_ERROR("", 1, "empty message");
}

TEST(OemParseErrorTest, CommentBetweenDataLines) {
  EXPECT_PARSE_ERROR(
      kHeader + kMetaOpen + "META_STOP\n2024-01-01T00:00:00 1 2 3 4 5 6\nCOMMENT late\n", 15,
      "COMMENT between ephemeris data lines");
}

TEST(OemParseErrorTest, CovarianceWithTooFewOrTooManyValues) {
  // 20 values: row 6 (line 23) has 5; detected at COVARIANCE_STOP, line 24.
  EXPECT_PARSE_ERROR(kHeader + kMetaOpen + kMetaStopAndStates + kCovarianceOpen +
                         "1\n0 1\n0 0 1\n0 0 0 1\n0 0 0 0 1\n0 0 0 0 0\nCOVARIANCE_STOP\n",
                     24, "covariance matrix (EPOCH at line 17) has 20 values, expected 21");
  // 20 values followed by the next EPOCH (line 24).
  EXPECT_PARSE_ERROR(kHeader + kMetaOpen + kMetaStopAndStates + kCovarianceOpen +
                         "1\n0 1\n0 0 1\n0 0 0 1\n0 0 0 0 1\n0 0 0 0 0\n"
                         "EPOCH = 2024-01-01T00:01:00\n",
                     24, "has 20 values");
  // 22 values: the 22nd is on line 23.
  EXPECT_PARSE_ERROR(kHeader + kMetaOpen + kMetaStopAndStates + kCovarianceOpen +
                         "1\n0 1\n0 0 1\n0 0 0 1\n0 0 0 0 1\n0 0 0 0 0 1 0\nCOVARIANCE_STOP\n",
                     23, "has more than 21 values");
}

TEST(OemParseErrorTest, CovarianceSectionStructure) {
  // Values before any EPOCH (line 17).
  EXPECT_PARSE_ERROR(kHeader + kMetaOpen + kMetaStopAndStates + "COVARIANCE_START\n1\n", 17,
                     "covariance values before any EPOCH");
  // End of message inside the section: last line is 23.
  EXPECT_PARSE_ERROR(kHeader + kMetaOpen + kMetaStopAndStates + kCovarianceOpen + kIdentityRows, 23,
                     "missing COVARIANCE_STOP (COVARIANCE_START at line 16)");
  // META_START inside the section (line 24).
  EXPECT_PARSE_ERROR(
      kHeader + kMetaOpen + kMetaStopAndStates + kCovarianceOpen + kIdentityRows + "META_START\n",
      24, "missing COVARIANCE_STOP");
  EXPECT_PARSE_ERROR(
      kHeader + kMetaOpen + kMetaStopAndStates + kCovarianceOpen + "COV_FRAME = RTN\n", 18,
      "unknown covariance keyword COV_FRAME");
  EXPECT_PARSE_ERROR(
      kHeader + kMetaOpen + kMetaStopAndStates + kCovarianceOpen + "1\n" + "COV_REF_FRAME = RTN\n",
      19, "COV_REF_FRAME must follow a covariance EPOCH");
  EXPECT_PARSE_ERROR(
      kHeader + kMetaOpen + kMetaStopAndStates + kCovarianceOpen + "1 0\n" + "COMMENT here\n", 19,
      "has 2 values");
  EXPECT_PARSE_ERROR(kHeader + kMetaOpen + kMetaStopAndStates + kCovarianceOpen + kIdentityRows +
                         "COMMENT dangling\nCOVARIANCE_STOP\n",
                     25, "COMMENT lines at the end of the covariance section");
  // A data line after COVARIANCE_STOP (line 25).
  EXPECT_PARSE_ERROR(kHeader + kMetaOpen + kMetaStopAndStates + kCovarianceOpen + kIdentityRows +
                         "COVARIANCE_STOP\n2024-01-01T00:02:00 1 2 3 4 5 6\n",
                     25, "expected META_START or the end of the message");
}

TEST(OemParseErrorTest, LineNumbersCountCrLfOnce) {
  // Line 14 is the bad data line also with CR LF line ends.
  std::string text = kHeader + kMetaOpen + "META_STOP\n2024-01-01T00:00:00 1 2 3 4 5\n";
  std::string crlf;
  for (char c : text) crlf += c == '\n' ? std::string("\r\n") : std::string(1, c);
  EXPECT_PARSE_ERROR(crlf, 14, "has 5 numbers");
}

// ---------------------------------------------------------------------------------------
// Writer errors: std::invalid_argument naming the item.
std::string WriteError(const Oem& oem) {
  try {
    WriteOemKvn(oem);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

TEST(OemWriteErrorTest, RejectsWhatWouldNotBeAValidMessage) {
  const auto has = [](const std::string& message, const std::string& fragment) {
    return message.find(fragment) != std::string::npos;
  };
  {
    Oem oem = TinyMessage();
    oem.segments[0].states[1].vy = std::numeric_limits<double>::quiet_NaN();
    const std::string m = WriteError(oem);
    EXPECT_TRUE(has(m, "segment 1 (OBJECT_NAME 'TEST CRAFT')") && has(m, "state 2") &&
                has(m, "not finite"))
        << m;
  }
  {
    Oem oem = TinyMessage();
    oem.segments[0].covariances[0].lower[20] = std::numeric_limits<double>::infinity();
    EXPECT_TRUE(has(WriteError(oem), "element (6,6) is not finite")) << WriteError(oem);
  }
  {
    Oem oem = TinyMessage();
    oem.segments[0].object_id = "";
    EXPECT_TRUE(has(WriteError(oem), "OBJECT_ID is empty")) << WriteError(oem);
  }
  {
    Oem oem = TinyMessage();
    oem.segments[0].states[0].epoch = "1969-07-22 04:55:42";
    EXPECT_TRUE(has(WriteError(oem), "state 1 epoch '1969-07-22 04:55:42' is not a 502.0 epoch"))
        << WriteError(oem);
  }
  {
    Oem oem = TinyMessage();
    oem.creation_date = "today";
    EXPECT_TRUE(has(WriteError(oem), "header: CREATION_DATE 'today'")) << WriteError(oem);
  }
  {
    Oem oem = TinyMessage();
    oem.segments[0].states.clear();
    EXPECT_TRUE(has(WriteError(oem), "no states")) << WriteError(oem);
  }
  {
    Oem oem = TinyMessage();
    oem.segments.clear();
    EXPECT_TRUE(has(WriteError(oem), "no segments")) << WriteError(oem);
  }
  {
    Oem oem = TinyMessage();
    oem.segments[0].object_name = "TWO\nLINES";
    EXPECT_TRUE(has(WriteError(oem), "not printable ASCII")) << WriteError(oem);
  }
  {
    Oem oem = TinyMessage();
    oem.comments = {"\xcf\x83 (sigma) is not ASCII"};
    EXPECT_TRUE(has(WriteError(oem), "not printable ASCII")) << WriteError(oem);
  }
  {
    Oem oem = TinyMessage();
    oem.segments[0].center_name = " EARTH";
    EXPECT_TRUE(has(WriteError(oem), "leading or trailing blanks")) << WriteError(oem);
  }
  {
    Oem oem = TinyMessage();
    oem.segments[0].interpolation = "HERMITE";
    EXPECT_TRUE(has(WriteError(oem), "INTERPOLATION without INTERPOLATION_DEGREE"))
        << WriteError(oem);
  }
  {
    Oem oem = TinyMessage();
    oem.segments.push_back(oem.segments[0]);
    oem.segments[1].time_system = "UTC";
    EXPECT_TRUE(has(WriteError(oem),
                    "segment 2 (OBJECT_NAME 'TEST CRAFT'): TIME_SYSTEM 'UTC' "
                    "differs from segment 1's 'TDB'"))
        << WriteError(oem);
    oem.segments[1].time_system = "TDB";
    EXPECT_EQ(WriteError(oem), "");  // the same two segments with one time system are fine
  }
  {
    Oem oem = TinyMessage();
    oem.comments = {std::string(250, 'c')};  // "COMMENT " + 250 = 258 > 254
    EXPECT_TRUE(has(WriteError(oem), "line of 258 characters")) << WriteError(oem);
  }
}

// ---------------------------------------------------------------------------------------
TEST(OemEpochTest, AcceptsTheTwoFormatsOf502AndRejectsOthers) {
  for (const char* ok :
       {"2024-03-01T12:00:00", "2024-03-01T12:00:00.123456789", "2024-03-01T12:00:00Z",
        "2024-061T00:00:00.5Z", "2016-12-31T23:59:60", "1969-366T23:59:59"}) {
    EXPECT_TRUE(IsOemEpoch(ok)) << ok;
  }
  for (const char* bad :
       {"", "2024-03-01", "2024-03-01 12:00:00", "2024-3-1T12:00:00", "2024-13-01T00:00:00",
        "2024-00-10T00:00:00", "2024-01-32T00:00:00", "2024-367T00:00:00", "2024-000T00:00:00",
        "2024-01-01T24:00:00", "2024-01-01T00:60:00", "2024-01-01T00:00:61", "2024-01-01T00:00:00.",
        "2024-01-01T00:00:00+01:00", "24-01-01T00:00:00"}) {
    EXPECT_FALSE(IsOemEpoch(bad)) << bad;
  }
}

TEST(OemTest, PackAndUnpackLowerTriangleRowByRow) {
  Eigen::Matrix<double, 6, 6> m;
  for (int i = 0; i < 6; ++i) {
    for (int j = 0; j < 6; ++j) m(i, j) = i >= j ? 10.0 * (i + 1) + (j + 1) : -1.0;
  }
  // Order of 502.0 5.2.5.4: [1,1]; [2,1] [2,2]; ... row by row. The upper triangle (-1) is
  // not read.
  const std::array<double, 21> expected = {11, 21, 22, 31, 32, 33, 41, 42, 43, 44, 51,
                                           52, 53, 54, 55, 61, 62, 63, 64, 65, 66};
  EXPECT_EQ(PackLowerTriangle(m), expected);
  const Eigen::Matrix<double, 6, 6> u = UnpackLowerTriangle(expected);
  for (int i = 0; i < 6; ++i) {
    for (int j = 0; j < 6; ++j) {
      const int r = std::max(i, j) + 1;
      const int c = std::min(i, j) + 1;
      EXPECT_EQ(u(i, j), 10.0 * r + c) << i << "," << j;
    }
  }
}

}  // namespace
}  // namespace lincov::reports
