#include "models/time_scales.h"

#include <erfa.h>

#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "models/constants.h"

namespace lincov::models {
namespace {

constexpr int kFirstValidYear = 1900;  // eraEpv00 / eraMoon98 fitted for 1900-2100
constexpr int kLastValidYear = 2100;

// TDB-TT at the geocentre (eraDtdb with zero observer coordinates), seconds.
double TdbMinusTt(double tt1, double tt2) { return eraDtdb(tt1, tt2, 0.0, 0.0, 0.0, 0.0); }

}  // namespace

double UtcJdToTdbSeconds(const JulianDate& utc) {
  double tai1 = 0, tai2 = 0, tt1 = 0, tt2 = 0;
  if (eraUtctai(utc.jd1, utc.jd2, &tai1, &tai2) != 0 && !(utc.Sum() < 2441317.5)) {
    // status +1 is "dubious year" (pre-1960 or far future), which is acceptable here; -1 is not.
  }
  eraTaitt(tai1, tai2, &tt1, &tt2);
  const double days = (tt1 - constants::kJ2000Jd) + tt2;
  const double tt_seconds = days * constants::kSecondsPerDay;
  return tt_seconds + TdbMinusTt(tt1, tt2);
}

double UtcIsoToTdbSeconds(const std::string& iso_utc) {
  int year = 0, month = 0, day = 0, hour = 0, minute = 0;
  double second = 0.0;
  char tail = 0;
  const int n = std::sscanf(iso_utc.c_str(), "%4d-%2d-%2dT%2d:%2d:%lf%c", &year, &month, &day,
                            &hour, &minute, &second, &tail);
  if (n != 6) {
    throw std::invalid_argument("expected an ISO 8601 UTC epoch YYYY-MM-DDTHH:MM:SS, found '" +
                                iso_utc + "'");
  }
  if (year < kFirstValidYear || year > kLastValidYear) {
    throw std::invalid_argument("epoch year " + std::to_string(year) +
                                " is outside ERFA's ephemeris validity (1900-2100)");
  }
  double d1 = 0, d2 = 0;
  const int status = eraDtf2d("UTC", year, month, day, hour, minute, second, &d1, &d2);
  if (status < 0) {
    throw std::invalid_argument("impossible calendar date or time '" + iso_utc + "'");
  }
  return UtcJdToTdbSeconds({d1, d2});
}

JulianDate TdbSecondsToJd(double t_tdb) {
  return {constants::kJ2000Jd, t_tdb / constants::kSecondsPerDay};
}

JulianDate TdbSecondsToUtcJd(double t_tdb) {
  // TDB -> TT (TDB-TT is a ~1.7 ms periodic term: evaluating it at TDB instead of TT errs by
  // far less than a nanosecond), TT -> TAI -> UTC.
  const JulianDate tdb = TdbSecondsToJd(t_tdb);
  const double dtr = TdbMinusTt(tdb.jd1, tdb.jd2);
  const double tt2 = tdb.jd2 - dtr / constants::kSecondsPerDay;
  double tai1 = 0, tai2 = 0, utc1 = 0, utc2 = 0;
  eraTttai(tdb.jd1, tt2, &tai1, &tai2);
  eraTaiutc(tai1, tai2, &utc1, &utc2);
  return {utc1, utc2};
}

std::string TdbSecondsToIso(double t_tdb, const std::string& scale, int decimals) {
  constexpr int kMaxDecimals = 9;
  if (decimals < 0 || decimals > kMaxDecimals) {
    throw std::invalid_argument("TdbSecondsToIso: decimals must be 0..9");
  }
  int ihmsf[4] = {0, 0, 0, 0};
  int year = 0, month = 0, day = 0;
  JulianDate jd = scale == "TDB" ? TdbSecondsToJd(t_tdb) : TdbSecondsToUtcJd(t_tdb);
  const char* erfa_scale = scale == "TDB" ? "TDB" : "UTC";
  if (eraD2dtf(erfa_scale, decimals, jd.jd1, jd.jd2, &year, &month, &day, ihmsf) < 0) {
    throw std::invalid_argument("time outside the calendar range");
  }
  char buffer[64];
  if (decimals == 0) {
    std::snprintf(buffer, sizeof(buffer), "%04d-%02d-%02dT%02d:%02d:%02d", year, month, day,
                  ihmsf[0], ihmsf[1], ihmsf[2]);
  } else {
    std::snprintf(buffer, sizeof(buffer), "%04d-%02d-%02dT%02d:%02d:%02d.%0*d", year, month, day,
                  ihmsf[0], ihmsf[1], ihmsf[2], decimals, ihmsf[3]);
  }
  return buffer;
}

}  // namespace lincov::models
