#include "models/ephemeris.h"

#include <erfa.h>

#include <cmath>
#include <stdexcept>
#include <string>

#include "models/constants.h"
#include "models/time_scales.h"

namespace lincov::models {
namespace {

constexpr double kAuPerDayToKms = constants::kAuKm / constants::kSecondsPerDay;
constexpr double kDefaultSegmentDays = 0.5;
constexpr int kDefaultDegree = 14;

BodyState FromErfaPv(const double pv[2][3], double sign) {
  BodyState s;
  for (int i = 0; i < 3; ++i) {
    s.r(i) = sign * pv[0][i] * constants::kAuKm;
    s.v(i) = sign * pv[1][i] * kAuPerDayToKms;
  }
  return s;
}

// Clenshaw recurrences of kBodies bodies' three axes side by side (independent dependency
// chains) on the pieces c[b] (axis-interleaved, see coeffs_) at tau; out[b] = the positions. Per
// axis the operations are those of a lone recurrence, in the same order: the same bits.
template <int kBodies>
void ClenshawSideBySide(const std::array<const double*, kBodies>& c, int degree, double tau,
                        const std::array<Vector3d*, kBodies>& out) {
  constexpr int kChains = 3 * kBodies;
  double b1[kChains] = {}, b2[kChains] = {};
  for (int k = degree; k >= 1; --k) {
    for (int j = 0; j < kChains; ++j) {
      const double b0 = 2.0 * tau * b1[j] - b2[j] + c[j / 3][3 * k + j % 3];
      b2[j] = b1[j];
      b1[j] = b0;
    }
  }
  for (int j = 0; j < kChains; ++j) (*out[j / 3])(j % 3) = tau * b1[j] - b2[j] + c[j / 3][j % 3];
}

}  // namespace

BodyState MoonStateErfa(double t_tdb) {
  const JulianDate jd = TdbSecondsToJd(t_tdb);
  double pv[2][3];
  eraMoon98(jd.jd1, jd.jd2, pv);
  return FromErfaPv(pv, 1.0);
}

BodyState SunStateErfa(double t_tdb) {
  const JulianDate jd = TdbSecondsToJd(t_tdb);
  double pvh[2][3], pvb[2][3];
  eraEpv00(jd.jd1, jd.jd2, pvh, pvb);  // Earth w.r.t. the Sun: the Sun is at -pvh
  return FromErfaPv(pvh, -1.0);
}

BodyState BodyStateErfa(Body body, double t_tdb) {
  return body == Body::kMoon ? MoonStateErfa(t_tdb) : SunStateErfa(t_tdb);
}

BodyState PlanetHeliocentricErfa(int planet, double t_tdb) {
  constexpr int kFirstPlanet = 1, kLastPlanet = 8, kEarth = 3;
  if (planet < kFirstPlanet || planet > kLastPlanet) {
    throw std::invalid_argument("PlanetHeliocentricErfa: planet must be 1..8, found " +
                                std::to_string(planet));
  }
  const JulianDate jd = TdbSecondsToJd(t_tdb);
  double pv[2][3];
  if (planet == kEarth) {
    double pvb[2][3];
    eraEpv00(jd.jd1, jd.jd2, pv, pvb);
  } else {
    eraPlan94(jd.jd1, jd.jd2, planet, pv);  // status 1 (outside 1000-3000 AD) is not reachable
  }
  return FromErfaPv(pv, 1.0);
}

ChebyshevEphemeris::ChebyshevEphemeris(Body body, double t_begin, double t_end, double segment_s,
                                       int degree)
    : body_(body), t_begin_(t_begin), t_end_(t_end), segment_s_(segment_s), degree_(degree) {
  if (!(t_end > t_begin) || !(segment_s > 0.0) || degree < 2) {
    throw std::invalid_argument("ChebyshevEphemeris: empty span, segment or degree");
  }
  const auto segments = static_cast<std::size_t>(std::ceil((t_end - t_begin) / segment_s));
  const int n = degree + 1;
  coeffs_.assign(segments * static_cast<std::size_t>(n) * 3, 0.0);
  std::vector<Vector3d> values(n);
  for (std::size_t s = 0; s < segments; ++s) {
    const double a = t_begin + segment_s * static_cast<double>(s);
    const double mid = a + 0.5 * segment_s;
    const double half = 0.5 * segment_s;
    for (int j = 0; j < n; ++j) {
      const double x = std::cos(constants::kPi * (j + 0.5) / n);  // Chebyshev-Gauss nodes
      values[j] = BodyStateErfa(body_, mid + half * x).r;
    }
    double* c = &coeffs_[s * static_cast<std::size_t>(n) * 3];
    for (int axis = 0; axis < 3; ++axis) {
      for (int k = 0; k < n; ++k) {
        double sum = 0.0;
        for (int j = 0; j < n; ++j)
          sum += values[j](axis) * std::cos(k * constants::kPi * (j + 0.5) / n);
        c[3 * k + axis] = (k == 0 ? 1.0 : 2.0) * sum / n;
      }
    }
  }
}

std::size_t ChebyshevEphemeris::SegmentIndex(double t, double* tau) const {
  if (!(t >= t_begin_ && t <= t_end_)) {
    throw std::out_of_range("ephemeris queried at t = " + std::to_string(t) +
                            " s TDB, outside its span [" + std::to_string(t_begin_) + ", " +
                            std::to_string(t_end_) + "]");
  }
  auto s = static_cast<std::size_t>((t - t_begin_) / segment_s_);
  const std::size_t segments = coeffs_.size() / (static_cast<std::size_t>(degree_ + 1) * 3);
  if (s >= segments) s = segments - 1;
  const double mid = t_begin_ + segment_s_ * (static_cast<double>(s) + 0.5);
  *tau = (t - mid) / (0.5 * segment_s_);
  return s;
}

const double* ChebyshevEphemeris::Segment(std::size_t s) const {
  return &coeffs_[s * static_cast<std::size_t>(degree_ + 1) * 3];
}

Vector3d ChebyshevEphemeris::Position(double t_tdb) const {
  double tau = 0.0;
  const double* c = Segment(SegmentIndex(t_tdb, &tau));
  Vector3d r;
  ClenshawSideBySide<1>({c}, degree_, tau, {&r});
  return r;
}

BodyState ChebyshevEphemeris::State(double t_tdb) const {
  double tau = 0.0;
  const double* c = Segment(SegmentIndex(t_tdb, &tau));
  BodyState out;
  const double dtau_dt = 2.0 / segment_s_;
  for (int axis = 0; axis < 3; ++axis) {
    // T_k and T_k' by their recurrences (degree is small).
    double t_prev = 1.0, t_cur = tau, d_prev = 0.0, d_cur = 1.0;
    double value = c[axis] + c[3 + axis] * tau, deriv = c[3 + axis];
    for (int k = 2; k <= degree_; ++k) {
      const double t_next = 2.0 * tau * t_cur - t_prev;
      const double d_next = 2.0 * t_cur + 2.0 * tau * d_cur - d_prev;
      value += c[3 * k + axis] * t_next;
      deriv += c[3 * k + axis] * d_next;
      t_prev = t_cur;
      t_cur = t_next;
      d_prev = d_cur;
      d_cur = d_next;
    }
    out.r(axis) = value;
    out.v(axis) = deriv * dtau_dt;
  }
  return out;
}

EphemerisTable::EphemerisTable(double t_begin, double t_end)
    : moon_(Body::kMoon, t_begin, t_end, kDefaultSegmentDays * constants::kSecondsPerDay,
            kDefaultDegree),
      sun_(Body::kSun, t_begin, t_end, kDefaultSegmentDays * constants::kSecondsPerDay,
           kDefaultDegree) {}

void EphemerisTable::Positions(double t_tdb, Vector3d* moon, Vector3d* sun) const {
  // Both fits were built with the same span, piece length and degree (the constructor above):
  // one segment index and tau serve both.
  double tau = 0.0;
  const std::size_t s = moon_.SegmentIndex(t_tdb, &tau);
  ClenshawSideBySide<2>({moon_.Segment(s), sun_.Segment(s)}, moon_.degree_, tau, {moon, sun});
}

Vector3d EphemerisTable::Position(Body body, double t_tdb) const {
  return body == Body::kMoon ? moon_.Position(t_tdb) : sun_.Position(t_tdb);
}

BodyState EphemerisTable::State(Body body, double t_tdb) const {
  return body == Body::kMoon ? moon_.State(t_tdb) : sun_.State(t_tdb);
}

}  // namespace lincov::models
