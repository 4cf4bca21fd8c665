#pragma once
// Geocentric ephemerides of the Moon and the Sun in GCRS (km, km/s), from ERFA:
// eraMoon98 (Moon, GCRS) and eraEpv00 (Earth heliocentric, BCRS axes; Sun = -Earth).
// The direct series are expensive (tens of microseconds a call) and sit in the integrator's
// inner loop, so EphemerisTable fits piecewise Chebyshev polynomials to them once over a span
// and evaluates those (tests/models/ephemeris_test.cc measures the fit error).
#include <array>
#include <vector>

#include "models/types.h"

namespace lincov::models {

enum class Body { kMoon, kSun };

/// Position and velocity of a body, km and km/s, geocentric GCRS.
struct BodyState {
  Vector3d r;
  Vector3d v;
};

/// Direct ERFA evaluation at TDB seconds past J2000 (eraMoon98 takes TT; TT and TDB differ by
/// < 2 ms, i.e. < 2 m of lunar motion, far below the series' own accuracy of ~km).
BodyState MoonStateErfa(double t_tdb);
BodyState SunStateErfa(double t_tdb);
BodyState BodyStateErfa(Body body, double t_tdb);

/// Heliocentric state of a planet at TDB seconds past J2000, km and km/s, J2000 mean equator and
/// equinox axes (GCRS/BCRS axes to ERFA's accuracy). NOTE: heliocentric, unlike the geocentric
/// states above. planet in ERFA's numbering 1 Mercury ... 8 Neptune: 3 is the Earth itself from
/// eraEpv00 (eraPlan94's 3 is the Earth-Moon barycentre); the others are eraPlan94 (Simon et al.
/// 1994; Mars to ~1e-7 rad, i.e. a few tens of km, 1800-2050).
/// @throws std::invalid_argument for planet outside 1..8.
BodyState PlanetHeliocentricErfa(int planet, double t_tdb);

/// Piecewise Chebyshev interpolation of a body's geocentric position over [t_begin, t_end]
/// (TDB seconds). Velocity is the derivative of the same polynomial, so r and v stay
/// consistent. Queries outside the span throw std::out_of_range.
class ChebyshevEphemeris {
 public:
  /// segment_s: length of one polynomial piece, s; degree: polynomial degree of each piece.
  ChebyshevEphemeris(Body body, double t_begin, double t_end, double segment_s, int degree);

  Vector3d Position(double t_tdb) const;
  BodyState State(double t_tdb) const;
  double begin() const { return t_begin_; }
  double end() const { return t_end_; }

 private:
  friend class EphemerisTable;  // Positions: two bodies on one segment grid in one pass
  std::size_t SegmentIndex(double t, double* tau) const;
  const double* Segment(std::size_t s) const;  ///< the (degree + 1) x 3 coefficients of piece s
  Body body_;
  double t_begin_;
  double t_end_;
  double segment_s_;
  int degree_;
  /// Coefficients, contiguous and axis-interleaved: coeffs_[(segment * (degree + 1) + k) * 3 +
  /// axis]. Position runs the three axes' Clenshaw recurrences side by side (independent chains,
  /// the same operations per axis as one at a time, so the same bits): it sits in the integrator's
  /// inner loop (~50 % of a circumlunar Monte Carlo sample before, issue 15).
  std::vector<double> coeffs_;
};

/// The Moon and the Sun over one span, the object the dynamics query.
class EphemerisTable {
 public:
  /// Default fit: 0.5-day pieces of degree 14 (fit error below 1e-6 km for the Moon, see test).
  EphemerisTable(double t_begin, double t_end);
  Vector3d Position(Body body, double t_tdb) const;
  BodyState State(Body body, double t_tdb) const;
  /// The Moon's and the Sun's positions at t (km, GCRS) in one pass: one segment look-up (both
  /// fits share the piece grid) and the six Clenshaw recurrences side by side. The same
  /// operations per axis as Position, so the same bits (tested). The integrators' right-hand
  /// sides call this once per stage (issue 15: the two separate look-ups were ~45 % of a
  /// circumlunar Monte Carlo sample).
  void Positions(double t_tdb, Vector3d* moon, Vector3d* sun) const;
  double begin() const { return moon_.begin(); }
  double end() const { return moon_.end(); }

 private:
  ChebyshevEphemeris moon_;
  ChebyshevEphemeris sun_;
};

}  // namespace lincov::models
