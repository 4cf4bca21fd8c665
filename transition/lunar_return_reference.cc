#include "transition/lunar_return_reference.h"

#include <ceres/ceres.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <optional>
#include <stdexcept>
#include <vector>

#include "models/constants.h"
#include "models/kepler.h"
#include "models/landing.h"
#include "transition/parking_orbit.h"
#include "transition/shooting.h"
#include "transition/site_crossing.h"

namespace lincov::transition {
namespace {

namespace c = lincov::constants;

// Sphere of influence of the Moon (Laplace): a (m_Moon/m_Earth)^(2/5) with a the mean Earth-Moon
// distance 384,400 km: ~66,200 km. Only the patched-conic guess uses it.
double MoonSphereOfInfluenceKm() {
  constexpr double kMeanEarthMoonDistanceKm = 384400.0;
  return kMeanEarthMoonDistanceKm * std::pow(c::kGmMoon / c::kGmEarth, 0.4);
}

// Guess grid: TEI speeds relative to the Moon from just above escape speed at 110 km (2.30 km/s)
// to 3.2 km/s (v_inf ~ 2.2 km/s, far faster returns than any Apollo-type one).
constexpr double kGuessSpeedMin = 2.32;
constexpr double kGuessSpeedMax = 3.2;
constexpr int kGuessSpeedSteps = 44;
constexpr int kGuessThetaSteps = 180;
constexpr int kGuessRefineSteps = 20;
// Scales that make the guess residuals comparable: 1 h of flight time ~ 1000 km of perigee radius.
constexpr double kGuessTimeScaleS = 3600.0;
constexpr double kGuessRadiusScaleKm = 1000.0;
// Convergence criterion of the 4x4 solve: cost 0.5 sum r^2 below this (km^2), i.e. residuals
// below ~1.4e-3 km. The residuals carry the integration's step-sequence noise (local errors up to
// rel_tol x 4e5 km ~ 4e-7 km a step, amplified along the return; the set of steps changes with
// every change of u): measured 1e-4 to 2e-4 km rms on the entry-timing and range-angle residuals
// at phi 0.9-1.1 (lunar_return_reference_test, ResidualNoiseIsBelowTheConvergenceCriterion), a
// cost floor of up to ~3e-8. The criterion sits ~30 times above that floor, so a converged Newton
// iteration always meets it, and 1e4 times below what the analysis resolves (the acceptance asks
// for the perigee radius within 0.01 km and entry time within 1 s, i.e. ~11 km of radius).
constexpr double kConvergedCostKm2 = 1e-6;
// The final solve stops as soon as the cost is below this (residuals ~ 5 cm: at the noise, by
// luck), or at the first failed step once it is below kConvergedCostKm2: below that the steps
// only chase the noise (measured before this rule: after 2 Gauss-Newton steps to 7e-9 km^2, 12
// more iterations, 9 of them failed, to reach 8e-10).
constexpr double kStopCostKm2 = 1e-9;

// The guess stages (the 2x2 solves on the approach conic) stop here (residuals ~1 m): they only
// feed the epoch search and the final 4x4 solve's start, which removes what is left; below it
// their solves would only chase the integration's step-sequence noise (~1e-5 km).
constexpr double kGuessStopCostKm2 = 1e-6;
// A Jacobian column that moves no state (phi or the longitude, rad): 1.6e-5 rad moves the site
// by kTangentStepKm (0.1 km) at the Earth's surface.
constexpr double kTangentStepRad = kTangentStepKm / c::kRadiusEarth;
// Epoch step of the TEI state's time derivative (the Moon's motion), s: the Chebyshev ephemeris
// is smooth, so the central difference's truncation (dt^2/6 times the Moon's jerk, ~omega^3 a
// ~ 7e-12 km/s^3: ~4e-9 km/s) and rounding (ulp(4e5 km) / 2 dt ~ 5e-13 km/s) are far below the
// ~1 km/s derivative.
constexpr double kEpochDerivativeStepS = 60.0;
// The guess stages stop the full-dynamics integration this long before entry and continue on
// the Earth conic (6 h out the vehicle is ~70,000 km away, where the Moon's pull on the
// remaining arc moves perigee by km only; the final 4x4 solve removes that).
constexpr double kApproachLeadS = 6.0 * 3600.0;

struct Residuals {
  std::array<double, 4> r{};
  Vector6d entry_state;
  double entry_time{};
  double landing_time{};
};

// Residual 1, km: |v| (tau(x) - tau_entry), where tau is the time to periapsis on the osculating
// Earth conic of x and tau_entry its value at the inbound crossing of the entry radius. It is zero
// exactly when |r| = R_entry inbound, and, unlike |r| - R_entry, it has no second root on the
// outbound leg (tau decreases by one second per second along the flight).
double EntryTimingResidual(const Vector6d& x, double entry_radius_km) {
  const models::OsculatingConic conic = models::OsculatingConic::FromState(x, c::kGmEarth);
  // A trial conic whose periapsis lies above the entry radius has no crossing: clamp to the
  // periapsis (tau_entry = 0), which continues the residual continuously.
  const double cos_nu = std::clamp((conic.p / entry_radius_km - 1.0) / conic.e, -1.0, 1.0);
  const double nu = -std::acos(cos_nu);  // inbound: before periapsis
  const Vector3d p_hat = conic.e_vec.normalized();
  const Vector3d q_hat = conic.h.normalized().cross(p_hat);
  Vector6d at_entry;
  at_entry.head<3>() = entry_radius_km * (std::cos(nu) * p_hat + std::sin(nu) * q_hat);
  at_entry.tail<3>() =
      std::sqrt(c::kGmEarth / conic.p) * (-std::sin(nu) * p_hat + (conic.e + std::cos(nu)) * q_hat);
  const double dt =
      models::TimeToPeriapsis(x, c::kGmEarth) - models::TimeToPeriapsis(at_entry, c::kGmEarth);
  return x.tail<3>().norm() * dt;
}

class Shooter {
 public:
  Shooter(const LunarReturnSpec& spec, const LunarReturnDynamics& dyn)
      : spec_(spec),
        dyn_(dyn),
        jacobian_propagator_(dyn.propagator->gravity(), JacobianOptions(dyn)) {}

  // Geometry given: the fourth unknown is the site's east longitude and phi is the spec's.
  bool GeometryGiven() const { return spec_.entry_range_angle_rad.has_value(); }
  double Phi(const double* u) const {
    return GeometryGiven() ? *spec_.entry_range_angle_rad : u[3];
  }
  models::LandingSite Site(const double* u) const {
    return GeometryGiven()
               ? models::LandingSite::FromGeodetic(spec_.site.geodetic_latitude_rad, u[3])
               : spec_.site;
  }

  Vector6d Tei(const double* u) const {
    return TeiState(*dyn_.ephemeris, Epoch(u[0]), u[1], u[2], spec_.parking_radius_km);
  }
  double Epoch(double offset_h) const {
    return spec_.tei_epoch_guess_tdb + offset_h * c::kSecondsPerHour;
  }

  // Full residuals 1-4 at u. With `approach`, residuals 1-2 come from the osculating Earth conic
  // kApproachLeadS before entry instead (smooth and single-valued far from the solution; used to
  // build the guess), and the entry state is that conic's.
  Residuals Evaluate(const double* u, bool approach = false) const {
    const double t0 = Epoch(u[0]);
    return FromEnd(u, dyn_.propagator->Propagate(t0, Tei(u), EndTime(u, approach)), approach);
  }

  // Evaluate, and writes d r_i / d u_k (4 x 4, row-major; r in km, u in h, rad, km/s, rad) to
  // jacobian, by the chain rule through the propagated end state x_e = x(t_e; t0, x0(u)):
  //   d r / d u_k = dR/dx_e . dx_e/du_k + dR/du_k|x_e,
  //   dx_e/du_k = Phi(t_e, t0) dx0/du_k                           (k = 1, 2: theta, speed),
  //   dx_e/du_0 = 3600 [Phi (dx0/dt0 - f(t0, x0)) + f(t_e, x_e)]  (epoch: t0 and t_e both move),
  //   dx_e/du_3 = 0,
  // with Phi from the variational equations (transition/propagator, 42 ODEs) and f = [v; a(t, r)]
  // the dynamics. R (the residuals from the end state: conics, the site's direction) costs
  // microseconds, so its derivative along each column is a central difference of R alone along
  // (dx_e/du_k, e_k), with a step moving x_e by kTangentStepKm: one state + STM propagation per
  // Jacobian instead of two propagations per free unknown, and no integration noise in the
  // differences. The residuals come from the same propagation as Evaluate's (Ceres compares
  // costs from both).
  Residuals EvaluateWithJacobian(const double* u, bool approach, double* jacobian) const {
    const double t0 = Epoch(u[0]);
    const double t_e = EndTime(u, approach);
    const Vector6d x0 = Tei(u);
    const Vector6d x_e = dyn_.propagator->Propagate(t0, x0, t_e);
    const Residuals out = FromEnd(u, x_e, approach);
    const Matrix6d phi = jacobian_propagator_.PropagateWithStm(t0, x0, t_e).phi;
    std::array<Vector6d, 4> dx;  // dx_e/du_k
    const double dt = kEpochDerivativeStepS;
    const Vector6d dx0_dt0 = (TeiAt(t0 + dt, u[1], u[2]) - TeiAt(t0 - dt, u[1], u[2])) / (2.0 * dt);
    dx[0] = c::kSecondsPerHour * (phi * (dx0_dt0 - Dynamics(t0, x0)) + Dynamics(t_e, x_e));
    // TeiState's derivatives in theta and speed (the Moon's offset does not depend on them).
    const ParkingBurn burn =
        BurnOnParkingOrbit(MoonOrbitFrame(dyn_.ephemeris->State(models::Body::kMoon, t0)),
                           spec_.parking_radius_km, u[1], u[2]);
    dx[1] = phi * burn.d_theta;
    dx[2] = phi * burn.d_speed;
    dx[3].setZero();
    for (int k = 0; k < 4; ++k) {
      const double move = dx[k].head<3>().norm();
      const double h_k = move > 0.0 ? kTangentStepKm / move : kTangentStepRad;
      std::array<double, 4> up{u[0], u[1], u[2], u[3]};
      std::array<double, 4> um = up;
      up[k] += h_k;
      um[k] -= h_k;
      const Residuals rp = FromEnd(up.data(), x_e + h_k * dx[k], approach);
      const Residuals rm = FromEnd(um.data(), x_e - h_k * dx[k], approach);
      for (int i = 0; i < 4; ++i) jacobian[i * 4 + k] = (rp.r[i] - rm.r[i]) / (2.0 * h_k);
    }
    return out;
  }

 private:
  static PropagatorOptions JacobianOptions(const LunarReturnDynamics& dyn) {
    PropagatorOptions o = dyn.propagator->options();
    o.rel_tol = std::max(o.rel_tol, kJacobianStmTolerance);
    o.abs_tol = std::max(o.abs_tol, kJacobianStmTolerance);
    return o;
  }

  // The propagation's end: entry time, or kApproachLeadS before it (approach).
  double EndTime(const double* u, bool approach) const {
    const double t_entry = Epoch(u[0]) + spec_.tei_to_entry_s;
    return approach ? t_entry - kApproachLeadS : t_entry;
  }
  Vector6d TeiAt(double t, double theta, double speed) const {
    return TeiState(*dyn_.ephemeris, t, theta, speed, spec_.parking_radius_km);
  }
  // f(t, x) = [v; a(t, r)], km/s and km/s^2.
  Vector6d Dynamics(double t, const Vector6d& x) const {
    Vector6d f;
    f << x.tail<3>(), dyn_.propagator->gravity().Acceleration(t, x.head<3>());
    return f;
  }

  // Residuals at u from the state x_e propagated to EndTime(u, approach).
  Residuals FromEnd(const double* u, const Vector6d& x_e, bool approach) const {
    Residuals out;
    out.entry_time = Epoch(u[0]) + spec_.tei_to_entry_s;
    if (approach) {
      const double t_a = EndTime(u, true);
      if (x_e.head<3>().dot(x_e.tail<3>()) > 0.0) {
        throw std::runtime_error("reference: trial trajectory does not return to the Earth");
      }
      // Periapsis above the entry radius: continue with the time to periapsis (continuous where
      // the periapsis touches the entry radius).
      std::optional<double> to_entry =
          models::TimeToRadius(x_e, spec_.entry_radius_km, c::kGmEarth);
      if (!to_entry) to_entry = models::TimeToPeriapsis(x_e, c::kGmEarth);
      out.entry_state = models::PropagateKepler(x_e, *to_entry, c::kGmEarth);
      out.r[0] = out.entry_state.tail<3>().norm() * (t_a + *to_entry - out.entry_time);
      out.entry_time = t_a + *to_entry;
    } else {
      out.entry_state = x_e;
      out.r[0] = EntryTimingResidual(out.entry_state, spec_.entry_radius_km);
    }
    const Vector3d r = out.entry_state.head<3>();
    const Vector3d v = out.entry_state.tail<3>();
    out.r[1] = models::PerigeeRadius(out.entry_state, c::kGmEarth) - spec_.perigee_radius_km;
    const double phi = Phi(u);
    out.landing_time = out.entry_time + models::FlightTimeFromEntry(phi);
    const Vector3d u_l = dyn_.earth->SiteUnitGcrs(Site(u), out.landing_time);
    const Vector3d n = r.cross(v).normalized();
    out.r[2] = c::kRadiusEarth * n.dot(u_l);
    out.r[3] = c::kRadiusEarth * (SignedPlaneAngle(r.normalized(), u_l, n) - phi);
    return out;
  }

  const LunarReturnSpec& spec_;
  const LunarReturnDynamics& dyn_;
  Propagator jacobian_propagator_;  ///< the dynamics' at kJacobianStmTolerance, for Phi only
};

// The targeting's solves: the first `residuals` of the shooter's residuals over the unknowns
// marked free (e.g. a trial trajectory that hits the Earth throws: Ceres shrinks the step).
// Jacobian from the variational equations (Shooter::EvaluateWithJacobian).
ceres::Solver::Summary Solve(const Shooter& shooter, ShootingVector* u, const ShootingMask& free,
                             int residuals, bool approach) {
  ShootingOptions options;
  options.stop_cost = approach ? kGuessStopCostKm2 : kStopCostKm2;
  options.floor_cost = approach ? 0.0 : kConvergedCostKm2;
  options.max_num_iterations = 50;
  options.parameter_tolerance = 1e-14;
  options.initial_trust_region_radius = kUndampedTrustRegionRadius;
  return SolveShooting(
      [&](const ShootingVector& x, double* r) {
        const Residuals res = shooter.Evaluate(x.data(), approach);
        std::copy_n(res.r.begin(), residuals, r);
      },
      [&](const ShootingVector& x, double* r, double* jacobian) {
        std::array<double, 16> full{};
        const Residuals res = shooter.EvaluateWithJacobian(x.data(), approach, full.data());
        std::copy_n(res.r.begin(), residuals, r);
        std::copy_n(full.begin(), residuals * kShootingUnknowns, jacobian);
      },
      residuals, free, options, u);
}

// The selenocentric leg of the patched conic for TEI speed `speed` at epoch t0: the burn is
// tangential on the circular parking orbit, so the burn point is the hyperbola's periapsis and
// the leg depends on theta only by a rotation about the Moon's orbit normal h. It is solved once
// per speed at theta = 0 in the Moon frame (e1 = Moon direction, e2 = h x e1, h) and rotated for
// each theta of the scan (the Kepler propagation to the sphere of influence and the Moon's state
// there are what a scan point costs otherwise).
struct SelenocentricLeg {
  double t_soi{0.0};        ///< burn to the sphere of influence, s
  Vector6d s1_frame;        ///< selenocentric state there, Moon-frame coordinates, theta = 0
  models::BodyState moon1;  ///< the Moon at t0 + t_soi (GCRS)
};

std::optional<SelenocentricLeg> MoonLeg(const LunarReturnSpec& spec,
                                        const models::EphemerisTable& eph, double t0,
                                        double speed) {
  Vector6d s0;
  s0 << spec.parking_radius_km, 0.0, 0.0, 0.0, speed, 0.0;
  const auto t_soi = models::TimeToRadius(s0, MoonSphereOfInfluenceKm(), c::kGmMoon);
  if (!t_soi || t0 + *t_soi > eph.end()) return std::nullopt;
  return SelenocentricLeg{*t_soi, models::PropagateKepler(s0, *t_soi, c::kGmMoon),
                          eph.State(models::Body::kMoon, t0 + *t_soi)};
}

// Patched-conic residuals (flight time, perigee radius) for the leg of a speed at theta.
std::optional<std::array<double, 2>> PatchedConic(const LunarReturnSpec& spec,
                                                  const SelenocentricLeg& leg, double theta,
                                                  const Matrix3d& frame) {
  const Matrix3d rotation = frame * Eigen::AngleAxisd(theta, Vector3d::UnitZ()).toRotationMatrix();
  Vector6d x1;
  x1.head<3>() = leg.moon1.r + rotation * leg.s1_frame.head<3>();
  x1.tail<3>() = leg.moon1.v + rotation * leg.s1_frame.tail<3>();
  const auto t_entry = models::TimeToRadius(x1, spec.entry_radius_km, c::kGmEarth);
  if (!t_entry || x1.head<3>().dot(x1.tail<3>()) > 0.0) return std::nullopt;
  // Prograde return (geocentric motion in the Moon's sense, eastward at entry like Apollo's):
  // perigee radius R_p is also met by the mirror-image retrograde family, which we exclude so
  // the solver stays on one branch.
  if (x1.head<3>().cross(x1.tail<3>()).dot(frame.col(2)) <= 0.0) return std::nullopt;
  return std::array<double, 2>{leg.t_soi + *t_entry - spec.tei_to_entry_s,
                               models::PerigeeRadius(x1, c::kGmEarth) - spec.perigee_radius_km};
}

constexpr char kPhiName[] = "entry range angle phi";

EpochWindow SearchWindow(const LunarReturnSpec& spec) {
  return {spec.tei_epoch_guess_tdb, spec.epoch_search_window_s / c::kSecondsPerHour, "TEI"};
}

// The return at u (approach conic) as a Moon-carried return (Moon frame at TEI).
CarriedReturn Carry(const Shooter& shooter, const models::EphemerisTable& eph,
                    const std::array<double, 4>& u) {
  const Residuals r = shooter.Evaluate(u.data(), true);
  return CarryReturn(eph, shooter.Epoch(u[0]), r.entry_time, r.entry_state, u[0]);
}

// Step 1: patched-conic scan at TEI epoch t0 for (theta, speed) into u[1], u[2].
void PatchedConicGuess(const LunarReturnSpec& spec, const models::EphemerisTable& eph, double t0,
                       std::array<double, 4>* u_out) {
  std::array<double, 4>& u = *u_out;
  const Matrix3d frame = MoonOrbitFrame(eph.State(models::Body::kMoon, t0));
  double best = std::numeric_limits<double>::infinity();
  auto scan = [&](double theta_lo, double theta_hi, int theta_steps, double v_lo, double v_hi,
                  int v_steps) {
    std::vector<std::optional<SelenocentricLeg>> legs;
    for (int k = 0; k <= v_steps; ++k) {
      legs.push_back(MoonLeg(spec, eph, t0, v_lo + (v_hi - v_lo) * k / v_steps));
    }
    for (int i = 0; i <= theta_steps; ++i) {
      const double theta = theta_lo + (theta_hi - theta_lo) * i / theta_steps;
      for (int k = 0; k <= v_steps; ++k) {
        const double v = v_lo + (v_hi - v_lo) * k / v_steps;
        if (!legs[k]) continue;
        const auto res = PatchedConic(spec, *legs[k], theta, frame);
        if (!res) continue;
        const double cost = std::pow((*res)[0] / kGuessTimeScaleS, 2) +
                            std::pow((*res)[1] / kGuessRadiusScaleKm, 2);
        if (cost < best) {
          best = cost;
          u[1] = theta;
          u[2] = v;
        }
      }
    }
  };
  // Coarse (2 deg, 0.02 km/s), then fine around the best (0.1 deg, 1 m/s).
  scan(0.0, 2.0 * c::kPi, kGuessThetaSteps, kGuessSpeedMin, kGuessSpeedMax, kGuessSpeedSteps);
  const double dtheta = 2.0 * c::kPi / kGuessThetaSteps;
  const double dv = (kGuessSpeedMax - kGuessSpeedMin) / kGuessSpeedSteps;
  scan(u[1] - dtheta, u[1] + dtheta, kGuessRefineSteps, u[2] - dv, u[2] + dv, kGuessRefineSteps);
  if (!std::isfinite(best)) {
    throw std::runtime_error("reference: the patched-conic scan found no return to the Earth");
  }
}

// Step 3, site given and a window up to kRigidPlaneWindowS: scan offsets for the site crossing
// the (rigidly carried) return plane at the entry range angle; prefer phi near the guess and
// small offsets. Two passes: the second corrects for the plane's own motion with the Moon during
// the first offset.
void RigidPlaneEpochSearch(const LunarReturnSpec& spec, const LunarReturnDynamics& dyn,
                           const Shooter& shooter, std::array<double, 4>* u_out) {
  std::array<double, 4>& u = *u_out;
  constexpr int kEpochPasses = 2;
  for (int pass = 0; pass < kEpochPasses; ++pass) {
    const Residuals r = shooter.Evaluate(u.data(), true);
    const Vector3d r_e = r.entry_state.head<3>();
    const Vector3d n = r_e.cross(r.entry_state.tail<3>()).normalized();
    const Vector3d u_e = r_e.normalized();
    const std::optional<SiteCrossing> crossing =
        ScanSiteCrossing(*dyn.earth, spec.site, r.entry_time, u_e, n,
                         spec.epoch_search_window_s / c::kSecondsPerHour, spec.phi_guess_rad, u[0]);
    if (!crossing) {
      ThrowUnreachable(Carry(shooter, *dyn.ephemeris, u), *dyn.ephemeris, dyn.earth->Pole(),
                       spec.site, SearchWindow(spec), kPhiName, std::nullopt, 0.0);
    }
    u[0] = crossing->epoch_offset_h;
    u[3] = crossing->phi_rad;
    Solve(shooter, &u, {false, true, true, false}, 2, true);
  }
}

// Step 3 otherwise: the Moon-carried return of the trajectory at the guessed epoch, scanned over
// the whole window for the root nearest the guess (transition/return_geometry); the patched-conic
// guess and the 2x2 solve again at the epoch found; then two passes carried from the trajectory
// there (root nearest the current epoch) to remove the carried model's error (the Moon's changing
// distance and speed).
void CarriedEpochSearch(const LunarReturnSpec& spec, const LunarReturnDynamics& dyn,
                        const Shooter& shooter, std::array<double, 4>* u_out) {
  std::array<double, 4>& u = *u_out;
  const models::EphemerisTable& eph = *dyn.ephemeris;
  const EpochWindow window = SearchWindow(spec);
  const Vector3d& pole = dyn.earth->Pole();
  constexpr int kCarriedPasses = 3;
  for (int pass = 0; pass < kCarriedPasses; ++pass) {
    const CarriedReturn carried = Carry(shooter, eph, u);
    const double prefer_h = pass == 0 ? 0.0 : u[0];
    if (shooter.GeometryGiven()) {
      const double phi = *spec.entry_range_angle_rad;
      const std::optional<double> root = ScanLatitudeCrossing(
          carried, eph, pole, spec.site.geocentric_latitude_rad, phi, window, prefer_h);
      if (!root) ThrowUnreachable(carried, eph, pole, spec.site, window, kPhiName, phi, 0.0);
      u[0] = *root;
      u[3] = LongitudeAtRange(CarriedAt(carried, eph, *root), *dyn.earth, phi);
    } else {
      const std::optional<CarriedCrossing> crossing =
          ScanCarriedSiteCrossing(carried, eph, *dyn.earth, spec.site, window,
                                  pass == 0 ? spec.phi_guess_rad : u[3], prefer_h);
      if (!crossing) {
        ThrowUnreachable(carried, eph, pole, spec.site, window, kPhiName, std::nullopt, 0.0);
      }
      u[0] = crossing->epoch_offset_h;
      u[3] = crossing->phi_rad;
    }
    // A new epoch more than the rigid-plane window away: the patched-conic guess again.
    if (pass == 0 && std::abs(u[0]) * c::kSecondsPerHour > kRigidPlaneWindowS) {
      PatchedConicGuess(spec, eph, shooter.Epoch(u[0]), &u);
    }
    Solve(shooter, &u, {false, true, true, false}, 2, true);
  }
}

}  // namespace

std::array<double, 4> TargetingResiduals(const LunarReturnSpec& spec,
                                         const LunarReturnDynamics& dynamics,
                                         const TargetingUnknowns& u, bool approach,
                                         std::array<double, 16>* jacobian) {
  const Shooter shooter(spec, dynamics);
  return jacobian != nullptr ? shooter.EvaluateWithJacobian(u.data(), approach, jacobian->data()).r
                             : shooter.Evaluate(u.data(), approach).r;
}

Vector6d TeiState(const models::EphemerisTable& ephemeris, double t, double theta, double speed_mci,
                  double parking_radius_km) {
  const models::BodyState moon = ephemeris.State(models::Body::kMoon, t);
  const ParkingBurn burn =
      BurnOnParkingOrbit(MoonOrbitFrame(moon), parking_radius_km, theta, speed_mci);
  Vector6d x;
  x.head<3>() = moon.r + burn.x.head<3>();
  x.tail<3>() = moon.v + burn.x.tail<3>();
  return x;
}

bool TargetingStart::Fits(const LunarReturnSpec& spec) const {
  return valid && tei_epoch_guess_tdb == spec.tei_epoch_guess_tdb &&
         parking_radius_km == spec.parking_radius_km && tei_to_entry_s == spec.tei_to_entry_s &&
         entry_radius_km == spec.entry_radius_km && perigee_radius_km == spec.perigee_radius_km;
}

LunarReturnDynamics MakeLunarReturnDynamics(
    const LunarReturnSpec& spec, const PropagatorOptions& options, bool include_moon,
    bool include_sun, std::shared_ptr<const models::EphemerisTable> ephemeris) {
  // The span covers the epoch search window on both sides, the flight, and a day of margin for
  // landing, plots and Monte Carlo samples that arrive late.
  const double margin = c::kSecondsPerDay;
  const double begin = spec.tei_epoch_guess_tdb - spec.epoch_search_window_s - margin;
  const double end =
      spec.tei_epoch_guess_tdb + spec.epoch_search_window_s + spec.tei_to_entry_s + margin;
  LunarReturnDynamics d;
  std::shared_ptr<const models::EphemerisTable> eph = std::move(ephemeris);
  if (eph == nullptr || eph->begin() > begin || eph->end() < end) {
    eph = std::make_shared<models::EphemerisTable>(begin, end);
  }
  std::vector<models::ThirdBody> bodies;
  if (include_moon) bodies.push_back({models::Body::kMoon, c::kGmMoon});
  if (include_sun) bodies.push_back({models::Body::kSun, c::kGmSun});
  d.ephemeris = eph;
  d.propagator = std::make_unique<Propagator>(
      models::PointMassGravity(c::kGmEarth, std::move(bodies), eph), options);
  d.earth = std::make_unique<models::EarthRotation>(spec.tei_epoch_guess_tdb);
  return d;
}

LunarReturnReference TargetLunarReturn(const LunarReturnSpec& spec, const LunarReturnDynamics& dyn,
                                       const TargetingStart* start) {
  const models::EphemerisTable& eph = *dyn.ephemeris;
  const Shooter shooter(spec, dyn);

  std::array<double, 4> u = {0.0, 0.0, 0.0, spec.phi_guess_rad};
  if (shooter.GeometryGiven()) u[3] = spec.site.east_longitude_rad;
  TargetingStart solved_start;
  if (start != nullptr && start->Fits(spec)) {
    solved_start = *start;
    u[1] = start->theta_rad;
    u[2] = start->speed_mci_kms;
  } else {
    // 1. Patched-conic scan at the guessed epoch for (theta, speed).
    PatchedConicGuess(spec, eph, spec.tei_epoch_guess_tdb, &u);
    // 2. Full dynamics, epoch fixed: entry radius and perigee radius by (theta, speed).
    Solve(shooter, &u, {false, true, true, false}, 2, true);
    solved_start = {u[1],
                    u[2],
                    spec.tei_epoch_guess_tdb,
                    spec.parking_radius_km,
                    spec.tei_to_entry_s,
                    spec.entry_radius_km,
                    spec.perigee_radius_km,
                    true};
  }

  // 3. Epoch (and phi, or the longitude with the geometry given).
  if (!shooter.GeometryGiven() && spec.epoch_search_window_s <= kRigidPlaneWindowS) {
    RigidPlaneEpochSearch(spec, dyn, shooter, &u);
  } else {
    CarriedEpochSearch(spec, dyn, shooter, &u);
  }

  // 4. The square 4x4 problem.
  const ceres::Solver::Summary summary = Solve(shooter, &u, {true, true, true, true}, 4, false);
  if (!(summary.final_cost < kConvergedCostKm2)) {
    throw std::runtime_error("reference targeting did not converge: " + summary.BriefReport());
  }

  LunarReturnReference ref;
  ref.start = solved_start;
  ref.ceres_iterations = static_cast<int>(summary.iterations.size()) - 1;
  ref.ceres_final_cost = summary.final_cost;
  ref.ceres_report = summary.BriefReport();
  const Residuals res = shooter.Evaluate(u.data());
  for (int i = 0; i < 4; ++i) ref.final_residual_km[i] = res.r[i];
  ref.tei_time = shooter.Epoch(u[0]);
  ref.tei_state = shooter.Tei(u.data());
  ref.tei_position_angle = u[1];
  ref.tei_speed_mci = u[2];
  const Vector3d moon_tei = eph.Position(models::Body::kMoon, ref.tei_time);
  ref.pericynthion_altitude_km = (ref.tei_state.head<3>() - moon_tei).norm() - c::kRadiusMoon;
  ref.entry_time = res.entry_time;
  ref.entry_state = res.entry_state;
  ref.entry_range_angle = shooter.Phi(u.data());
  ref.landing_time = res.landing_time;
  ref.site = shooter.Site(u.data());
  if (shooter.GeometryGiven()) {
    ref.site = models::LandingSite::FromGeodetic(spec.site.geodetic_latitude_rad,
                                                 std::remainder(u[3], 2.0 * c::kPi));
  }
  ref.landing_longitude_rad = ref.site.east_longitude_rad;
  ref.landing_site_unit_gcrs = dyn.earth->SiteUnitGcrs(ref.site, ref.landing_time);
  const Vector3d n = ref.entry_state.head<3>().cross(ref.entry_state.tail<3>()).normalized();
  ref.azimuth = models::TrackAzimuth(n, ref.landing_site_unit_gcrs, dyn.earth->Pole());
  ref.landing_declination = std::asin(ref.landing_site_unit_gcrs.dot(dyn.earth->Pole()));

  // Vacuum perigee of the integrated reference: r . v changes sign after entry.
  const auto t_p = dyn.propagator->FindEvent(
      ref.entry_time, ref.entry_state, ref.entry_time + c::kSecondsPerHour,
      [](double, const Vector6d& x) { return x.head<3>().dot(x.tail<3>()); });
  if (!t_p) {
    throw std::runtime_error("reference: no vacuum perigee within 1 h after entry (" +
                             ref.ceres_report + ")");
  }
  ref.perigee_time = *t_p;
  ref.perigee_state = dyn.propagator->Propagate(ref.entry_time, ref.entry_state, *t_p);
  ref.perigee_radius_km = ref.perigee_state.head<3>().norm();
  ref.perigee_speed = ref.perigee_state.tail<3>().norm();
  return ref;
}

}  // namespace lincov::transition
