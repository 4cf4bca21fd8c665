#pragma once
// Point-mass gravity of a central body plus third bodies with their indirect terms, in the
// central body's inertial frame (GCRS for the Earth). For a third body B at r_B (from the
// central body) and the vehicle at r:
//   a = -mu_c r/|r|^3 + sum_B mu_B [ (r_B - r)/|r_B - r|^3 - r_B/|r_B|^3 ]
// and its gradient (3x3, 1/s^2), symmetric:
//   da/dr = -mu_c (I/|r|^3 - 3 r r^T/|r|^5) + sum_B mu_B (-I/d^3 + 3 d d^T/d^5),  d = r_B - r.
// The central body is the Earth (third bodies from the geocentric EphemerisTable) or any body
// whose third bodies come with positions of their own (BodyPositionSource: the Sun seen from
// Mars, models/mars_dynamics.h).
#include <array>
#include <memory>
#include <vector>

#include "models/ephemeris.h"
#include "models/types.h"

namespace lincov::models {

/// A third body's position relative to the central body (km, the central body's inertial axes)
/// at TDB seconds past J2000, for a central body other than the Earth, whose third bodies the
/// geocentric EphemerisTable does not give.
class BodyPositionSource {
 public:
  virtual ~BodyPositionSource() = default;
  virtual Vector3d Position(double t_tdb) const = 0;
};

struct ThirdBody {
  Body body;
  double gm;  ///< km^3/s^2
  /// Null: the body's geocentric position from the EphemerisTable (the Earth is the central
  /// body); else the body's position from this source (any central body).
  std::shared_ptr<const BodyPositionSource> position{};
  /// A constant error of the body's ephemeris position, km (central-body frame), added to the
  /// ephemeris wherever the body's position is used (the Monte Carlos' sampled truth; zero: none).
  Vector3d offset{Vector3d::Zero()};
};

/// The third bodies' positions at one time, in PointMassGravity::third_bodies() order: r (km,
/// from the central body) and r / |r|^3 (1/km^2, the indirect term's direction over distance).
/// Computed once per time (one ephemeris pass for the Moon and the Sun together) and shared by
/// every vehicle state evaluated at that time (PropagatePair: truth and estimate).
struct ThirdBodyPositions {
  static constexpr int kMax = 2;  ///< the Moon and the Sun (models::Body)
  std::array<Vector3d, kMax> r;
  std::array<Vector3d, kMax> indirect;
  int count{0};
};

class PointMassGravity {
 public:
  /// gm_central: km^3/s^2. ephemeris may be null only when every third body has a position
  /// source of its own (none: two-body).
  PointMassGravity(double gm_central, std::vector<ThirdBody> third_bodies,
                   std::shared_ptr<const EphemerisTable> ephemeris);

  /// Earth, Moon and Sun (DESIGN.md constants) over the ephemeris span.
  static PointMassGravity EarthMoonSun(std::shared_ptr<const EphemerisTable> ephemeris);
  /// Earth alone (two-body), for tests and the entry phase.
  static PointMassGravity EarthOnly();

  /// Acceleration, km/s^2, at TDB seconds t and position r (km, central-body frame).
  Vector3d Acceleration(double t, const Vector3d& r) const;
  /// Acceleration and its gradient da/dr (1/s^2) together (one ephemeris evaluation).
  void AccelerationAndGradient(double t, const Vector3d& r, Vector3d* a, Matrix3d* gradient) const;

  /// The third bodies at t (see ThirdBodyPositions).
  ThirdBodyPositions BodiesAt(double t) const;
  /// As above with the bodies at the state's time given: the same bits as the (t, r) forms.
  Vector3d Acceleration(const ThirdBodyPositions& bodies, const Vector3d& r) const;
  void AccelerationAndGradient(const ThirdBodyPositions& bodies, const Vector3d& r, Vector3d* a,
                               Matrix3d* gradient) const;

  double gm_central() const { return gm_central_; }
  const std::vector<ThirdBody>& third_bodies() const { return third_bodies_; }
  const EphemerisTable* ephemeris() const { return ephemeris_.get(); }

 private:
  double gm_central_;
  std::vector<ThirdBody> third_bodies_;
  std::shared_ptr<const EphemerisTable> ephemeris_;
  bool moon_then_sun_{false};  ///< third_bodies_ is {Moon, Sun}: one EphemerisTable::Positions
  bool has_offset_{false};     ///< some third body has a nonzero ThirdBody::offset
};

}  // namespace lincov::models
