#include "models/time_scales.h"

#include <gtest/gtest.h>

#include <stdexcept>

namespace lincov::models {
namespace {

// Oracle: J2000.0 is 2000-01-01T12:00:00 TT = 11:58:55.816 UTC (TT-TAI = 32.184 s, TAI-UTC = 32 s
// in 2000; IERS Bulletin C). TDB-TT at J2000 is about -0.1 ms... below 2 ms in any case, which
// bounds the tolerance.
TEST(TimeScales, J2000InUtcIsNearZeroTdbSeconds) {
  const double t = UtcIsoToTdbSeconds("2000-01-01T11:58:55.816");
  EXPECT_NEAR(t, 0.0, 2e-3);
}

// Oracle: before 1972 UTC drifted against TAI; the USNO tai-utc table gives, from 1968-02-01,
// TAI-UTC = 4.2131700 s + (MJD - 39126) x 0.002592 s, i.e. 7.5776 s on 1969-07-22 (MJD 40424).
// TT-UTC = TAI-UTC + 32.184 s. Tolerance 2 ms: TDB-TT is below 1.7 ms.
TEST(TimeScales, Apollo11EraOffsetMatchesUsnoTable) {
  const double t_utc_days = (2440424.5 - 2451545.0);  // 1969-07-22T00:00 UTC as JD
  const double t = UtcIsoToTdbSeconds("1969-07-22T00:00:00");
  const double tt_minus_utc = t - t_utc_days * 86400.0;
  const double tai_minus_utc = 4.2131700 + (40424.0 - 39126.0) * 0.002592;
  EXPECT_NEAR(tt_minus_utc, 32.184 + tai_minus_utc, 2e-3);
}

TEST(TimeScales, RoundTripThroughIso) {
  const double t = UtcIsoToTdbSeconds("1969-07-22T04:55:42.500");
  EXPECT_EQ(TdbSecondsToIso(t, "UTC"), "1969-07-22T04:55:42.500");
}

TEST(TimeScales, RejectsMalformedAndOutOfRange) {
  EXPECT_THROW(UtcIsoToTdbSeconds("1969-07-22"), std::invalid_argument);
  EXPECT_THROW(UtcIsoToTdbSeconds("1969-13-22T00:00:00"), std::invalid_argument);
  EXPECT_THROW(UtcIsoToTdbSeconds("1850-01-01T00:00:00"), std::invalid_argument);
}

}  // namespace
}  // namespace lincov::models
