#include "models/mars_dynamics.h"

#include <cmath>
#include <stdexcept>
#include <string>

#include "models/constants.h"
#include "models/ephemeris.h"

namespace lincov::models {
namespace {
/// ERFA planet number of Mars (eraPlan94).
constexpr int kErfaMars = 4;
/// Half-step of the central difference that gives the table's node velocities, s: truncation
/// |r'''| h^2 / 6 ~ |r_s| n^3 h^2 / 6 ~ 2e-10 km/s, rounding 1e-16 |r_s| / (2 h) ~ 2e-10 km/s.
/// (eraPlan94's own velocity is not the derivative of its position series: the two differ by
/// ~2e-3 km/s, 1e-4 relative, which put ~5 km errors into a Hermite fit on its velocities.)
constexpr double kNodeVelocityHalfStepS = 60.0;
}  // namespace

SunFromMarsState SunFromMarsErfa(double t_tdb) {
  const BodyState mars = PlanetHeliocentricErfa(kErfaMars, t_tdb);
  return {-mars.r, -mars.v};
}

SunFromMarsTable::SunFromMarsTable(double t_begin, double t_end, double step_s)
    : t_begin_(t_begin), t_end_(t_end), step_s_(step_s) {
  if (!(t_end > t_begin) || !(step_s > 0.0)) {
    throw std::invalid_argument("SunFromMarsTable: empty span or step");
  }
  const auto n = static_cast<std::size_t>(std::ceil((t_end - t_begin) / step_s)) + 1;
  nodes_.reserve(n);
  for (std::size_t i = 0; i < n; ++i) {
    const double t = t_begin + step_s * static_cast<double>(i);
    const Vector3d plus = SunFromMarsErfa(t + kNodeVelocityHalfStepS).r;
    const Vector3d minus = SunFromMarsErfa(t - kNodeVelocityHalfStepS).r;
    nodes_.push_back({SunFromMarsErfa(t).r, (plus - minus) / (2.0 * kNodeVelocityHalfStepS)});
  }
}

Vector3d SunFromMarsTable::Position(double t) const {
  if (!(t >= t_begin_ && t <= t_end_)) {
    throw std::out_of_range("SunFromMarsTable: t = " + std::to_string(t) + " outside [" +
                            std::to_string(t_begin_) + ", " + std::to_string(t_end_) + "]");
  }
  const double u = (t - t_begin_) / step_s_;
  std::size_t i = static_cast<std::size_t>(std::floor(u));
  if (i + 1 >= nodes_.size()) i = nodes_.size() - 2;
  const double s = u - static_cast<double>(i);
  // Cubic Hermite basis on [0, 1]; velocities scaled by the step.
  const double h00 = (1 + 2 * s) * (1 - s) * (1 - s), h10 = s * (1 - s) * (1 - s);
  const double h01 = s * s * (3 - 2 * s), h11 = s * s * (s - 1);
  const SunFromMarsState& a = nodes_[i];
  const SunFromMarsState& b = nodes_[i + 1];
  return h00 * a.r + h10 * step_s_ * a.v + h01 * b.r + h11 * step_s_ * b.v;
}

PointMassGravity MarsApproachGravity(std::shared_ptr<const SunFromMarsTable> sun) {
  std::vector<ThirdBody> bodies;
  if (sun) bodies.push_back({Body::kSun, constants::kGmSun, std::move(sun)});
  return PointMassGravity(constants::kGmMars, std::move(bodies), nullptr);
}

}  // namespace lincov::models
