#pragma once
// Time scales. Inside lincov a time is TDB seconds past J2000.0 (JD 2451545.0 TDB); configs give
// a UTC calendar epoch. Conversions go through ERFA (eraDtf2d, eraUtctai, eraTaitt, eraDtdb).
#include <string>

namespace lincov::models {

/// A two-part Julian date (ERFA convention: jd1 + jd2, the sum being the date).
struct JulianDate {
  double jd1{0.0};
  double jd2{0.0};
  double Sum() const { return jd1 + jd2; }
};

/// Parses "YYYY-MM-DDTHH:MM:SS[.fff]" (UTC) and returns TDB seconds past J2000.
/// Throws std::invalid_argument with the offending text on a malformed or impossible date,
/// or on a year outside 1900..2100 (the range where ERFA's ephemerides eraMoon98/eraEpv00 are
/// valid to their stated accuracy).
double UtcIsoToTdbSeconds(const std::string& iso_utc);

/// UTC Julian date -> TDB seconds past J2000 (via TAI, TT; TDB-TT from eraDtdb at the geocentre).
double UtcJdToTdbSeconds(const JulianDate& utc);

/// TDB seconds past J2000 -> two-part TDB Julian date (jd1 = J2000, jd2 = days since).
JulianDate TdbSecondsToJd(double t_tdb);

/// TDB seconds past J2000 -> UTC Julian date (inverse of UtcJdToTdbSeconds, to ~1 us).
JulianDate TdbSecondsToUtcJd(double t_tdb);

/// TDB seconds past J2000 -> "YYYY-MM-DDTHH:MM:SS.fff" in the named scale ("UTC" or "TDB"),
/// with `decimals` digits of the second (0..9).
std::string TdbSecondsToIso(double t_tdb, const std::string& scale = "UTC", int decimals = 3);

}  // namespace lincov::models
