#pragma once
// Test oracle: low-precision geocentric Moon and Sun, written from the printed series of Meeus,
// *Astronomical Algorithms* (2nd ed., 1998), ch. 25 (Sun, "low accuracy", ~0.01 deg) and ch. 47
// (Moon, the ELP-2000/82 truncation of Table 47.A/B, here cut further to the terms above
// ~2e-3 deg in longitude, ~1e-3 deg in latitude and ~2 km in distance), referred to the mean
// ecliptic and equinox of date, then rotated to the J2000 mean equator and equinox (GCRS to
// 0.02 arcsec) by the mean obliquity of date and the IAU 1976 precession (Lieske 1977, Meeus
// eq. 21.3). No code is shared with models/ephemeris (which calls ERFA): a frame mix-up there
// (ecliptic for equatorial, mean-of-date for J2000, swapped axes) moves a direction by degrees.
//
// Accuracy against ERFA (measured by ephemeris_test over 1965-1971): Sun 24 arcsec in direction
// and 6e-5 au in distance (the low-accuracy formula ignores the Earth's motion about the
// Earth-Moon barycentre and the planets); Moon 47 arcsec and 23 km (the truncation).
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>

namespace lincov::testing {

namespace meeus {

inline constexpr double kPi = 3.14159265358979323846;
inline constexpr double kDeg = kPi / 180.0;
inline constexpr double kArcsec = kDeg / 3600.0;
inline constexpr double kJulianCenturyS = 36525.0 * 86400.0;
inline constexpr double kAuKm = 149597870.700;  // IAU 2012 B2

/// Julian centuries TT (= TDB to 2 ms) since J2000.0 from TDB seconds past J2000.0.
inline double Centuries(double t_tdb) { return t_tdb / kJulianCenturyS; }

/// IAU 1976 precession matrix P from the J2000 mean equator and equinox to the mean equator and
/// equinox of date, r_date = P r_J2000 (Meeus eq. 21.3, angles in arcsec):
/// P = R3(-z) R2(theta) R3(-zeta) with R_i(a) the passive (frame) rotation, i.e. the active
/// rotation by -a.
inline Eigen::Matrix3d PrecessionFromJ2000(double T) {
  const double zeta = (2306.2181 * T + 0.30188 * T * T + 0.017998 * T * T * T) * kArcsec;
  const double z = (2306.2181 * T + 1.09468 * T * T + 0.018203 * T * T * T) * kArcsec;
  const double theta = (2004.3109 * T - 0.42665 * T * T - 0.041833 * T * T * T) * kArcsec;
  return (Eigen::AngleAxisd(z, Eigen::Vector3d::UnitZ()) *
          Eigen::AngleAxisd(-theta, Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(zeta, Eigen::Vector3d::UnitZ()))
      .toRotationMatrix();
}

/// Mean obliquity of the ecliptic of date, rad (Meeus eq. 22.2, IAU 1976).
inline double MeanObliquity(double T) {
  return (84381.448 - 46.8150 * T - 0.00059 * T * T + 0.001813 * T * T * T) * kArcsec;
}

/// Unit vector from ecliptic-of-date longitude/latitude (rad), in J2000 equatorial axes:
/// equatorial of date = R1(-eps) ecliptic, then P^T.
inline Eigen::Vector3d EclipticOfDateToJ2000(double lon, double lat, double T) {
  const Eigen::Vector3d ecl(std::cos(lat) * std::cos(lon), std::cos(lat) * std::sin(lon),
                            std::sin(lat));
  const Eigen::Vector3d eq_date =
      Eigen::AngleAxisd(MeanObliquity(T), Eigen::Vector3d::UnitX()) * ecl;
  return PrecessionFromJ2000(T).transpose() * eq_date;
}

}  // namespace meeus

/// Geocentric geometric Sun, km, J2000 equatorial (Meeus ch. 25, low accuracy).
inline Eigen::Vector3d LowPrecisionSun(double t_tdb) {
  using namespace meeus;
  const double T = Centuries(t_tdb);
  const double l0 = (280.46646 + 36000.76983 * T + 0.0003032 * T * T) * kDeg;
  const double m = (357.52911 + 35999.05029 * T - 0.0001537 * T * T) * kDeg;
  const double e = 0.016708634 - 0.000042037 * T - 0.0000001267 * T * T;
  const double c = ((1.914602 - 0.004817 * T - 0.000014 * T * T) * std::sin(m) +
                    (0.019993 - 0.000101 * T) * std::sin(2 * m) + 0.000289 * std::sin(3 * m)) *
                   kDeg;
  const double lon = l0 + c;  // true geometric longitude, mean equinox of date
  const double nu = m + c;
  const double r_au = 1.000001018 * (1 - e * e) / (1 + e * std::cos(nu));
  return r_au * kAuKm * EclipticOfDateToJ2000(lon, 0.0, T);
}

/// Geocentric Moon, km, J2000 equatorial (Meeus ch. 47, truncated).
inline Eigen::Vector3d LowPrecisionMoon(double t_tdb) {
  using namespace meeus;
  const double T = Centuries(t_tdb);
  const double lp = (218.3164477 + 481267.88123421 * T - 0.0015786 * T * T) * kDeg;
  const double d = (297.8501921 + 445267.1114034 * T - 0.0018819 * T * T) * kDeg;
  const double m = (357.5291092 + 35999.0502909 * T - 0.0001536 * T * T) * kDeg;
  const double mp = (134.9633964 + 477198.8675055 * T + 0.0087414 * T * T) * kDeg;
  const double f = (93.2720950 + 483202.0175233 * T - 0.0036539 * T * T) * kDeg;
  const double a1 = (119.75 + 131.849 * T) * kDeg;
  const double a2 = (53.09 + 479264.290 * T) * kDeg;
  const double a3 = (313.45 + 481266.484 * T) * kDeg;
  const double ecc = 1.0 - 0.002516 * T - 0.0000074 * T * T;
  // Table 47.A: D, M, M', F, sum_l (1e-6 deg, sine), sum_r (1e-3 km, cosine).
  struct LrTerm {
    int d, m, mp, f;
    double l, r;
  };
  static constexpr LrTerm kLr[] = {
      {0, 0, 1, 0, 6288774, -20905355}, {2, 0, -1, 0, 1274027, -3699111},
      {2, 0, 0, 0, 658314, -2955968},   {0, 0, 2, 0, 213618, -569925},
      {0, 1, 0, 0, -185116, 48888},     {0, 0, 0, 2, -114332, -3149},
      {2, 0, -2, 0, 58793, 246158},     {2, -1, -1, 0, 57066, -152138},
      {2, 0, 1, 0, 53322, -170733},     {2, -1, 0, 0, 45758, -204586},
      {0, 1, -1, 0, -40923, -129620},   {1, 0, 0, 0, -34720, 108743},
      {0, 1, 1, 0, -30383, 104755},     {2, 0, 0, -2, 15327, 10321},
      {0, 0, 1, 2, -12528, 0},          {0, 0, 1, -2, 10980, 79661},
      {4, 0, -1, 0, 10675, -34782},     {0, 0, 3, 0, 10034, -23210},
      {4, 0, -2, 0, 8548, -21636},      {2, 1, -1, 0, -7888, 24208},
      {2, 1, 0, 0, -6766, 30824},       {1, 0, -1, 0, -5163, -8379},
      {1, 1, 0, 0, 4987, -16675},       {2, -1, 1, 0, 4036, -12831},
      {2, 0, 2, 0, 3994, -10445},       {4, 0, 0, 0, 3861, -11650},
      {2, 0, -3, 0, 3665, 14403},       {0, 1, -2, 0, -2689, -7003},
      {2, -1, -2, 0, 2390, 10056},      {1, 0, 1, 0, -2348, 6322},
      {2, -2, 0, 0, 2236, -9884},       {0, 1, 2, 0, -2120, 5751},
  };
  // Table 47.B: D, M, M', F, sum_b (1e-6 deg, sine).
  struct BTerm {
    int d, m, mp, f;
    double b;
  };
  static constexpr BTerm kB[] = {
      {0, 0, 0, 1, 5128122}, {0, 0, 1, 1, 280602},  {0, 0, 1, -1, 277693}, {2, 0, 0, -1, 173237},
      {2, 0, -1, 1, 55413},  {2, 0, -1, -1, 46271}, {2, 0, 0, 1, 32573},   {0, 0, 2, 1, 17198},
      {2, 0, 1, -1, 9266},   {0, 0, 2, -1, 8822},   {2, -1, 0, -1, 8216},  {2, 0, -2, -1, 4324},
      {2, 0, 1, 1, 4200},    {2, 1, 0, -1, -3359},  {2, -1, -1, 1, 2463},  {2, -1, 0, 1, 2211},
      {2, -1, -1, -1, 2065}, {0, 1, -1, -1, -1870}, {4, 0, -1, -1, 1828},  {0, 1, 0, 1, -1794},
      {0, 0, 0, 3, -1749},   {0, 1, -1, 1, -1565},  {1, 0, 0, 1, -1491},   {0, 1, 1, 1, -1475},
      {0, 1, 1, -1, -1410},  {0, 1, 0, -1, -1344},  {1, 0, 0, -1, -1335},  {0, 0, 3, 1, 1107},
  };
  // Terms with M are multiplied by E (E^2 for 2M): the decreasing eccentricity of the Earth orbit.
  const auto e_factor = [ecc](int mm) {
    return mm == 0 ? 1.0 : (std::abs(mm) == 1 ? ecc : ecc * ecc);
  };
  double sl = 0.0, sr = 0.0, sb = 0.0;
  for (const LrTerm& t : kLr) {
    const double arg = t.d * d + t.m * m + t.mp * mp + t.f * f;
    sl += e_factor(t.m) * t.l * std::sin(arg);
    sr += e_factor(t.m) * t.r * std::cos(arg);
  }
  for (const BTerm& t : kB) {
    sb += e_factor(t.m) * t.b * std::sin(t.d * d + t.m * m + t.mp * mp + t.f * f);
  }
  // Additive terms (Venus, Jupiter, the Earth's flattening).
  sl += 3958 * std::sin(a1) + 1962 * std::sin(lp - f) + 318 * std::sin(a2);
  sb += -2235 * std::sin(lp) + 382 * std::sin(a3) + 175 * std::sin(a1 - f) +
        175 * std::sin(a1 + f) + 127 * std::sin(lp - mp) - 115 * std::sin(lp + mp);
  const double lon = lp + sl * 1e-6 * kDeg;
  const double lat = sb * 1e-6 * kDeg;
  const double dist_km = 385000.56 + sr * 1e-3;
  return dist_km * EclipticOfDateToJ2000(lon, lat, T);
}

}  // namespace lincov::testing
