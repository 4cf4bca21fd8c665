#pragma once
// Mars-centred dynamics of the approach of seed 003 (Hamer & Johnson 1972; issue 9: "Dynamics:
// Mars two-body, with the Sun as a third body optional"). Frame: Mars-centred inertial, GCRS
// axes (J2000 mean equator and equinox); states [r; v] (6x1, km, km/s); time TDB seconds past
// J2000.
//
// With the Sun at r_s (from Mars) and the vehicle at r (from Mars), the acceleration in the
// (non-rotating, accelerated) Mars-centred frame is
//   a = -mu_M r/|r|^3 + mu_S [ (r_s - r)/|r_s - r|^3 - r_s/|r_s|^3 ],
// the second term in brackets being the indirect term (the Sun's pull on Mars itself).
// The Sun's position comes from ERFA: r_s = -(heliocentric Mars), eraPlan94. The acceleration
// and its gradient are models::PointMassGravity's (MarsApproachGravity below), the integration of
// the state and of its STM transition::Propagator's.
#include <memory>
#include <vector>

#include "models/gravity.h"
#include "models/types.h"

namespace lincov::models {

/// The Sun relative to Mars, km (3x1) and km/s, GCRS axes, directly from eraPlan94 (expensive:
/// tens of microseconds a call). NOTE: eraPlan94's velocity differs from the time derivative of
/// its position by ~1e-4 relative; SunFromMarsTable differentiates the positions instead.
struct SunFromMarsState {
  Vector3d r;
  Vector3d v;
};
SunFromMarsState SunFromMarsErfa(double t_tdb);

/// Cubic Hermite interpolation of SunFromMarsErfa on nodes every step_s over [t_begin, t_end]
/// (positions and their central-difference derivatives at the nodes). Queries outside the span
/// throw std::out_of_range. With the default step the interpolation error is ~ (h n)^4 |r_s| / 384
/// ~ 1e-5 km (n ~ 1.06e-7 rad/s, Mars' mean motion); the test measures it against ERFA.
class SunFromMarsTable : public BodyPositionSource {
 public:
  SunFromMarsTable(double t_begin, double t_end, double step_s);
  Vector3d Position(double t_tdb) const override;
  double begin() const { return t_begin_; }
  double end() const { return t_end_; }

 private:
  double t_begin_, t_end_, step_s_;
  std::vector<SunFromMarsState> nodes_;
};

/// The gravity of the approach: Mars point mass (constants::kGmMars), plus the Sun (kGmSun, with
/// the indirect term) at the table's positions when `sun` is given; null: two-body. Propagated
/// with transition::Propagator (state and variational STM).
PointMassGravity MarsApproachGravity(std::shared_ptr<const SunFromMarsTable> sun);

}  // namespace lincov::models
