#include "transition/parking_orbit.h"

#include <cmath>

namespace lincov::transition {

Matrix3d MoonOrbitFrame(const models::BodyState& moon) {
  const Vector3d h = moon.r.cross(moon.v).normalized();
  const Vector3d e1 = moon.r.normalized();
  Matrix3d frame;
  frame << e1, h.cross(e1), h;
  return frame;
}

ParkingBurn BurnOnParkingOrbit(const Matrix3d& frame, double radius_km, double theta,
                               double speed_kms) {
  const Vector3d e1 = frame.col(0);
  const Vector3d e2 = frame.col(1);
  const double c = std::cos(theta);
  const double s = std::sin(theta);
  const Vector3d radial = c * e1 + s * e2;
  const Vector3d along = -s * e1 + c * e2;
  ParkingBurn out;
  out.x << radius_km * radial, speed_kms * along;
  out.d_theta << radius_km * along, -speed_kms * radial;
  out.d_speed << Vector3d::Zero(), along;
  return out;
}

}  // namespace lincov::transition
