#include "models/mars_dynamics.h"

#include <array>
#include <boost/numeric/odeint.hpp>
#include <cmath>
#include <stdexcept>
#include <string>

#include "models/constants.h"
#include "models/ephemeris.h"

namespace lincov::models {
namespace {
/// ERFA planet number of Mars (eraPlan94).
constexpr int kErfaMars = 4;
/// First trial step of the integration, s (the controller adapts it at once).
constexpr double kInitialStepS = 60.0;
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

Vector3d ThirdBodyAcceleration(const Vector3d& r, const Vector3d& r_body, double gm) {
  const Vector3d d = r_body - r;
  const double dn = d.norm(), bn = r_body.norm();
  return gm * (d / (dn * dn * dn) - r_body / (bn * bn * bn));
}

MarsApproachDynamics::MarsApproachDynamics(double mu_mars,
                                           std::shared_ptr<const SunFromMarsTable> sun)
    : mu_(mu_mars), sun_(std::move(sun)) {}

Vector3d MarsApproachDynamics::Acceleration(double t, const Vector3d& r) const {
  const double rn = r.norm();
  Vector3d a = -mu_ / (rn * rn * rn) * r;
  if (sun_) a += ThirdBodyAcceleration(r, sun_->Position(t), constants::kGmSun);
  return a;
}

Vector6d MarsApproachDynamics::Propagate(double t0, const Vector6d& x0, double t1, double rel_tol,
                                         double abs_tol) const {
  namespace odeint = boost::numeric::odeint;
  using State = std::array<double, 6>;
  State x;
  Eigen::Map<Vector6d>(x.data()) = x0;
  if (t1 == t0) return x0;
  auto system = [this](const State& s, State& ds, double t) {
    const Vector3d a = Acceleration(t, Eigen::Map<const Vector3d>(s.data()));
    for (int i = 0; i < 3; ++i) {
      ds[i] = s[3 + i];
      ds[3 + i] = a(i);
    }
  };
  const double dt0 = (t1 > t0 ? 1.0 : -1.0) * std::min(kInitialStepS, std::abs(t1 - t0));
  odeint::integrate_adaptive(
      odeint::make_controlled(abs_tol, rel_tol, odeint::runge_kutta_fehlberg78<State>()), system, x,
      t0, t1, dt0);
  const Vector6d out = Eigen::Map<Vector6d>(x.data());
  if (!out.allFinite()) {
    throw std::runtime_error("MarsApproachDynamics: non-finite state at t = " + std::to_string(t1));
  }
  return out;
}

}  // namespace lincov::models
