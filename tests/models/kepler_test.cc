#include "models/kepler.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include "models/constants.h"
#include "tests/test_util.h"

namespace lincov::models {
namespace {

using constants::kDegToRad;
using constants::kGmEarth;
using constants::kPi;
using lincov::testing::CompareMatrices;
using lincov::testing::Tolerance;

constexpr double kMu = kGmEarth;
constexpr double kHour = constants::kSecondsPerHour;
constexpr double kDay = constants::kSecondsPerDay;

// Lunar-return-like conic (seed 001): perigee 6416 km, apogee 400000 km, e = 0.9684.
constexpr double kLunarRp = 6416.0;
constexpr double kLunarRa = 400000.0;
constexpr double kLunarE = (kLunarRa - kLunarRp) / (kLunarRa + kLunarRp);

// A state on the conic (rp km, e, true anomaly nu rad), built from perifocal coordinates and
// turned by a fixed rotation so that every component is non-zero. Test data only: it uses the
// textbook perifocal formulas (Bate, Mueller & White, ch. 2) and none of kepler.cc.
Vector6d StateFromElements(double rp, double e, double nu) {
  const double p = rp * (1.0 + e);
  const double r = p / (1.0 + e * std::cos(nu));
  const Vector3d r_pf(r * std::cos(nu), r * std::sin(nu), 0.0);
  const Vector3d v_pf = std::sqrt(kMu / p) * Vector3d(-std::sin(nu), e + std::cos(nu), 0.0);
  const Matrix3d rot =
      (Eigen::AngleAxisd(0.7, Vector3d::UnitZ()) * Eigen::AngleAxisd(0.5, Vector3d::UnitX()) *
       Eigen::AngleAxisd(-1.1, Vector3d::UnitZ()))
          .toRotationMatrix();
  Vector6d x;
  x << rot * r_pf, rot * v_pf;
  return x;
}

double Period(double rp, double e) {
  const double a = rp / (1.0 - e);
  return 2.0 * kPi * std::sqrt(a * a * a / kMu);
}

struct Case {
  std::string name;
  double rp, e, nu_deg, dt;
  /// Relative tolerance of the forward-backward round trip (see RoundTripForwardThenBackward).
  double round_trip_tol;
};

std::vector<Case> PropagationCases() {
  return {
      {"ellipse_e0.1_short", 7000.0, 0.1, 30.0, 3000.0, 1e-12},
      {"ellipse_e0.1_2.5rev", 7000.0, 0.1, 30.0, 2.5 * Period(7000.0, 0.1), 1e-12},
      {"ellipse_e0.9", 7000.0, 0.9, 100.0, 40000.0, 1e-12},
      {"ellipse_e0.9_through_perigee", 7000.0, 0.9, -150.0, 0.4 * Period(7000.0, 0.9), 1e-12},
      {"lunar_return_through_perigee", kLunarRp, kLunarE, -170.0, 5.5 * kDay, 1e-12},
      {"lunar_return_near_perigee", kLunarRp, kLunarE, -40.0, 1200.0, 1e-12},
      {"hyperbola_e1.5_through_perigee", 7000.0, 1.5, -100.0, 4.0 * kHour, 1e-12},
      // Out to r ~ 1e7 km and back: |Phi| ~ 1e3 in units of (r0, sqrt(r0^3/mu)), so rounding at
      // the far end (~eps) comes back amplified ~1e3 * 1e3 (observed 1.2e-10).
      {"hyperbola_e1.5_long", 7000.0, 1.5, -100.0, 30.0 * kDay, 1e-9},
  };
}

// Oracle: PropagateLagrange (eccentric/hyperbolic anomaly, Boost root finder; no code shared with
// the universal-variable solve). Tolerance 1e-10 relative to |r| and |v| separately: both are
// double-precision solutions of the same problem, each with error ~ kappa * eps where kappa, the
// sensitivity of x(t) to rounding in the anomaly and the state, is up to ~1e3 here (|Phi| in units
// of r0 and sqrt(r0^3/mu)); 1e-10 = 2e-16 * 5e5 keeps that margin (observed <= 7e-15) and
// still catches any formula error (those show at 1e-6 or worse).
// Both solvers of the universal equation (UniversalSolver) are held to it.
constexpr UniversalSolver kSolvers[] = {UniversalSolver::kBracketedNewton,
                                        UniversalSolver::kLaguerreConway};
std::string SolverName(UniversalSolver s) {
  return s == UniversalSolver::kBracketedNewton ? "bracketed Newton" : "Laguerre-Conway";
}

TEST(Kepler, UniversalMatchesLagrangeForwardAndBackward) {
  for (const Case& c : PropagationCases()) {
    const Vector6d x0 = StateFromElements(c.rp, c.e, c.nu_deg * kDegToRad);
    for (const double dt : {c.dt, -c.dt}) {
      for (const UniversalSolver solver : kSolvers) {
        SCOPED_TRACE(c.name + " dt = " + std::to_string(dt) + " " + SolverName(solver));
        const Vector6d x_u = PropagateKepler(x0, dt, kMu, solver);
        const Vector6d x_l = PropagateLagrange(x0, dt, kMu);
        EXPECT_TRUE(CompareMatrices(x_u.head<3>(), x_l.head<3>(), 1e-10, Tolerance::kRelative));
        EXPECT_TRUE(CompareMatrices(x_u.tail<3>(), x_l.tail<3>(), 1e-10, Tolerance::kRelative));
      }
    }
  }
}

// Oracle: the other solver. Both return a root of the same universal equation within
// kUniversalTolEps = 4 eps of chi (or a residual at its rounding level) and then share the
// Lagrange coefficients, so the states differ by ~kappa * 4 eps, kappa <= ~1e3 here (see
// UniversalMatchesLagrangeForwardAndBackward): 1e-12 relative (observed <= 1e-14). Also every
// entry-like arc of the App. D Monte Carlo (from 2-30 h before entry down to 6500 km on the
// lunar-return conic) and a circular orbit, where the elliptic guess has e = 0.
TEST(Kepler, LaguerreConwayMatchesBracketedNewton) {
  std::vector<Case> cases = PropagationCases();
  for (double hours : {2.0, 6.0, 12.0, 30.0}) {
    cases.push_back({"entry_arc_" + std::to_string(hours) + "h", kLunarRp, kLunarE, -120.0,
                     hours * kHour, 0.0});
  }
  cases.push_back({"circular", 7000.0, 0.0, 10.0, 3.3 * Period(7000.0, 0.0), 0.0});
  for (const Case& c : cases) {
    const Vector6d x0 = StateFromElements(c.rp, c.e, c.nu_deg * kDegToRad);
    for (const double dt : {c.dt, -c.dt}) {
      SCOPED_TRACE(c.name + " dt = " + std::to_string(dt));
      const Vector6d x_n = PropagateKepler(x0, dt, kMu, UniversalSolver::kBracketedNewton);
      const Vector6d x_l = PropagateKepler(x0, dt, kMu, UniversalSolver::kLaguerreConway);
      EXPECT_TRUE(CompareMatrices(x_l.head<3>(), x_n.head<3>(), 1e-12, Tolerance::kRelative));
      EXPECT_TRUE(CompareMatrices(x_l.tail<3>(), x_n.tail<3>(), 1e-12, Tolerance::kRelative));
    }
  }
}

// Oracle: after the perigee pass of the lunar-return case the vehicle must be at a radius between
// perigee and apogee, outbound; a crude sanity check that both propagators do not agree on
// nonsense (e.g. dt taken as zero).
TEST(Kepler, LunarReturnPassesPerigee) {
  const Vector6d x0 = StateFromElements(kLunarRp, kLunarE, -170.0 * kDegToRad);
  const Vector6d x = PropagateKepler(x0, 5.5 * kDay, kMu);
  EXPECT_GT(x.head<3>().dot(x.tail<3>()), 0.0);  // outbound after perigee
  EXPECT_GT(x.head<3>().norm(), kLunarRp);
  EXPECT_LT(x.head<3>().norm(), kLunarRa);
}

// Oracle: time reversibility of the two-body flow. Tolerance per case: 1e-12 relative where
// kappa <= ~50 (two solves, error ~ kappa^2 eps; observed <= 1.4e-14), looser where noted.
TEST(Kepler, RoundTripForwardThenBackward) {
  for (const Case& c : PropagationCases()) {
    for (const UniversalSolver solver : kSolvers) {
      SCOPED_TRACE(c.name + " " + SolverName(solver));
      const Vector6d x0 = StateFromElements(c.rp, c.e, c.nu_deg * kDegToRad);
      const Vector6d back =
          PropagateKepler(PropagateKepler(x0, c.dt, kMu, solver), -c.dt, kMu, solver);
      EXPECT_TRUE(
          CompareMatrices(back.head<3>(), x0.head<3>(), c.round_trip_tol, Tolerance::kRelative));
      EXPECT_TRUE(
          CompareMatrices(back.tail<3>(), x0.tail<3>(), c.round_trip_tol, Tolerance::kRelative));
    }
  }
}

// Oracle: integrals of the motion, computed here from their definitions. Tolerance 1e-12
// relative (of mu/r for the energy, of |h|): the f, g map conserves them exactly in exact
// arithmetic, and f g' - f' g = 1 is met to a few eps, so the drift is a few 1e-15 times the
// conditioning of the formula (|v|^2/2 and mu/r nearly cancel on the near-parabolic conic).
TEST(Kepler, ConservesEnergyAndAngularMomentum) {
  auto energy = [](const Vector6d& x) {
    return 0.5 * x.tail<3>().squaredNorm() - kMu / x.head<3>().norm();
  };
  for (const Case& c : PropagationCases()) {
    for (const UniversalSolver solver : kSolvers) {
      SCOPED_TRACE(c.name + " " + SolverName(solver));
      const Vector6d x0 = StateFromElements(c.rp, c.e, c.nu_deg * kDegToRad);
      const Vector6d x = PropagateKepler(x0, c.dt, kMu, solver);
      const double energy_scale = kMu / std::min(x0.head<3>().norm(), x.head<3>().norm());
      EXPECT_NEAR(energy(x), energy(x0), 1e-12 * energy_scale);
      const Vector3d h0 = x0.head<3>().cross(x0.tail<3>());
      const Vector3d h = x.head<3>().cross(x.tail<3>());
      EXPECT_TRUE(CompareMatrices(h, h0, 1e-12, Tolerance::kRelative));
    }
  }
}

// Central-difference Jacobian of PropagateLagrange, steps 1e-6 of |r0| (km) in position and 1e-6
// of |v0| (km/s) in velocity.
Matrix6d LagrangeStmByCentralDifferences(const Vector6d& x0, double dt) {
  Eigen::VectorXd h(6);
  const double hr = 1e-6 * x0.head<3>().norm();
  const double hv = 1e-6 * x0.tail<3>().norm();
  h << hr, hr, hr, hv, hv, hv;
  return lincov::testing::CentralDifferenceJacobian(
      [dt](const Eigen::VectorXd& x) -> Eigen::VectorXd {
        return PropagateLagrange(Vector6d(x), dt, kMu);
      },
      x0, h);
}

// Oracle: central differences of the independent propagator. Steps: relative h = 1e-6 of the
// state's scale; truncation error ~ (h/L)^2 kappa^2 ~ 1e-12 kappa^2 and rounding
// ~ eps kappa / 1e-6 ~ 2e-10 kappa, L the length scale of the orbit and kappa the amplification
// of the arc (observed errors <= 2.1e-9, on the near-perigee arc where the state changes fastest
// relative to its scale). Tolerance 1e-7 relative to the largest entry of each 3x3 block
// (Phi2 is in s, Phi3 in 1/s: a single scale would hide errors in Phi3); a wrong partial derivative
// (e.g. the anomaly held fixed) errs by O(1).
TEST(Kepler, StmMatchesCentralDifferencesOfLagrange) {
  for (const Case& c : PropagationCases()) {
    const Vector6d x0 = StateFromElements(c.rp, c.e, c.nu_deg * kDegToRad);
    for (const double dt : {c.dt, -c.dt}) {
      SCOPED_TRACE(c.name + " dt = " + std::to_string(dt));
      const Matrix6d phi = KeplerStm(x0, dt, kMu);
      const Matrix6d phi_fd = LagrangeStmByCentralDifferences(x0, dt);
      for (int i = 0; i < 2; ++i) {
        for (int j = 0; j < 2; ++j) {
          EXPECT_TRUE(CompareMatrices(phi.block<3, 3>(3 * i, 3 * j),
                                      phi_fd.block<3, 3>(3 * i, 3 * j), 1e-7, Tolerance::kRelative))
              << "block (" << i + 1 << "," << j + 1 << ")";
        }
      }
    }
  }
}

// Oracle: the two-body flow is Hamiltonian, so Phi^T J Phi = J with J = [0 I; -I 0] (seed 001
// (C9)). Checked in canonical units (length r0, time sqrt(r0^3/mu)): the scaling
// D = diag(I/r0, I sqrt(r0/mu)) has D^T J D = c J, so D Phi D^-1 is symplectic iff Phi is, and in
// those units all four blocks of Phi^T J Phi - J are commensurate (in km, s the blocks carry 1/s
// and s, and an absolute 1e-9 would mean different things per block). Tolerance 1e-9 absolute:
// entries are sums of products of Phi entries, so rounding is ~ eps |Phi|^2 <= 2e-16 * 1e6 (|Phi|
// reaches ~1e3 on the 30-day hyperbola; observed <= 2.4e-11).
TEST(Kepler, StmIsSymplectic) {
  Matrix6d j = Matrix6d::Zero();
  j.topRightCorner<3, 3>() = Matrix3d::Identity();
  j.bottomLeftCorner<3, 3>() = -Matrix3d::Identity();
  for (const Case& c : PropagationCases()) {
    const Vector6d x0 = StateFromElements(c.rp, c.e, c.nu_deg * kDegToRad);
    for (const double dt : {c.dt, -c.dt}) {
      SCOPED_TRACE(c.name + " dt = " + std::to_string(dt));
      const double length = x0.head<3>().norm();
      const double time = std::sqrt(length * length * length / kMu);
      Matrix6d d = Matrix6d::Identity() / length;
      d.bottomRightCorner<3, 3>() *= time;
      const Matrix6d phi = d * KeplerStm(x0, dt, kMu) * d.inverse();
      EXPECT_TRUE(CompareMatrices(phi.transpose() * j * phi, j, 1e-9));
    }
  }
}

// Oracle: Phi(t0, t0) = I and the derivative w.r.t. dt is the two-body vector field
// [v; -mu r / r^3] at x(t), written out here. Tolerance 1e-13 / 1e-12 relative: one Newton step in
// Jet arithmetic, a few rounding errors.
TEST(Kepler, JetDerivativeWithRespectToTimeIsTheVectorField) {
  EXPECT_TRUE(CompareMatrices(KeplerStm(StateFromElements(7000.0, 0.1, 0.3), 0.0, kMu),
                              Matrix6d::Identity(), 1e-13));
  using Jet = ceres::Jet<double, 1>;
  for (const Case& c : PropagationCases()) {
    SCOPED_TRACE(c.name);
    const Vector6d x0 = StateFromElements(c.rp, c.e, c.nu_deg * kDegToRad);
    const Eigen::Matrix<Jet, 6, 1> x0_jet = x0.cast<Jet>();
    const Eigen::Matrix<Jet, 6, 1> x_jet = PropagateKepler<Jet>(x0_jet, Jet(c.dt, 0), kMu);
    Vector6d x, xdot;
    for (int i = 0; i < 6; ++i) {
      x(i) = x_jet(i).a;
      xdot(i) = x_jet(i).v(0);
    }
    Vector6d field;
    field << x.tail<3>(), -kMu * x.head<3>() / std::pow(x.head<3>().norm(), 3);
    EXPECT_TRUE(CompareMatrices(xdot.head<3>(), field.head<3>(), 1e-12, Tolerance::kRelative));
    EXPECT_TRUE(CompareMatrices(xdot.tail<3>(), field.tail<3>(), 1e-12, Tolerance::kRelative));
  }
}

// Oracle: the closed forms of the Stumpff functions evaluated here directly, on either side of
// the series band |psi| = 1, and their limits 1/2, 1/6 at psi -> 0. Tolerance 1e-14 relative: the
// closed form itself is good to ~6 eps / |psi| ~ 1.3e-15 at |psi| = 1 - 1e-9 ... 1.
TEST(Kepler, StumpffSeriesMatchesClosedForm) {
  for (const double psi : {0.999999, -0.999999, 0.5, -0.5, 1.000001, -1.000001}) {
    SCOPED_TRACE(psi);
    double c2 = 0.0, c3 = 0.0;
    kepler_internal::Stumpff(psi, &c2, &c3);
    const double s = std::sqrt(std::abs(psi));
    const double c2_ref = psi > 0 ? (1.0 - std::cos(s)) / psi : (std::cosh(s) - 1.0) / -psi;
    const double c3_ref =
        psi > 0 ? (s - std::sin(s)) / (s * s * s) : (std::sinh(s) - s) / (s * s * s);
    EXPECT_NEAR(c2, c2_ref, 1e-14 * c2_ref);
    EXPECT_NEAR(c3, c3_ref, 1e-14 * c3_ref);
    // The series by reciprocals (the Laguerre-Conway solve's): the same sum with one more
    // rounding per term, 12 terms -> within 1e-15 relative of the division form (a wrong ratio
    // shows at |psi| / 20 or more).
    double c2_r = 0.0, c3_r = 0.0;
    kepler_internal::Stumpff<double, true>(psi, &c2_r, &c3_r);
    EXPECT_NEAR(c2_r, c2, 1e-15 * c2);
    EXPECT_NEAR(c3_r, c3, 1e-15 * c3);
  }
  double c2 = 0.0, c3 = 0.0;
  kepler_internal::Stumpff(0.0, &c2, &c3);
  EXPECT_DOUBLE_EQ(c2, 0.5);
  EXPECT_DOUBLE_EQ(c3, 1.0 / 6.0);
}

// Oracle: the universal propagator on an exactly parabolic state (e = 1 to rounding), where
// PropagateLagrange does not apply, against Barker's equation written out here:
// t = (p D + D^3 / 3) / (2 sqrt(mu)), D = sqrt(p) tan(nu/2), so nu(t) is known. Tolerance 1e-10
// relative as for the other conics.
TEST(Kepler, ParabolaMatchesBarker) {
  const double rp = 7000.0;
  const double p = 2.0 * rp;
  const double nu0 = -90.0 * kDegToRad, nu1 = 60.0 * kDegToRad;
  auto barker_time = [&](double nu) {
    const double d = std::sqrt(p) * std::tan(nu / 2.0);
    return (p * d + d * d * d / 3.0) / (2.0 * std::sqrt(kMu));
  };
  const Vector6d x0 = StateFromElements(rp, 1.0, nu0);
  const Vector6d x1 = StateFromElements(rp, 1.0, nu1);
  const double dt = barker_time(nu1) - barker_time(nu0);
  for (const UniversalSolver solver : kSolvers) {
    SCOPED_TRACE(SolverName(solver));
    const Vector6d x = PropagateKepler(x0, dt, kMu, solver);
    EXPECT_TRUE(CompareMatrices(x.head<3>(), x1.head<3>(), 1e-10, Tolerance::kRelative));
    EXPECT_TRUE(CompareMatrices(x.tail<3>(), x1.tail<3>(), 1e-10, Tolerance::kRelative));
  }
  EXPECT_NEAR(TimeToPeriapsis(x0, kMu), -barker_time(nu0), 1e-9 * std::abs(barker_time(nu0)));
}

TEST(Kepler, RejectsInvalidInput) {
  const Vector6d x0 = StateFromElements(7000.0, 0.1, 0.3);
  Vector6d at_centre = x0;
  at_centre.head<3>().setZero();
  EXPECT_THROW(PropagateKepler(at_centre, 10.0, kMu), std::invalid_argument);
  EXPECT_THROW(PropagateKepler(x0, std::nan(""), kMu), std::invalid_argument);
  EXPECT_THROW(PropagateKepler(x0, 10.0, -1.0), std::invalid_argument);
  EXPECT_THROW(PropagateKepler(at_centre, 10.0, kMu, UniversalSolver::kLaguerreConway),
               std::invalid_argument);
  EXPECT_THROW(PropagateKepler(x0, std::nan(""), kMu, UniversalSolver::kLaguerreConway),
               std::invalid_argument);
  EXPECT_THROW(TimeToRadius(x0, -1.0, kMu), std::invalid_argument);
}

// Oracle: the conic of a state built from (rp, e): p = rp (1 + e), a = rp / (1 - e).
// Tolerance 1e-12 relative: a handful of rounding errors (e = 0.9684 loses ~1/(1-e) ~ 30x in a).
TEST(Kepler, OsculatingConicOfKnownElements) {
  const Vector6d x = StateFromElements(kLunarRp, kLunarE, 123.0 * kDegToRad);
  const OsculatingConic c = OsculatingConic::FromState(x, kMu);
  EXPECT_NEAR(c.e, kLunarE, 1e-12);
  EXPECT_NEAR(c.rp, kLunarRp, 1e-12 * kLunarRp);
  EXPECT_NEAR(c.ra, kLunarRa, 1e-11 * kLunarRa);
  EXPECT_NEAR(c.a, 0.5 * (kLunarRp + kLunarRa), 1e-11 * kLunarRa);
  EXPECT_NEAR(c.p, kLunarRp * (1.0 + kLunarE), 1e-12 * kLunarRp);
  EXPECT_NEAR(c.energy, -kMu / (kLunarRp + kLunarRa), 1e-11 * kMu / (kLunarRp + kLunarRa));
  EXPECT_NEAR(PerigeeRadius(x, kMu), kLunarRp, 1e-12 * kLunarRp);
  EXPECT_NEAR(c.h.norm(), std::sqrt(kMu * c.p), 1e-12 * std::sqrt(kMu * c.p));
}

// Radius and sin(flight-path angle) r.v / (|r||v|) after propagating x by dt with the oracle
// propagator (PropagateKepler for near-parabolic states where Lagrange does not apply).
struct Arrival {
  double r;
  double sin_gamma;
};
Arrival ArriveAfter(const Vector6d& x, double dt) {
  const Vector6d x1 = PropagateLagrange(x, dt, kMu);
  return {x1.head<3>().norm(),
          x1.head<3>().dot(x1.tail<3>()) / (x1.head<3>().norm() * x1.tail<3>().norm())};
}

// Oracle: propagating by the returned time with PropagateLagrange lands at periapsis: r.v = 0
// and r = rp. Tolerances: |sin gamma| <= 1e-9 (gamma grows at ~ the angular rate, ~1e-3 rad/s at
// perigee, so a timing error of 1e-6 s gives 1e-9, ~1e-11 relative of the time); r = rp to 1e-12
// relative (r is stationary there).
TEST(Kepler, TimeToPeriapsisLandsAtPeriapsis) {
  struct PeriCase {
    std::string name;
    double rp, e, nu_deg;
    bool expect_positive;
  };
  const std::vector<PeriCase> cases = {
      {"lunar_return_inbound", kLunarRp, kLunarE, -170.0, true},
      {"ellipse_after_periapsis", 7000.0, 0.1, 30.0, true},
      {"ellipse_e0.9_just_before", 7000.0, 0.9, -5.0, true},
      {"hyperbola_before", 7000.0, 1.5, -100.0, true},
      {"hyperbola_after", 7000.0, 1.5, 60.0, false},
  };
  for (const PeriCase& c : cases) {
    SCOPED_TRACE(c.name);
    const Vector6d x = StateFromElements(c.rp, c.e, c.nu_deg * kDegToRad);
    const double t = TimeToPeriapsis(x, kMu);
    EXPECT_EQ(t > 0.0, c.expect_positive) << t;
    if (c.e < 1.0) {
      EXPECT_LT(t, Period(c.rp, c.e));
    }
    const Arrival arrival = ArriveAfter(x, t);
    EXPECT_NEAR(arrival.sin_gamma, 0.0, 1e-9);
    EXPECT_NEAR(arrival.r, c.rp, 1e-12 * c.rp);
  }
  // After periapsis on an ellipse, the *next* passage: more than half a period away at nu = 30 deg.
  const double t_next = TimeToPeriapsis(StateFromElements(7000.0, 0.1, 30.0 * kDegToRad), kMu);
  EXPECT_GT(t_next, 0.5 * Period(7000.0, 0.1));
}

// Oracle: on conics within 1e-9 ... 1e-6 of parabolic (where PropagateLagrange does not apply and
// E - e sin E would lose ~eps / |1 - e| to cancellation), propagating by TimeToPeriapsis with the
// universal propagator must give r.v = 0 and r = rp. The two share only the Stumpff functions,
// which StumpffSeriesMatchesClosedForm checks independently. Tolerances as in
// TimeToPeriapsisLandsAtPeriapsis; with the eccentric-anomaly formula instead, |sin gamma| here
// reaches ~1e-6.
TEST(Kepler, TimeToPeriapsisNearParabolic) {
  for (const double de : {-1e-6, -1e-8, -1e-9, 1e-9, 1e-8, 1e-6}) {
    for (const double nu_deg : {-120.0, -60.0, -10.0, 45.0}) {
      SCOPED_TRACE("e = 1 + " + std::to_string(de) + ", nu = " + std::to_string(nu_deg));
      const Vector6d x = StateFromElements(7000.0, 1.0 + de, nu_deg * kDegToRad);
      const double t = TimeToPeriapsis(x, kMu);
      if (de < 0.0 && nu_deg > 0.0) continue;  // next periapsis ~a period (> 1e9 s) away
      const Vector6d x1 = PropagateKepler(x, t, kMu);
      EXPECT_NEAR(x1.head<3>().dot(x1.tail<3>()) / (x1.head<3>().norm() * x1.tail<3>().norm()), 0.0,
                  1e-9);
      EXPECT_NEAR(x1.head<3>().norm(), 7000.0, 1e-12 * 7000.0);
    }
  }
}

// Oracle: Kepler's equation from the true anomaly, written out here (E = 2 atan(sqrt((1-e)/(1+e))
// tan(nu/2)), t = (E - e sin E)/n): the time from nu = -170 deg to perigee of the lunar-return
// conic. Tolerance 1e-10 relative (a ~30x loss to 1 - e).
TEST(Kepler, TimeToPeriapsisMatchesKeplersEquation) {
  const double nu = -170.0 * kDegToRad;
  const double ecc_anom =
      2.0 * std::atan(std::sqrt((1.0 - kLunarE) / (1.0 + kLunarE)) * std::tan(nu / 2.0));
  const double period = Period(kLunarRp, kLunarE);
  const double t_since = (ecc_anom - kLunarE * std::sin(ecc_anom)) / (2.0 * kPi / period);
  const double t = TimeToPeriapsis(StateFromElements(kLunarRp, kLunarE, nu), kMu);
  EXPECT_NEAR(t, -t_since, 1e-10 * period);
}

// Checks that the radius along the way from x over (0, t) stays on the side of r_target where it
// starts, sampled at n points (the crossing at t is the first one).
void ExpectNoEarlierCrossing(const Vector6d& x, double t, double r_target, int n = 400) {
  const double side = x.head<3>().norm() - r_target;
  for (int k = 1; k < n; ++k) {
    const double tk = t * k / n;
    const double r = PropagateLagrange(x, tk, kMu).head<3>().norm();
    ASSERT_GT((r - r_target) * side, 0.0) << "crossed at t = " << tk << " before " << t;
  }
}

// Oracle: propagating by the returned time with PropagateLagrange reaches r_target, and no
// sampled earlier time is on the other side of it. Tolerance on the radius 1e-9 relative: the
// radial speed at the crossing is at most ~10 km/s, and the time is good to ~1e-10 relative of
// days, so |dr| ~ 1e-5 ... 1e-6 km on 6500 km.
TEST(Kepler, TimeToRadiusReachesTheRadiusFirst) {
  struct RadiusCase {
    std::string name;
    double rp, e, nu_deg, r_target;
    bool inbound;
  };
  const double r_e01_20 = 7000.0 * 1.1 / (1.0 + 0.1 * std::cos(20.0 * kDegToRad));
  const double r_e01_90 = 7000.0 * 1.1;
  const std::vector<RadiusCase> cases = {
      {"lunar_return_entry", kLunarRp, kLunarE, -170.0, constants::kEntryRadius, true},
      {"lunar_return_near_apogee_outbound", kLunarRp, kLunarE, 150.0, 390000.0, false},
      {"ellipse_next_revolution", 7000.0, 0.1, 30.0, r_e01_20, true},
      {"ellipse_outbound", 7000.0, 0.1, 30.0, r_e01_90, false},
      {"ellipse_below_target_inbound", 7000.0, 0.1, -60.0, r_e01_90, false},
      {"hyperbola_inbound", 7000.0, 1.5, -100.0, 10000.0, true},
      {"hyperbola_outbound", 7000.0, 1.5, 30.0, 50000.0, false},
  };
  for (const RadiusCase& c : cases) {
    SCOPED_TRACE(c.name);
    const Vector6d x = StateFromElements(c.rp, c.e, c.nu_deg * kDegToRad);
    const std::optional<double> t = TimeToRadius(x, c.r_target, kMu);
    ASSERT_TRUE(t.has_value());
    EXPECT_GT(*t, 0.0);
    const Arrival arrival = ArriveAfter(x, *t);
    EXPECT_NEAR(arrival.r, c.r_target, 1e-9 * c.r_target);
    EXPECT_EQ(arrival.sin_gamma < 0.0, c.inbound);
    ExpectNoEarlierCrossing(x, *t, c.r_target);
  }
}

// Oracle: geometry. The conic never reaches radii below periapsis or above apoapsis, and an
// escaping hyperbola past a radius never returns to it. Also: at the radius now, the time is 0.
TEST(Kepler, TimeToRadiusNulloptWhenNeverReached) {
  const Vector6d lunar = StateFromElements(kLunarRp, kLunarE, -170.0 * kDegToRad);
  EXPECT_FALSE(TimeToRadius(lunar, 6400.0, kMu).has_value());    // below perigee 6416 km
  EXPECT_FALSE(TimeToRadius(lunar, 400001.0, kMu).has_value());  // above apogee
  EXPECT_TRUE(TimeToRadius(lunar, 6417.0, kMu).has_value());     // just above perigee
  const Vector6d escaping = StateFromElements(7000.0, 1.5, 60.0 * kDegToRad);
  EXPECT_FALSE(TimeToRadius(escaping, 0.9 * escaping.head<3>().norm(), kMu).has_value());
  const Vector6d hyper_in = StateFromElements(7000.0, 1.5, -100.0 * kDegToRad);
  EXPECT_FALSE(TimeToRadius(hyper_in, constants::kEntryRadius, kMu).has_value());  // rp 7000
  const std::optional<double> now = TimeToRadius(lunar, lunar.head<3>().norm(), kMu);
  ASSERT_TRUE(now.has_value());
  EXPECT_EQ(*now, 0.0);
}

}  // namespace
}  // namespace lincov::models
