#include "models/gravity.h"

#include <cmath>
#include <stdexcept>

#include "models/constants.h"

namespace lincov::models {

PointMassGravity::PointMassGravity(double gm_central, std::vector<ThirdBody> third_bodies,
                                   std::shared_ptr<const EphemerisTable> ephemeris)
    : gm_central_(gm_central),
      third_bodies_(std::move(third_bodies)),
      ephemeris_(std::move(ephemeris)) {
  for (const ThirdBody& b : third_bodies_) {
    if (!b.position && !ephemeris_) {
      throw std::invalid_argument(
          "PointMassGravity: a third body without a position source needs an ephemeris");
    }
  }
  if (third_bodies_.size() > static_cast<std::size_t>(ThirdBodyPositions::kMax)) {
    throw std::invalid_argument("PointMassGravity: at most the Moon and the Sun as third bodies");
  }
  moon_then_sun_ = third_bodies_.size() == 2 && third_bodies_[0].body == Body::kMoon &&
                   third_bodies_[1].body == Body::kSun && !third_bodies_[0].position &&
                   !third_bodies_[1].position;
  for (const ThirdBody& b : third_bodies_) has_offset_ = has_offset_ || !b.offset.isZero(0.0);
}

PointMassGravity PointMassGravity::EarthMoonSun(std::shared_ptr<const EphemerisTable> ephemeris) {
  return PointMassGravity(constants::kGmEarth,
                          {{Body::kMoon, constants::kGmMoon}, {Body::kSun, constants::kGmSun}},
                          std::move(ephemeris));
}

PointMassGravity PointMassGravity::EarthOnly() {
  return PointMassGravity(constants::kGmEarth, {}, nullptr);
}

ThirdBodyPositions PointMassGravity::BodiesAt(double t) const {
  ThirdBodyPositions b;
  b.count = static_cast<int>(third_bodies_.size());
  if (moon_then_sun_) {
    ephemeris_->Positions(t, &b.r[0], &b.r[1]);
  } else {
    for (int i = 0; i < b.count; ++i) {
      const ThirdBody& body = third_bodies_[i];
      b.r[i] = body.position ? body.position->Position(t) : ephemeris_->Position(body.body, t);
    }
  }
  if (has_offset_) {
    for (int i = 0; i < b.count; ++i) b.r[i] += third_bodies_[i].offset;
  }
  for (int i = 0; i < b.count; ++i) {
    const double rb2 = b.r[i].squaredNorm();
    b.indirect[i] = b.r[i] / (rb2 * std::sqrt(rb2));
  }
  return b;
}

Vector3d PointMassGravity::Acceleration(double t, const Vector3d& r) const {
  return Acceleration(BodiesAt(t), r);
}

void PointMassGravity::AccelerationAndGradient(double t, const Vector3d& r, Vector3d* a,
                                               Matrix3d* gradient) const {
  AccelerationAndGradient(BodiesAt(t), r, a, gradient);
}

Vector3d PointMassGravity::Acceleration(const ThirdBodyPositions& bodies, const Vector3d& r) const {
  const double r2 = r.squaredNorm();
  Vector3d a = -gm_central_ / (r2 * std::sqrt(r2)) * r;
  for (int i = 0; i < bodies.count; ++i) {
    const Vector3d d = bodies.r[i] - r;
    const double d2 = d.squaredNorm();
    a += third_bodies_[i].gm * (d / (d2 * std::sqrt(d2)) - bodies.indirect[i]);
  }
  return a;
}

void PointMassGravity::AccelerationAndGradient(const ThirdBodyPositions& bodies, const Vector3d& r,
                                               Vector3d* a, Matrix3d* gradient) const {
  const double r2 = r.squaredNorm();
  const double r3 = r2 * std::sqrt(r2);
  *a = -gm_central_ / r3 * r;
  *gradient = -gm_central_ / r3 * (Matrix3d::Identity() - 3.0 / r2 * r * r.transpose());
  for (int i = 0; i < bodies.count; ++i) {
    const Vector3d d = bodies.r[i] - r;
    const double d2 = d.squaredNorm();
    const double d3 = d2 * std::sqrt(d2);
    const double gm = third_bodies_[i].gm;
    *a += gm * (d / d3 - bodies.indirect[i]);
    *gradient += gm / d3 * (-Matrix3d::Identity() + 3.0 / d2 * d * d.transpose());
  }
}

}  // namespace lincov::models
