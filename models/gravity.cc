#include "models/gravity.h"

#include <stdexcept>

#include "models/constants.h"

namespace lincov::models {

PointMassGravity::PointMassGravity(double gm_central, std::vector<ThirdBody> third_bodies,
                                   std::shared_ptr<const EphemerisTable> ephemeris)
    : gm_central_(gm_central),
      third_bodies_(std::move(third_bodies)),
      ephemeris_(std::move(ephemeris)) {
  if (!third_bodies_.empty() && !ephemeris_) {
    throw std::invalid_argument("PointMassGravity: third bodies need an ephemeris");
  }
}

PointMassGravity PointMassGravity::EarthMoonSun(std::shared_ptr<const EphemerisTable> ephemeris) {
  return PointMassGravity(constants::kGmEarth,
                          {{Body::kMoon, constants::kGmMoon}, {Body::kSun, constants::kGmSun}},
                          std::move(ephemeris));
}

PointMassGravity PointMassGravity::EarthOnly() {
  return PointMassGravity(constants::kGmEarth, {}, nullptr);
}

Vector3d PointMassGravity::Acceleration(double t, const Vector3d& r) const {
  const double r2 = r.squaredNorm();
  Vector3d a = -gm_central_ / (r2 * std::sqrt(r2)) * r;
  for (const ThirdBody& b : third_bodies_) {
    const Vector3d rb = ephemeris_->Position(b.body, t);
    const Vector3d d = rb - r;
    const double d2 = d.squaredNorm();
    const double rb2 = rb.squaredNorm();
    a += b.gm * (d / (d2 * std::sqrt(d2)) - rb / (rb2 * std::sqrt(rb2)));
  }
  return a;
}

void PointMassGravity::AccelerationAndGradient(double t, const Vector3d& r, Vector3d* a,
                                               Matrix3d* gradient) const {
  const double r2 = r.squaredNorm();
  const double r3 = r2 * std::sqrt(r2);
  *a = -gm_central_ / r3 * r;
  *gradient = -gm_central_ / r3 * (Matrix3d::Identity() - 3.0 / r2 * r * r.transpose());
  for (const ThirdBody& b : third_bodies_) {
    const Vector3d rb = ephemeris_->Position(b.body, t);
    const Vector3d d = rb - r;
    const double d2 = d.squaredNorm();
    const double d3 = d2 * std::sqrt(d2);
    const double rb2 = rb.squaredNorm();
    *a += b.gm * (d / d3 - rb / (rb2 * std::sqrt(rb2)));
    *gradient += b.gm / d3 * (-Matrix3d::Identity() + 3.0 / d2 * d * d.transpose());
  }
}

}  // namespace lincov::models
