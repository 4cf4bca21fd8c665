#include "models/earth_rotation.h"

#include <erfa.h>

#include <Eigen/Geometry>
#include <cmath>

#include "models/constants.h"
#include "models/time_scales.h"

namespace lincov::models {
namespace {
constexpr int kWgs84 = 1;  // ERFA reference ellipsoid identifier for WGS84 (eraEform)
}  // namespace

LandingSite LandingSite::FromGeodetic(double latitude_rad, double longitude_rad) {
  LandingSite s;
  s.geodetic_latitude_rad = latitude_rad;
  s.east_longitude_rad = longitude_rad;
  double xyz[3];
  eraGd2gc(kWgs84, longitude_rad, latitude_rad, 0.0, xyz);
  s.unit_itrs = Vector3d(xyz[0], xyz[1], xyz[2]).normalized();
  s.geocentric_latitude_rad = std::asin(s.unit_itrs.z());
  return s;
}

EarthRotation::EarthRotation(double t_ref_tdb) : t_ref_(t_ref_tdb) {
  const JulianDate tt = TdbSecondsToJd(t_ref_tdb);      // TT ~ TDB for the slowly varying NPB
  const JulianDate ut1 = TdbSecondsToUtcJd(t_ref_tdb);  // UT1 ~ UTC
  double rnpb[3][3];
  // The CIO-based GCRS -> CIRS matrix: the Earth rotation angle is measured from the CIO, so it
  // pairs with this matrix. (The equinox-based eraPnm06a pairs with GAST instead; with the ERA it
  // misplaced the Greenwich meridian by the equation of the origins, 0.39 deg in 1969.)
  eraC2i06a(tt.jd1, tt.jd2, rnpb);
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) npb_(i, j) = rnpb[i][j];
  era_ref_ = eraEra00(ut1.jd1, ut1.jd2);
  pole_ = npb_.transpose() * Vector3d::UnitZ();
}

Matrix3d EarthRotation::ItrsToGcrs(double t_tdb) const {
  const double era = era_ref_ + constants::kEarthRotationRate * (t_tdb - t_ref_);
  // Earth-fixed -> true-of-date: rotate by +ERA about z.
  const Matrix3d r3 = Eigen::AngleAxisd(era, Vector3d::UnitZ()).toRotationMatrix();
  return npb_.transpose() * r3;
}

Vector3d EarthRotation::RotationRate(const Vector3d& u_gcrs) const {
  return constants::kEarthRotationRate * pole_.cross(u_gcrs);
}

}  // namespace lincov::models
