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
// below ~1.4e-4 km, far below any quantity the analysis reports (the acceptance asks for the
// perigee radius within 0.01 km and entry time within 1 s, i.e. ~11 km of radius).
constexpr double kConvergedCostKm2 = 1e-8;
// The solver stops as soon as the cost is below this (residuals ~ 5 cm): beyond it, the
// integrator's step-sequence noise (~1e-5 km) makes further steps fail at random.
constexpr double kStopCostKm2 = 1e-9;

// Central-difference steps of the solver's Jacobian: epoch (h), theta (rad), speed (km/s),
// phi (rad). Chosen so each residual moves by >= 1e-4 km, 1e5 times the integration noise
// (~1e-9 km at rel_tol 1e-12), while truncation error stays below 1e-6 relative.
constexpr std::array<double, 4> kJacobianSteps = {1e-6, 1e-8, 1e-8, 1e-8};
// With the geometry given, the fourth unknown is the longitude (rad; the site moves at
// R_earth = 6378 km/rad, a 1e-8 step moves it by 6e-5 km as phi's does), and the epoch and the
// longitude both turn the site about the pole: only the return plane's motion with the Moon
// (~5e-7 rad/s, ~3e-3 km/s at the Earth's surface) tells them apart. The epoch step is therefore
// 1e-3 h (3.6 s: that part then moves the residuals by ~1e-2 km, 1e3 times the integrator's
// step-sequence noise of ~1e-5 km); the Earth's rotation over 3.6 s (2.6e-4 rad) keeps the
// central difference's truncation error near (omega dt)^2 ~ 1e-7 relative.
constexpr std::array<double, 4> kGeometryGivenJacobianSteps = {1e-3, 1e-8, 1e-8, 1e-8};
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
  Shooter(const LunarReturnSpec& spec, const LunarReturnDynamics& dyn) : spec_(spec), dyn_(dyn) {}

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
    Residuals out;
    const double t0 = Epoch(u[0]);
    out.entry_time = t0 + spec_.tei_to_entry_s;
    if (approach) {
      const double t_a = out.entry_time - kApproachLeadS;
      const Vector6d x_a = dyn_.propagator->Propagate(t0, Tei(u), t_a);
      if (x_a.head<3>().dot(x_a.tail<3>()) > 0.0) {
        throw std::runtime_error("reference: trial trajectory does not return to the Earth");
      }
      // Periapsis above the entry radius: continue with the time to periapsis (continuous where
      // the periapsis touches the entry radius).
      std::optional<double> to_entry =
          models::TimeToRadius(x_a, spec_.entry_radius_km, c::kGmEarth);
      if (!to_entry) to_entry = models::TimeToPeriapsis(x_a, c::kGmEarth);
      out.entry_state = models::PropagateKepler(x_a, *to_entry, c::kGmEarth);
      out.r[0] = out.entry_state.tail<3>().norm() * (t_a + *to_entry - out.entry_time);
      out.entry_time = t_a + *to_entry;
    } else {
      out.entry_state = dyn_.propagator->Propagate(t0, Tei(u), out.entry_time);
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

 private:
  const LunarReturnSpec& spec_;
  const LunarReturnDynamics& dyn_;
};

// The targeting's solves: the first `residuals` of the shooter's residuals over the unknowns
// marked free (e.g. a trial trajectory that hits the Earth throws: Ceres shrinks the step).
// Jacobian by central differences with the steps above (each evaluation is a full 57.6 h
// propagation).
ceres::Solver::Summary Solve(const Shooter& shooter, ShootingVector* u, const ShootingMask& free,
                             int residuals, bool approach) {
  ShootingOptions options;
  options.jacobian_steps = shooter.GeometryGiven() ? kGeometryGivenJacobianSteps : kJacobianSteps;
  options.stop_cost = kStopCostKm2;
  options.max_num_iterations = 50;
  options.parameter_tolerance = 1e-14;
  return SolveShooting(
      [&](const ShootingVector& x, double* r) {
        const Residuals res = shooter.Evaluate(x.data(), approach);
        std::copy_n(res.r.begin(), residuals, r);
      },
      residuals, free, options, u);
}

// Patched-conic residuals (flight time, perigee radius) for epoch t0, theta, speed.
std::optional<std::array<double, 2>> PatchedConic(const LunarReturnSpec& spec,
                                                  const models::EphemerisTable& eph, double t0,
                                                  double theta, double speed,
                                                  const models::BodyState& moon0) {
  // Selenocentric state right after the burn (same construction as TeiState).
  const Vector3d h = moon0.r.cross(moon0.v).normalized();
  const Vector3d e1 = moon0.r.normalized();
  const Vector3d e2 = h.cross(e1);
  Vector6d s0;
  s0.head<3>() = spec.parking_radius_km * (std::cos(theta) * e1 + std::sin(theta) * e2);
  s0.tail<3>() = speed * (-std::sin(theta) * e1 + std::cos(theta) * e2);
  const auto t_soi = models::TimeToRadius(s0, MoonSphereOfInfluenceKm(), c::kGmMoon);
  if (!t_soi) return std::nullopt;
  const Vector6d s1 = models::PropagateKepler(s0, *t_soi, c::kGmMoon);
  const double t1 = t0 + *t_soi;
  if (t1 > eph.end()) return std::nullopt;
  const models::BodyState moon1 = eph.State(models::Body::kMoon, t1);
  Vector6d x1;
  x1.head<3>() = moon1.r + s1.head<3>();
  x1.tail<3>() = moon1.v + s1.tail<3>();
  const auto t_entry = models::TimeToRadius(x1, spec.entry_radius_km, c::kGmEarth);
  if (!t_entry || x1.head<3>().dot(x1.tail<3>()) > 0.0) return std::nullopt;
  // Prograde return (geocentric motion in the Moon's sense, eastward at entry like Apollo's):
  // perigee radius R_p is also met by the mirror-image retrograde family, which we exclude so
  // the solver stays on one branch.
  if (x1.head<3>().cross(x1.tail<3>()).dot(h) <= 0.0) return std::nullopt;
  return std::array<double, 2>{*t_soi + *t_entry - spec.tei_to_entry_s,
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
  const models::BodyState moon0 = eph.State(models::Body::kMoon, t0);
  double best = std::numeric_limits<double>::infinity();
  auto scan = [&](double theta_lo, double theta_hi, int theta_steps, double v_lo, double v_hi,
                  int v_steps) {
    for (int i = 0; i <= theta_steps; ++i) {
      const double theta = theta_lo + (theta_hi - theta_lo) * i / theta_steps;
      for (int k = 0; k <= v_steps; ++k) {
        const double v = v_lo + (v_hi - v_lo) * k / v_steps;
        const auto res = PatchedConic(spec, eph, t0, theta, v, moon0);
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

Vector6d TeiState(const models::EphemerisTable& ephemeris, double t, double theta, double speed_mci,
                  double parking_radius_km) {
  const models::BodyState moon = ephemeris.State(models::Body::kMoon, t);
  const Vector3d h = moon.r.cross(moon.v).normalized();
  const Vector3d e1 = moon.r.normalized();
  const Vector3d e2 = h.cross(e1);
  Vector6d x;
  x.head<3>() = moon.r + parking_radius_km * (std::cos(theta) * e1 + std::sin(theta) * e2);
  x.tail<3>() = moon.v + speed_mci * (-std::sin(theta) * e1 + std::cos(theta) * e2);
  return x;
}

LunarReturnDynamics MakeLunarReturnDynamics(const LunarReturnSpec& spec,
                                            const PropagatorOptions& options, bool include_moon,
                                            bool include_sun) {
  // The span covers the epoch search window on both sides, the flight, and a day of margin for
  // landing, plots and Monte Carlo samples that arrive late.
  const double margin = c::kSecondsPerDay;
  LunarReturnDynamics d;
  auto eph = std::make_shared<models::EphemerisTable>(
      spec.tei_epoch_guess_tdb - spec.epoch_search_window_s - margin,
      spec.tei_epoch_guess_tdb + spec.epoch_search_window_s + spec.tei_to_entry_s + margin);
  std::vector<models::ThirdBody> bodies;
  if (include_moon) bodies.push_back({models::Body::kMoon, c::kGmMoon});
  if (include_sun) bodies.push_back({models::Body::kSun, c::kGmSun});
  d.ephemeris = eph;
  d.propagator = std::make_unique<Propagator>(
      models::PointMassGravity(c::kGmEarth, std::move(bodies), eph), options);
  d.earth = std::make_unique<models::EarthRotation>(spec.tei_epoch_guess_tdb);
  return d;
}

LunarReturnReference TargetLunarReturn(const LunarReturnSpec& spec,
                                       const LunarReturnDynamics& dyn) {
  const models::EphemerisTable& eph = *dyn.ephemeris;
  const Shooter shooter(spec, dyn);

  // 1. Patched-conic scan at the guessed epoch for (theta, speed).
  std::array<double, 4> u = {0.0, 0.0, 0.0, spec.phi_guess_rad};
  if (shooter.GeometryGiven()) u[3] = spec.site.east_longitude_rad;
  PatchedConicGuess(spec, eph, spec.tei_epoch_guess_tdb, &u);

  // 2. Full dynamics, epoch fixed: entry radius and perigee radius by (theta, speed).
  Solve(shooter, &u, {false, true, true, false}, 2, true);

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
