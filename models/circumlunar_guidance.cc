#include "models/circumlunar_guidance.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "models/constants.h"
#include "models/kepler.h"

namespace lincov::models {
namespace {

namespace c = lincov::constants;

// Perilune / perigee search windows of step 1 (the flight reaches perilune < 3 days after TLI
// and perigee < 3.5 days after the flyby).
constexpr double kPeriluneSearchS = 4.0 * 86400.0;
constexpr double kPerigeeSearchS = 5.0 * 86400.0;
// Step 2a of sec. 5 is a contraction with factor 1/16: 20 iterations reach 16^-20 ~ 1e-24.
constexpr int kSiteIterations = 20;
constexpr double kSiteTolerance = 1e-14;  // rad

double Mu(CentralBody body) { return body == CentralBody::kEarth ? c::kGmEarth : c::kGmMoon; }

Vector6d Relative(const GuidanceDynamics& dyn, CentralBody body, double t, const Vector6d& x) {
  if (body == CentralBody::kEarth) return x;
  const BodyState m = dyn.moon(t);
  Vector6d s;
  s.head<3>() = x.head<3>() - m.r;
  s.tail<3>() = x.tail<3>() - m.v;
  return s;
}

// Angle in [0, 2 pi) from a to b about n.
double AngleAbout(const Vector3d& a, const Vector3d& b, const Vector3d& n) {
  double x = std::atan2(a.cross(b).dot(n.normalized()) / (a.norm() * b.norm()),
                        a.dot(b) / (a.norm() * b.norm()));
  if (x < 0.0) x += 2.0 * c::kPi;
  return x;
}

// Rotation of v about the unit axis k by angle a (Rodrigues): the seed's R_z(A) about the pole.
Vector3d RotateAbout(const Vector3d& v, const Vector3d& k, double a) {
  return v * std::cos(a) + k.cross(v) * std::sin(a) + k * k.dot(v) * (1.0 - std::cos(a));
}

// Unit normal of the transfer plane of r0 and r_p, oriented by the sense-of-motion normal n
// (n need not be perpendicular to r0: eta of step 2 is not).
Vector3d TransferNormal(const Vector3d& r0, const Vector3d& r_p, const Vector3d& n) {
  const Vector3d m = r0.cross(r_p);
  if (m.norm() < 1e-12 * r0.norm() * r_p.norm()) return n.normalized();
  return (m.dot(n) >= 0.0 ? 1.0 : -1.0) * m.normalized();
}

}  // namespace

Vector3d PericentreVector(const Vector6d& x, double mu) {
  const Vector3d r = x.head<3>();
  const Vector3d v = x.tail<3>();
  const double rn = r.norm();
  const double p = r.cross(v).squaredNorm() / mu;
  const double inv_a = 2.0 / rn - v.squaredNorm() / mu;
  const double e = std::sqrt(std::max(0.0, 1.0 - p * inv_a));
  const double cos_phi = std::clamp((p - rn) / (e * rn), -1.0, 1.0);
  // phi is the true anomaly of r: negative before pericentre (r.v < 0).
  const double sin_phi = std::copysign(std::sqrt(1.0 - cos_phi * cos_phi), r.dot(v));
  const double r_p = p / (1.0 + e);  // = a (1 - e), also for the hyperbola
  // Rotating r back by phi in the plane: (e + cos phi)/(1 + e) r - r_p r sin phi/sqrt(mu p) v.
  // (The memo prints "+": with phi the angle FROM pericentre the sign is negative; the test
  // checks the result against the eccentricity vector.)
  return (e + cos_phi) / (1.0 + e) * r - r_p * rn * sin_phi / std::sqrt(mu * p) * v;
}

CentralAngle CentralAngleAbout(const Vector3d& r0, const Vector3d& r, const Vector3d& n) {
  const Vector3d a = r0.normalized();
  const Vector3d b = r.normalized();
  return {a.dot(b), a.cross(b).dot(n.normalized())};
}

Vector3d RotateIntoPlane(const Vector3d& r0, const CentralAngle& theta, const Vector3d& eta,
                         double r_p) {
  const Vector3d u0 = r0.normalized();
  const Vector3d n = eta.normalized();
  const double s2 = 1.0 - std::pow(n.dot(u0), 2);
  const double beta = -theta.cos_theta / s2;
  const double along = std::sqrt(std::max(0.0, 1.0 + beta * theta.cos_theta));
  const Vector3d u_motion = n.cross(u0).normalized();
  return r_p * (std::copysign(along, theta.sin_theta) * u_motion + beta * n.cross(n.cross(u0)));
}

Vector3d PericentreConicVelocity(const Vector3d& r0, const Vector3d& r_p_vec, const Vector3d& n,
                                 double mu) {
  const CentralAngle th = CentralAngleAbout(r0, r_p_vec, TransferNormal(r0, r_p_vec, n));
  const double r0n = r0.norm();
  const double rp = r_p_vec.norm();
  const double p = r0n * rp * (1.0 - th.cos_theta) / (rp - r0n * th.cos_theta);
  return std::sqrt(mu * p) / th.sin_theta *
         (r_p_vec.normalized() / r0n - (1.0 / rp - (1.0 - th.cos_theta) / p) * r0.normalized());
}

Vector3d InsensitiveDirection(const Vector3d& r0, const Vector3d& r_p_vec, const Vector3d& n,
                              double /*mu*/) {
  const Vector3d m = TransferNormal(r0, r_p_vec, n);
  const CentralAngle th = CentralAngleAbout(r0, r_p_vec, m);
  const double r0n = r0.norm();
  const double rp = r_p_vec.norm();
  const double p = r0n * rp * (1.0 - th.cos_theta) / (rp - r0n * th.cos_theta);
  const Vector3d u_rp = r_p_vec.normalized();
  // Seed 000 sec. 4 step 4a.
  const Vector3d d = -std::pow(1.0 - th.cos_theta, 2) * u_rp +
                     th.sin_theta * (1.0 - th.cos_theta + p / rp) * u_rp.cross(m);
  return d.normalized();
}

Vector3d ConicCorrection(const Vector3d& r0, const Vector3d& r_p_vec, const Vector3d& n,
                         const Vector3d& r_p_obtained_vec, const Vector3d& n_obtained, double mu) {
  const Vector3d v_c = PericentreConicVelocity(r0, r_p_vec, n, mu);
  const Vector3d v_c_obt = PericentreConicVelocity(r0, r_p_obtained_vec, n_obtained, mu);
  const Vector3d u_d = InsensitiveDirection(r0, r_p_vec, n, mu);
  const Vector3d diff = v_c - v_c_obt;
  return diff - diff.dot(u_d) * u_d;
}

Vector3d PositionGuidance(double t, const Vector6d& x_hat, double t_target,
                          const Vector3d& r_target_body, CentralBody body,
                          const GuidanceDynamics& dyn) {
  // 1. Integrate the estimate to the given time.
  const Vector6d x_f = dyn.propagate(t, x_hat, t_target);
  const Vector6d s0 = Relative(dyn, body, t, x_hat);
  const Vector6d s_f = Relative(dyn, body, t_target, x_f);
  // 3. Conic velocities (Lambert about the body, in the sense of the present motion).
  const Vector3d normal = s0.head<3>().cross(s0.tail<3>());
  const double mu = Mu(body);
  const double tof = t_target - t;
  const Vector3d v_obtained = dyn.lambert_v1(s0.head<3>(), s_f.head<3>(), tof, mu, normal);
  const Vector3d v_desired = dyn.lambert_v1(s0.head<3>(), r_target_body, tof, mu, normal);
  // 4. Difference.
  return v_desired - v_obtained;
}

Vector3d PeriluneGuidance(double t, const Vector6d& x_hat, double r_p, const Vector3d& eta,
                          const GuidanceDynamics& dyn) {
  // 1. Integrate to perilune (first (r - r_M).(v - v_M) sign change), the conic there.
  const auto rel_rv = [&dyn](double tt, const Vector6d& x) {
    const Vector6d s = Relative(dyn, CentralBody::kMoon, tt, x);
    return s.head<3>().dot(s.tail<3>());
  };
  const auto p = dyn.find_event(t, x_hat, t + kPeriluneSearchS, rel_rv);
  if (!p) throw std::runtime_error("perilune guidance: no perilune within 4 days");
  const Vector6d s_p = Relative(dyn, CentralBody::kMoon, p->t, p->x);
  const Vector3d r0 = Relative(dyn, CentralBody::kMoon, t, x_hat).head<3>();
  const Vector3d rp_obt = PericentreVector(s_p, c::kGmMoon);
  const Vector3d n_obt = s_p.head<3>().cross(s_p.tail<3>()).normalized();
  const CentralAngle theta = CentralAngleAbout(r0, rp_obt, n_obt);
  // 2. Into the desired plane at the desired radius, same central angle.
  const Vector3d rp_des = RotateIntoPlane(r0, theta, eta, r_p);
  // 3-4. Conic velocities and their difference less the insensitive component.
  return ConicCorrection(r0, rp_des, eta, rp_obt, n_obt, c::kGmMoon);
}

Vector3d PerigeeGuidance(double t, const Vector6d& x_hat, const PerigeeTarget& target,
                         PerigeeVariant variant, const GuidanceDynamics& dyn,
                         PerigeeGuidanceDetail* detail) {
  // 1a. Integrate to perigee (geocentric r.v sign change), the conic there.
  const auto rv = [](double, const Vector6d& x) { return x.head<3>().dot(x.tail<3>()); };
  const auto event = dyn.find_event(t, x_hat, t + kPerigeeSearchS, rv);
  if (!event) throw std::runtime_error("perigee guidance: no perigee within 5 days");
  const double t_event = event->t;
  const Vector6d& x_near = event->x;
  const Vector3d r0 = x_hat.head<3>();
  const double r0n = r0.norm();
  const Vector3d rp_obt = PericentreVector(x_near, c::kGmEarth);
  const double rp_obt_n = rp_obt.norm();
  const Vector3d h = x_near.head<3>().cross(x_near.tail<3>()).normalized();
  const CentralAngle theta = CentralAngleAbout(r0, rp_obt, h);
  double theta_angle = std::atan2(theta.sin_theta, theta.cos_theta);
  if (theta_angle < 0.0) theta_angle += 2.0 * c::kPi;

  // 1b. Time of arrival at perigee: T_p = T + sqrt(a^3/mu)(E - e sin E) with E the eccentric
  // anomaly of r (the memo's E = acos((1 - r/a)/e), signed and well conditioned near perigee
  // through e sin E = r.v / sqrt(mu a), e cos E = 1 - r/a; E < 0 before perigee gives T_p > T).
  const OsculatingConic conic = OsculatingConic::FromState(x_near, c::kGmEarth);
  const double rn = x_near.head<3>().norm();
  const double big_e =
      std::atan2(x_near.head<3>().dot(x_near.tail<3>()) / std::sqrt(c::kGmEarth * conic.a),
                 1.0 - rn / conic.a);
  double t_p =
      t_event - std::sqrt(std::pow(conic.a, 3) / c::kGmEarth) * (big_e - conic.e * std::sin(big_e));
  if (variant != PerigeeVariant::kOriginal) {
    t_p += target.time_coefficient * r0n * (target.r_p - rp_obt_n);  // sec. 7
  }

  // 2a. Site rotation A and the angle alpha from perigee to r_L, by iteration.
  double alpha = target.alpha0;
  double A = 0.0;
  Vector3d u_l = target.u_l0;
  int it = 0;
  for (; it < kSiteIterations; ++it) {
    const double A_new = target.earth_rate * (t_p - target.t_p0) +
                         (alpha - target.alpha0) / target.reentry_speed_ratio;
    u_l = RotateAbout(target.u_l0, target.pole, A_new);
    const double psi = AngleAbout(r0, u_l, h);  // angle (r0, r_L) in the sense of motion
    alpha = psi - theta_angle;
    const bool done = std::abs(A_new - A) < kSiteTolerance;
    A = A_new;
    if (done) break;
  }
  const double psi = AngleAbout(r0, u_l, h);
  const Vector3d eta = (psi < c::kPi ? 1.0 : -1.0) * r0.cross(u_l).normalized();

  // 2b (improved): r_p3, the obtained perigee carried into the plane of r0 and r'_L.
  Vector3d rp_used_obt = rp_obt;
  Vector3d n_used_obt = h;
  if (variant == PerigeeVariant::kImproved) {
    const Vector3d r_l_obt = rp_obt * std::cos(alpha) + h.cross(rp_obt) * std::sin(alpha);
    Vector3d eta_p = r0.cross(r_l_obt).normalized();
    if (eta_p.dot(h) < 0.0) eta_p = -eta_p;
    rp_used_obt = RotateIntoPlane(r0, theta, eta_p, rp_obt_n);
    n_used_obt = eta_p;
  }
  // 2c. Desired perigee r_p4 in the plane eta (step 2 of perilune guidance).
  const Vector3d rp_des = RotateIntoPlane(r0, theta, eta, target.r_p);
  if (detail != nullptr) {
    detail->t_p = t_p;
    detail->A = A;
    detail->alpha = alpha;
    detail->iterations = it;
    detail->eta = eta;
    detail->r_p_obtained = rp_obt_n;
  }
  // 3-4.
  return ConicCorrection(r0, rp_des, eta, rp_used_obt, n_used_obt, c::kGmEarth);
}

}  // namespace lincov::models
