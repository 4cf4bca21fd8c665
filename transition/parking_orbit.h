#pragma once
// The circular parking orbit the references depart from (TEI from the Moon, TLI from the Earth):
// both targetings place the burn at position angle theta in the Moon's orbital plane, measured
// from the Earth->Moon direction, with the burn tangential, so the departure state and its
// derivatives in theta and speed are one construction in the Moon's orbital frame.
#include "models/ephemeris.h"
#include "models/types.h"

namespace lincov::transition {

/// The Moon's orbital frame at a Moon state (GCRS), columns: e1 = r / |r| (Earth->Moon),
/// e2 = h x e1, h = (r x v) / |r x v| (the orbit normal). 3x3, orthonormal, unitless.
Matrix3d MoonOrbitFrame(const models::BodyState& moon);

/// The state right after a tangential burn on a circular parking orbit of radius `radius_km` in
/// the frame's (e1, e2) plane, relative to the orbit's centre (km, km/s):
///   x = [R (cos theta e1 + sin theta e2);  v (-sin theta e1 + cos theta e2)],
/// and its derivatives d x / d theta (km/rad, km/s/rad) and d x / d v (0; s per s).
struct ParkingBurn {
  Vector6d x;
  Vector6d d_theta;
  Vector6d d_speed;
};
ParkingBurn BurnOnParkingOrbit(const Matrix3d& frame, double radius_km, double theta,
                               double speed_kms);

}  // namespace lincov::transition
