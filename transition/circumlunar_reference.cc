#include "transition/circumlunar_reference.h"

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
#include "transition/return_geometry.h"
#include "transition/shooting.h"
#include "transition/site_crossing.h"

namespace lincov::transition {
namespace {

namespace c = lincov::constants;

// The perilune search starts this long after TLI (the vehicle is then ~150,000 km out and
// approaching the Moon, so (r - r_M).(v - v_M) < 0) and ends this long after TLI.
constexpr double kPeriluneSearchStartS = 0.5 * 86400.0;
constexpr double kPeriluneSearchEndS = 5.0 * 86400.0;
// After perilune: entry within this time (a free return takes ~3 days back).
constexpr double kReturnSearchS = 4.5 * 86400.0;
// Convergence of the 4x4 solve (as the lunar-return reference): cost below 1e-8 km^2, i.e.
// residuals below ~1.4e-4 km; stop as soon as the cost is below 1e-9 km^2 (integration noise).
constexpr double kConvergedCostKm2 = 1e-8;
constexpr double kStopCostKm2 = 1e-9;
// Central-difference steps: epoch (h), theta (rad), speed (km/s), phi (rad). The TLI state is
// ~1e4 times more sensitive than a TEI state (6 days of flight, a lunar flyby): a 1e-9 rad /
// 1e-9 km/s step moves the return perigee by ~1e-3 km, 1e6 times the integration noise, while
// the truncation error (quadratic terms) stays below 1e-6 relative.
constexpr std::array<double, 4> kJacobianSteps = {1e-6, 1e-8, 1e-8, 1e-8};
// With the geometry given the fourth unknown is the longitude, and only the return plane's motion
// with the Moon tells the epoch from the longitude: epoch step 1e-3 h, as the lunar-return
// reference (transition/lunar_return_reference.cc) explains.
constexpr std::array<double, 4> kGeometryGivenJacobianSteps = {1e-3, 1e-8, 1e-8, 1e-8};

struct Residuals {
  std::array<double, 4> r{};
  double perilune_time{};
  Vector6d perilune_state;
  Vector6d entry_state;
  double entry_time{};
  double landing_time{};
};

// Angle (rad, > 0 inbound) from the entry position to the vacuum perigee of the osculating Earth
// conic of the entry state x_e, in the direction of motion.
double EntryToPerigeeAngle(const Vector6d& x_e) {
  const models::OsculatingConic conic = models::OsculatingConic::FromState(x_e, c::kGmEarth);
  return SignedPlaneAngle(x_e.head<3>().normalized(), conic.e_vec.normalized(),
                          conic.h.normalized());
}

class Shooter {
 public:
  Shooter(const CircumlunarSpec& spec, const CircumlunarDynamics& dyn) : spec_(spec), dyn_(dyn) {
    const models::BodyState moon =
        dyn.ephemeris->State(models::Body::kMoon, spec.tli_epoch_guess_tdb);
    moon_pole_ = moon.r.cross(moon.v).normalized();
  }

  double Epoch(double offset_h) const {
    return spec_.tli_epoch_guess_tdb + offset_h * c::kSecondsPerHour;
  }
  // Geometry given: the fourth unknown is the site's east longitude, and phi is the angle from
  // the entry to the vacuum perigee of the entry conic plus the given alpha0.
  bool GeometryGiven() const { return spec_.perigee_to_site_angle_rad.has_value(); }
  double Phi(const double* u, const Vector6d& entry_state) const {
    return GeometryGiven() ? EntryToPerigeeAngle(entry_state) + *spec_.perigee_to_site_angle_rad
                           : u[3];
  }
  models::LandingSite Site(const double* u) const {
    return GeometryGiven()
               ? models::LandingSite::FromGeodetic(spec_.site.geodetic_latitude_rad, u[3])
               : spec_.site;
  }
  Vector6d Tli(const double* u) const {
    return TliState(*dyn_.ephemeris, Epoch(u[0]), u[1], u[2], spec_.parking_radius_km);
  }

  // Perilune (first (r - r_M).(v - v_M) = 0 after kPeriluneSearchStartS) from TLI at u.
  void Perilune(const double* u, double* t_p, Vector6d* x_p) const {
    const double t0 = Epoch(u[0]);
    const double ts = t0 + kPeriluneSearchStartS;
    const Vector6d xs = dyn_.propagator->Propagate(t0, Tli(u), ts);
    const auto& eph = *dyn_.ephemeris;
    const auto tp = dyn_.propagator->FindEvent(
        ts, xs, t0 + kPeriluneSearchEndS, [&eph](double t, const Vector6d& x) {
          return Selenocentric(eph, t, x).head<3>().dot(Selenocentric(eph, t, x).tail<3>());
        });
    if (!tp) throw std::runtime_error("circumlunar reference: trial trajectory has no perilune");
    *t_p = *tp;
    *x_p = dyn_.propagator->Propagate(ts, xs, *tp);
  }

  // Residual 1 in km: zero exactly when the perilune radius is R_pl on a retrograde flyby
  // (h_signed = |h| sign(h . pole_Moon) = -R_pl v_p with v_p the conic speed at R_pl; the other
  // root of h^2 = R^2 v_p^2 is a sub-circular speed, impossible on a flyby). Smooth through a trial
  // that hits the Moon.
  double PeriluneResidual(double t_p, const Vector6d& x_p) const {
    const Vector6d s = Selenocentric(*dyn_.ephemeris, t_p, x_p);
    const Vector3d h = s.head<3>().cross(s.tail<3>());
    const double h_signed = std::copysign(h.norm(), h.dot(moon_pole_));
    const double energy2 = s.tail<3>().squaredNorm() - 2.0 * c::kGmMoon / s.head<3>().norm();
    const double v_p = std::sqrt(energy2 + 2.0 * c::kGmMoon / spec_.perilune_radius_km);
    return h_signed / v_p + spec_.perilune_radius_km;
  }

  // With `guess`, the perigee residual and the entry state come from the osculating Earth conic
  // kGuessConicLeadS after perilune (smooth far from the solution).
  Residuals Evaluate(const double* u, bool guess) const {
    Residuals out;
    Perilune(u, &out.perilune_time, &out.perilune_state);
    out.r[0] = PeriluneResidual(out.perilune_time, out.perilune_state);
    if (guess) {
      // Perigee: r.v from negative to positive (first past an apogee if still receding).
      const auto rv = [](double, const Vector6d& x) { return x.head<3>().dot(x.tail<3>()); };
      double t_s = out.perilune_time;
      Vector6d x_s = out.perilune_state;
      if (rv(t_s, x_s) > 0.0) {
        const auto t_apo = dyn_.propagator->FindEvent(t_s, x_s, t_s + kReturnSearchS, rv);
        if (!t_apo) throw std::runtime_error("circumlunar reference: trial does not return");
        x_s = dyn_.propagator->Propagate(t_s, x_s, *t_apo + 1.0);
        t_s = *t_apo + 1.0;
      }
      const auto t_v = dyn_.propagator->FindEvent(t_s, x_s, t_s + kReturnSearchS, rv);
      if (!t_v) throw std::runtime_error("circumlunar reference: trial has no return perigee");
      const Vector6d x_v = dyn_.propagator->Propagate(t_s, x_s, *t_v);
      // Entry on the perigee's conic, by symmetry (the perigee itself if it lies above entry).
      const std::optional<double> from_entry =
          models::TimeToRadius(x_v, spec_.entry_radius_km, c::kGmEarth);
      const double back = from_entry ? *from_entry : 0.0;
      out.entry_state = models::PropagateKepler(x_v, -back, c::kGmEarth);
      out.entry_time = *t_v - back;
      out.r[1] = x_v.head<3>().norm() - spec_.perigee_radius_km;
    } else {
      const auto t_e = dyn_.propagator->FindEvent(
          out.perilune_time, out.perilune_state, out.perilune_time + kReturnSearchS,
          [this](double, const Vector6d& x) { return x.head<3>().norm() - spec_.entry_radius_km; });
      if (!t_e) throw std::runtime_error("circumlunar reference: trial does not reach entry");
      out.entry_time = *t_e;
      out.entry_state = dyn_.propagator->Propagate(out.perilune_time, out.perilune_state, *t_e);
      out.r[1] = models::PerigeeRadius(out.entry_state, c::kGmEarth) - spec_.perigee_radius_km;
    }
    const Vector3d r = out.entry_state.head<3>();
    const Vector3d v = out.entry_state.tail<3>();
    const double phi = Phi(u, out.entry_state);
    out.landing_time = out.entry_time + models::FlightTimeFromEntry(phi);
    const Vector3d u_l = dyn_.earth->SiteUnitGcrs(Site(u), out.landing_time);
    const Vector3d n = r.cross(v).normalized();
    out.r[2] = c::kRadiusEarth * n.dot(u_l);
    out.r[3] = c::kRadiusEarth * (SignedPlaneAngle(r.normalized(), u_l, n) - phi);
    return out;
  }

  const Vector3d& moon_pole() const { return moon_pole_; }

 private:
  const CircumlunarSpec& spec_;
  const CircumlunarDynamics& dyn_;
  Vector3d moon_pole_;
};

// The targeting's solves: the first `residuals` of the shooter's residuals over the unknowns
// marked free (a trial without perilune or return throws: Ceres shrinks the step).
ceres::Solver::Summary Solve(const Shooter& shooter, ShootingVector* u, const ShootingMask& free,
                             int residuals, bool guess) {
  ShootingOptions options;
  options.jacobian_steps = shooter.GeometryGiven() ? kGeometryGivenJacobianSteps : kJacobianSteps;
  options.stop_cost = kStopCostKm2;
  options.max_num_iterations = 60;
  options.parameter_tolerance = 1e-15;
  return SolveShooting(
      [&](const ShootingVector& x, double* r) {
        const Residuals res = shooter.Evaluate(x.data(), guess);
        std::copy_n(res.r.begin(), residuals, r);
      },
      residuals, free, options, u);
}

// Position angle theta (from the Earth->Moon direction at t0, in the Moon's plane) at which the
// Keplerian Earth conic from the parking orbit with speed v reaches the Moon's distance where the
// Moon is. Fixed-point iteration on the arrival time. nullopt if the conic does not get there.
std::optional<double> InterceptTheta(const CircumlunarSpec& spec, const models::EphemerisTable& eph,
                                     double t0, double v) {
  const models::BodyState moon0 = eph.State(models::Body::kMoon, t0);
  const Vector3d h = moon0.r.cross(moon0.v).normalized();
  const Vector3d e1 = moon0.r.normalized();
  const Vector3d e2 = h.cross(e1);
  Vector6d x_peri;
  x_peri << spec.parking_radius_km, 0, 0, 0, v, 0;
  double distance = moon0.r.norm();
  double theta = 0.0;
  constexpr int kIterations = 8;
  for (int it = 0; it < kIterations; ++it) {
    const auto tof = models::TimeToRadius(x_peri, distance, c::kGmEarth);
    if (!tof) return std::nullopt;
    const Vector6d x_d = models::PropagateKepler(x_peri, *tof, c::kGmEarth);
    const double nu = std::atan2(x_d(1), x_d(0));
    const Vector3d r_m = eph.Position(models::Body::kMoon, t0 + *tof);
    const double lambda = std::atan2(r_m.dot(e2), r_m.dot(e1));
    theta = lambda - nu;
    distance = r_m.norm();
  }
  return theta;
}

// Steps 1-2 at epoch offset offset_h (h from the guess): for a trial speed, the Keplerian
// intercept of the Moon, a scan of aim offsets and a 1x1 solve of theta for the perilune; the
// speeds around the guess bracket the return perigee radius. u[3] starts at `fourth` (phi, or
// the longitude with the geometry given).
std::array<double, 4> FreeReturnGuess(const CircumlunarSpec& spec,
                                      const models::EphemerisTable& eph, const Shooter& shooter,
                                      double offset_h, double fourth) {
  // For a trial speed: Keplerian intercept of the Moon, a scan of aim offsets (the intercept
  // itself aims at the Moon's centre, a singular trial: +-4 deg is ~ +-25,000 km of miss), and a
  // 1x1 solve of theta for the perilune. Returns false if no flyby is found.
  std::array<double, 4> u = {offset_h, 0.0, spec.tli_speed_guess_kms, fourth};
  const auto aim = [&](double speed, std::array<double, 4>* trial_u) {
    std::array<double, 4> w = {offset_h, 0.0, speed, fourth};
    const auto theta0 = InterceptTheta(spec, eph, shooter.Epoch(offset_h), speed);
    if (!theta0) return false;
    constexpr double kAimHalfWidthRad = 4.0 * c::kDegToRad;
    constexpr int kAimSteps = 40;
    double best = std::numeric_limits<double>::infinity();
    for (int i = 0; i <= kAimSteps; ++i) {
      std::array<double, 4> trial = w;
      trial[1] = *theta0 - kAimHalfWidthRad + 2.0 * kAimHalfWidthRad * i / kAimSteps;
      try {
        double t_p;
        Vector6d x_p;
        shooter.Perilune(trial.data(), &t_p, &x_p);
        const double r = std::abs(shooter.PeriluneResidual(t_p, x_p));
        if (r < best) {
          best = r;
          w[1] = trial[1];
        }
      } catch (const std::exception&) {
      }
    }
    if (!std::isfinite(best)) return false;
    const ceres::Solver::Summary s1 = Solve(shooter, &w, {false, true, false, false}, 1, true);
    if (!(s1.final_cost < kConvergedCostKm2)) return false;
    *trial_u = w;
    return true;
  };
  // 2. Speeds around the guess (+-0.03 km/s in 2.5 m/s steps): the return perigee radius changes
  // sign between two of them; interpolate, then the 2x2 solve (theta, speed) at the fixed epoch.
  {
    constexpr double kSpeedHalfWidth = 0.03;
    constexpr int kSpeedSteps = 24;
    bool have_prev = false, found = false;
    std::array<double, 4> prev_u{};
    double prev_f = 0.0;
    for (int k = 0; k <= kSpeedSteps && !found; ++k) {
      const double v =
          spec.tli_speed_guess_kms - kSpeedHalfWidth + 2.0 * kSpeedHalfWidth * k / kSpeedSteps;
      std::array<double, 4> w;
      if (!aim(v, &w)) {
        have_prev = false;
        continue;
      }
      double f;
      try {
        f = shooter.Evaluate(w.data(), true).r[1];
      } catch (const std::exception&) {
        have_prev = false;
        continue;
      }
      if (have_prev && (prev_f <= 0.0) != (f <= 0.0)) {
        const double s = prev_f / (prev_f - f);
        for (int i = 0; i < 4; ++i) u[i] = prev_u[i] + s * (w[i] - prev_u[i]);
        found = true;
      }
      prev_u = w;
      prev_f = f;
      have_prev = true;
    }
    if (!found) {
      throw std::runtime_error(
          "circumlunar reference: no TLI speed within 0.03 km/s of the guess returns to the "
          "perigee radius");
    }
  }
  return u;
}

constexpr char kAlphaName[] = "perigee-to-site angle alpha0";
constexpr char kPhiName[] = "entry range angle phi";

EpochWindow SearchWindow(const CircumlunarSpec& spec) {
  return {spec.tli_epoch_guess_tdb, spec.epoch_search_window_s / c::kSecondsPerHour, "TLI"};
}

// The return at u (guess conic) as a Moon-carried return (Moon frame at perilune); *nu_ep is
// the entry -> perigee angle of its entry conic.
CarriedReturn Carry(const Shooter& shooter, const models::EphemerisTable& eph,
                    const std::array<double, 4>& u, double* nu_ep) {
  const Residuals r = shooter.Evaluate(u.data(), true);
  if (nu_ep != nullptr) *nu_ep = EntryToPerigeeAngle(r.entry_state);
  return CarryReturn(eph, r.perilune_time, r.entry_time, r.entry_state, u[0]);
}

// Step 3, site given and a window up to kRigidPlaneWindowS: the site's crossing of the rigidly
// carried return plane, two passes (as the lunar-return reference).
void RigidPlaneEpochSearch(const CircumlunarSpec& spec, const CircumlunarDynamics& dyn,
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
      ThrowUnreachable(Carry(shooter, *dyn.ephemeris, u, nullptr), *dyn.ephemeris,
                       dyn.earth->Pole(), spec.site, SearchWindow(spec), kPhiName, std::nullopt,
                       0.0);
    }
    u[0] = crossing->epoch_offset_h;
    u[3] = crossing->phi_rad;
    Solve(shooter, &u, {false, true, true, false}, 2, true);
  }
}

// Step 3 otherwise: the Moon-carried return scanned over the whole window for the root nearest
// the guess, the free-return guess and the 2x2 solve again at the epoch found, then two passes
// carried from the trajectory there (root nearest the current epoch).
void CarriedEpochSearch(const CircumlunarSpec& spec, const CircumlunarDynamics& dyn,
                        const Shooter& shooter, std::array<double, 4>* u_out) {
  std::array<double, 4>& u = *u_out;
  const models::EphemerisTable& eph = *dyn.ephemeris;
  const EpochWindow window = SearchWindow(spec);
  const Vector3d& pole = dyn.earth->Pole();
  constexpr int kCarriedPasses = 3;
  for (int pass = 0; pass < kCarriedPasses; ++pass) {
    double nu_ep = 0.0;
    const CarriedReturn carried = Carry(shooter, eph, u, &nu_ep);
    const double prefer_h = pass == 0 ? 0.0 : u[0];
    if (shooter.GeometryGiven()) {
      const double alpha0 = *spec.perigee_to_site_angle_rad;
      const double phi = nu_ep + alpha0;
      const std::optional<double> root = ScanLatitudeCrossing(
          carried, eph, pole, spec.site.geocentric_latitude_rad, phi, window, prefer_h);
      if (!root) ThrowUnreachable(carried, eph, pole, spec.site, window, kAlphaName, alpha0, nu_ep);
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
    // A new epoch more than the rigid-plane window away: the free return again from its guess
    // (the 2x2 solve from the old theta and speed need not converge there).
    if (pass == 0 && std::abs(u[0]) * c::kSecondsPerHour > kCircumlunarRigidPlaneWindowS) {
      u = FreeReturnGuess(spec, eph, shooter, u[0], u[3]);
    }
    Solve(shooter, &u, {false, true, true, false}, 2, true);
  }
}

}  // namespace

double LaplaceSphereOfInfluence(double earth_moon_distance_km) {
  constexpr double kLaplaceExponent = 0.4;  // Laplace: r = D (m2/m1)^(2/5)
  return earth_moon_distance_km * std::pow(c::kGmMoon / c::kGmEarth, kLaplaceExponent);
}

Vector6d Selenocentric(const models::EphemerisTable& ephemeris, double t, const Vector6d& x) {
  const models::BodyState m = ephemeris.State(models::Body::kMoon, t);
  Vector6d s;
  s.head<3>() = x.head<3>() - m.r;
  s.tail<3>() = x.tail<3>() - m.v;
  return s;
}

Vector6d TliState(const models::EphemerisTable& ephemeris, double t, double theta, double speed,
                  double parking_radius_km) {
  const models::BodyState moon = ephemeris.State(models::Body::kMoon, t);
  const Vector3d h = moon.r.cross(moon.v).normalized();
  const Vector3d e1 = moon.r.normalized();
  const Vector3d e2 = h.cross(e1);
  Vector6d x;
  x.head<3>() = parking_radius_km * (std::cos(theta) * e1 + std::sin(theta) * e2);
  x.tail<3>() = speed * (-std::sin(theta) * e1 + std::cos(theta) * e2);
  return x;
}

CircumlunarDynamics MakeCircumlunarDynamics(const CircumlunarSpec& spec,
                                            const PropagatorOptions& options) {
  const double margin = c::kSecondsPerDay;
  CircumlunarDynamics d;
  auto eph = std::make_shared<models::EphemerisTable>(
      spec.tli_epoch_guess_tdb - spec.epoch_search_window_s - margin,
      spec.tli_epoch_guess_tdb + spec.epoch_search_window_s + spec.flight_span_s + margin);
  std::vector<models::ThirdBody> bodies = {{models::Body::kMoon, c::kGmMoon},
                                           {models::Body::kSun, c::kGmSun}};
  d.ephemeris = eph;
  d.propagator = std::make_unique<Propagator>(
      models::PointMassGravity(c::kGmEarth, std::move(bodies), eph), options);
  d.earth = std::make_unique<models::EarthRotation>(spec.tli_epoch_guess_tdb);
  return d;
}

CircumlunarReference TargetCircumlunar(const CircumlunarSpec& spec,
                                       const CircumlunarDynamics& dyn) {
  const models::EphemerisTable& eph = *dyn.ephemeris;
  const Shooter shooter(spec, dyn);

  // 1.-2. The free return at the guessed epoch, then the 2x2 solve (theta, speed).
  std::array<double, 4> u =
      FreeReturnGuess(spec, eph, shooter, 0.0,
                      shooter.GeometryGiven() ? spec.site.east_longitude_rad : spec.phi_guess_rad);
  Solve(shooter, &u, {false, true, true, false}, 2, true);

  // 3. Epoch (and phi, or the longitude with the geometry given).
  if (!shooter.GeometryGiven() && spec.epoch_search_window_s <= kCircumlunarRigidPlaneWindowS) {
    RigidPlaneEpochSearch(spec, dyn, shooter, &u);
  } else {
    CarriedEpochSearch(spec, dyn, shooter, &u);
  }

  // 4. The square 4x4 problem with the integrated entry.
  const ceres::Solver::Summary summary = Solve(shooter, &u, {true, true, true, true}, 4, false);
  if (!(summary.final_cost < kConvergedCostKm2)) {
    throw std::runtime_error("circumlunar reference targeting did not converge: " +
                             summary.BriefReport());
  }

  CircumlunarReference ref;
  ref.ceres_iterations = static_cast<int>(summary.iterations.size()) - 1;
  ref.ceres_final_cost = summary.final_cost;
  ref.ceres_report = summary.BriefReport();
  const Residuals res = shooter.Evaluate(u.data(), false);
  for (int i = 0; i < 4; ++i) ref.final_residual_km[i] = res.r[i];
  ref.tli_time = shooter.Epoch(u[0]);
  ref.tli_state = shooter.Tli(u.data());
  ref.tli_position_angle = u[1];
  ref.tli_speed = u[2];
  ref.perilune_time = res.perilune_time;
  ref.perilune_state = res.perilune_state;
  const Vector6d s_p = Selenocentric(eph, res.perilune_time, res.perilune_state);
  ref.perilune_altitude_km = s_p.head<3>().norm() - c::kRadiusMoon;
  ref.flyby_normal_mci = s_p.head<3>().cross(s_p.tail<3>()).normalized();
  ref.earth_moon_distance_km = eph.Position(models::Body::kMoon, res.perilune_time).norm();
  ref.soi_radius_km = LaplaceSphereOfInfluence(ref.earth_moon_distance_km);
  const double r_soi = ref.soi_radius_km;
  const auto soi_g = [&eph, r_soi](double t, const Vector6d& x) {
    return Selenocentric(eph, t, x).head<3>().norm() - r_soi;
  };
  const auto t_in =
      dyn.propagator->FindEvent(ref.tli_time, ref.tli_state, ref.perilune_time, soi_g);
  const auto t_out =
      dyn.propagator->FindEvent(ref.perilune_time, ref.perilune_state, res.entry_time, soi_g);
  if (!t_in || !t_out) throw std::runtime_error("circumlunar reference: no SOI crossing");
  ref.soi_entry_time = *t_in;
  ref.soi_exit_time = *t_out;
  ref.entry_time = res.entry_time;
  ref.entry_state = res.entry_state;
  ref.entry_range_angle = shooter.Phi(u.data(), res.entry_state);
  ref.landing_time = res.landing_time;
  ref.site = shooter.Site(u.data());
  if (shooter.GeometryGiven()) {
    ref.site = models::LandingSite::FromGeodetic(spec.site.geodetic_latitude_rad,
                                                 std::remainder(u[3], 2.0 * c::kPi));
  }
  ref.landing_longitude_rad = ref.site.east_longitude_rad;
  ref.landing_site_unit_gcrs = dyn.earth->SiteUnitGcrs(ref.site, ref.landing_time);
  const auto t_p = dyn.propagator->FindEvent(
      ref.entry_time, ref.entry_state, ref.entry_time + c::kSecondsPerHour,
      [](double, const Vector6d& x) { return x.head<3>().dot(x.tail<3>()); });
  if (!t_p) throw std::runtime_error("circumlunar reference: no vacuum perigee after entry");
  ref.perigee_time = *t_p;
  ref.perigee_state = dyn.propagator->Propagate(ref.entry_time, ref.entry_state, *t_p);
  ref.perigee_radius_km = ref.perigee_state.head<3>().norm();
  // alpha0 as the circumlunar scenario measures it (lincov/circumlunar/circumlunar.cc), in
  // (-pi, pi].
  const Vector3d h_p = ref.perigee_state.head<3>().cross(ref.perigee_state.tail<3>()).normalized();
  ref.perigee_to_site_angle_rad =
      SignedPlaneAngle(ref.perigee_state.head<3>(), ref.landing_site_unit_gcrs, h_p);
  return ref;
}

}  // namespace lincov::transition
