#include "lincov/mars_approach/mars_approach_reference.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>

#include "lincov/mars_approach/mars_approach_config.h"
#include "models/approach_guidance.h"
#include "models/constants.h"
#include "models/ephemeris.h"
#include "models/kepler.h"
#include "models/time_scales.h"
#include "reports/figure.h"
#include "tests/lincov/mars_approach/mars_approach_test_util.h"
#include "tests/models/low_precision_ephemeris.h"
#include "tests/test_util.h"
#include "transition/stm_table.h"

namespace lincov {
namespace {

namespace c = constants;
using testing::SmallMarsConfig;
using testing::SmallMarsResults;
using testing::SmallMarsRow;

// --- Ephemeris addition ---

// Independent oracles (no ERFA): the heliocentric Earth is minus Meeus's low-accuracy geometric
// Sun (tests/models/low_precision_ephemeris.h: 24 arcsec and 6e-5 au at worst over 1965-1971;
// bounds 1 arcmin and 1e-4 au as in ephemeris_test); Mars from Standish's approximate Keplerian
// elements for 1800-2050 (JPL "Approximate Positions of the Planets", Table 1, J2000 ecliptic;
// errors for Mars up to ~1 arcmin heliocentric), bound 3 arcmin; and Mars between perihelion 1.381
// and aphelion 1.666 AU. (The former check, eraEpv00 against -SunStateErfa, compared one ERFA call
// with itself.) A frame error in PlanetHeliocentricErfa (ecliptic axes, as eraPlan94 is not) moves
// Mars by degrees.
TEST(MarsApproachReferenceTest, PlanetHeliocentricErfa) {
  const double t = models::UtcIsoToTdbSeconds("1971-11-14T00:00:00");
  const auto angle_arcmin = [](const Vector3d& a, const Vector3d& b) {
    return std::atan2(a.cross(b).norm(), a.dot(b)) / c::kDegToRad * 60.0;
  };
  const models::BodyState earth = models::PlanetHeliocentricErfa(3, t);
  const Vector3d earth_meeus = -lincov::testing::LowPrecisionSun(t);
  EXPECT_LT(angle_arcmin(earth.r, earth_meeus), 1.0);
  EXPECT_NEAR(earth.r.norm() / c::kAuKm, earth_meeus.norm() / c::kAuKm, 1e-4);

  // Standish's elements: a (au), e, I, L, long. perihelion, long. node (deg), and rates per
  // Julian century.
  const double T = lincov::testing::meeus::Centuries(t);
  const double a = 1.52371034 + 0.00001847 * T;
  const double e = 0.09339410 + 0.00007882 * T;
  const double inc = (1.84969142 - 0.00813131 * T) * c::kDegToRad;
  const double mean_lon = (-4.55343205 + 19140.30268499 * T) * c::kDegToRad;
  const double peri = (-23.94362959 + 0.44441088 * T) * c::kDegToRad;
  const double node = (49.55953891 - 0.29257343 * T) * c::kDegToRad;
  const double m_anom = std::remainder(mean_lon - peri, 2.0 * c::kPi);
  double big_e = m_anom + e * std::sin(m_anom);
  for (int i = 0; i < 30; ++i) {  // Newton on Kepler's equation: converged to 1e-16 in < 6
    big_e -= (big_e - e * std::sin(big_e) - m_anom) / (1.0 - e * std::cos(big_e));
  }
  const Vector3d orbital(a * (std::cos(big_e) - e), a * std::sqrt(1 - e * e) * std::sin(big_e),
                         0.0);
  const Eigen::Matrix3d to_ecliptic =
      (Eigen::AngleAxisd(node, Vector3d::UnitZ()) * Eigen::AngleAxisd(inc, Vector3d::UnitX()) *
       Eigen::AngleAxisd(peri - node, Vector3d::UnitZ()))
          .toRotationMatrix();
  constexpr double kObliquityJ2000Arcsec = 84381.448;  // IAU 1976, J2000 (Standish's frame)
  const Vector3d mars_standish =
      Eigen::AngleAxisd(kObliquityJ2000Arcsec * lincov::testing::meeus::kArcsec,
                        Vector3d::UnitX()) *
      (to_ecliptic * orbital);
  const Vector3d mars = models::PlanetHeliocentricErfa(4, t).r;
  std::printf("Earth vs Meeus %.2f arcmin, Mars vs Standish %.2f arcmin\n",
              angle_arcmin(earth.r, earth_meeus), angle_arcmin(mars, mars_standish));
  EXPECT_LT(angle_arcmin(mars, mars_standish), 3.0);
  const double r_mars = mars.norm() / c::kAuKm;
  EXPECT_NEAR(r_mars, mars_standish.norm(), 1e-3);
  EXPECT_GT(r_mars, 1.38);
  EXPECT_LT(r_mars, 1.67);
  EXPECT_THROW(models::PlanetHeliocentricErfa(9, t), std::invalid_argument);
}

// --- The nominal approach ---

// V_inf is such that the hyperbola is at the SOI radius 2.2 days before periapsis: checked with
// the conic utilities of models/kepler.h (independent of the closed-form time used to solve).
// 1e-6 relative: the V_inf root is closed to 1e-15, the propagator to ~1e-12.
TEST(MarsApproachReferenceTest, NominalHyperbolaMeetsTheSeedsGeometry) {
  const MarsApproachConfig cfg = SmallMarsConfig();
  const MarsApproachNominal n = BuildMarsApproachNominal(cfg);
  const Vector6d x_soi = n.StateBefore(2.2 * c::kSecondsPerDay);
  EXPECT_NEAR(x_soi.head<3>().norm(), 570000.0, 1e-6 * 570000.0);
  EXPECT_NEAR(models::TimeToPeriapsis(x_soi, n.mu), 2.2 * c::kSecondsPerDay, 1e-3);
  EXPECT_NEAR(models::PerigeeRadius(x_soi, n.mu), 4388.0, 1e-6);
  // The Sun 54.73 deg out of the orbit plane (Fig. 12), the asymptote along the incoming V.
  const Vector3d h = x_soi.head<3>().cross(x_soi.tail<3>()).normalized();
  EXPECT_NEAR(std::asin(h.dot(n.sun_hat)) * c::kRadToDeg, 54.73, 1e-9);
  const Vector6d x_far = n.StateBefore(300.0 * c::kSecondsPerDay);
  EXPECT_GT(x_far.tail<3>().normalized().dot(n.asymptote_hat), std::cos(0.5 * c::kDegToRad));
  EXPECT_NEAR(n.v_inf_kms, 2.9, 0.1);  // the SOI is ~190 000 s from periapsis at ~3 km/s
}
// --- The flow's STM (transition::Propagator's variational equations) ---

/// The final-midcourse flow of the setup to tb (s before periapsis) as a function of the
/// midcourse state (6 -> 6, km, km/s): what W linearises.
struct MidcourseFlow {
  const mars::ApproachSetup& setup;
  double tb;
  Eigen::VectorXd operator()(const Eigen::VectorXd& x0) const {
    return Eigen::VectorXd(setup.Flow(setup.t_mc, Vector6d(x0), tb));
  }
};

/// The STM against the flow itself, two-body and with the Sun, at T_p = 2.2, 1 and 0.5 days:
/// (1) central differences of the propagation (the STM the scenario used before, with its
/// velocity step 1e-5 km/s, and 10 km in position): the truncation cancels to second order (the
/// third-order term ~ (h / r)^2 < 1e-9 relative), the integration noise (~1e-7 km, not smooth in
/// x0) over 2h is ~1e-7 km / 2e-5 km/s ~ 1e-2 s on Phi2 entries ~1e5..1e6 s, and ~5e-9 on Phi1
/// entries ~1: ~1e-7 relative; 1e-6 of the largest entry of the unit-free STM (km and km per
/// span, transition::NondimensionalStm; a 1e-2 km position step, noise / 2h ~ 2e-5, fails it:
/// the differences, not the STM, are the noisy side);
/// (2) Taylor remainders |f(x + e dx) - f(x) - e Phi dx| of a seed-sized deviation (5 km,
/// 1 m/s) fall as e^2 (observed order in [1.8, 2.2]) for e = 4 ... 0.5: the second-order term is
/// ~|dv t|^2 / r ~ 1 km there, far above the integration noise (~1e-4 km); a wrong column, sign
/// or unit in Phi leaves a first-order remainder (order ~1).
TEST(MarsApproachReferenceTest, StmMatchesCentralDifferencesAndPassesTaylorTest) {
  for (const bool sun : {false, true}) {
    MarsApproachConfig cfg = SmallMarsConfig();
    cfg.sun_third_body = sun;
    const MarsApproachNominal nominal = BuildMarsApproachNominal(cfg);
    const mars::ApproachSetup setup(cfg, nominal);
    for (const double days : {2.2, 1.0, 0.5}) {
      const MidcourseFlow flow{setup, days * c::kSecondsPerDay};
      const Matrix6d phi = setup.StmFromMidcourse(flow.tb);
      Eigen::VectorXd h(6);
      h << 10.0, 10.0, 10.0, 1e-5, 1e-5, 1e-5;
      const Eigen::MatrixXd fd =
          testing::CentralDifferenceJacobian(flow, Eigen::VectorXd(setup.x_mc), h);
      const double span = setup.t_mc - flow.tb;
      EXPECT_TRUE(testing::CompareMatrices(transition::NondimensionalStm(phi, span),
                                           transition::NondimensionalStm(Matrix6d(fd), span), 1e-6,
                                           testing::Tolerance::kRelative))
          << (sun ? "Sun, " : "two-body, ") << days << " days";
      Eigen::VectorXd dx(6);
      dx << 3.0, -4.0, 0.0, 0.6e-3, 0.0, -0.8e-3;  // 5 km, 1 m/s
      Eigen::VectorXd w(6);
      w << 1.0, 1.0, 1.0, 0.0, 0.0, 0.0;  // the position at tb, km
      const std::vector<double> eps = {4.0, 2.0, 1.0, 0.5};
      const std::vector<double> r = testing::TaylorRemainders(flow, Eigen::VectorXd(setup.x_mc),
                                                              Eigen::MatrixXd(phi), dx, w, eps);
      EXPECT_TRUE(testing::ExpectSecondOrder(r, eps, 1.8, 2.2))
          << (sun ? "Sun, " : "two-body, ") << days << " days";
    }
  }
}

// Two-body, the STM against the exact Kepler STM (models::KeplerStm: automatic differentiation
// of the universal-variable solution, no integration). RKF78 at rel_tol 1e-12 over the 10 days
// (~1e2 steps) leaves ~1e-10 relative in Phi; 1e-8 per 3x3 block.
TEST(MarsApproachReferenceTest, TwoBodyStmIsTheKeplerStm) {
  const MarsApproachConfig cfg = SmallMarsConfig();
  const MarsApproachNominal nominal = BuildMarsApproachNominal(cfg);
  const mars::ApproachSetup setup(cfg, nominal);
  for (const double days : {2.2, 1.0, 0.5}) {
    const double tb = days * c::kSecondsPerDay;
    EXPECT_TRUE(testing::CompareMatrices(setup.StmFromMidcourse(tb),
                                         models::KeplerStm(setup.x_mc, setup.t_mc - tb, nominal.mu),
                                         1e-8, testing::Tolerance::kRelativePerBlock))
        << days << " days";
  }
}

// The setup's evaluation times: the Table I times and the sweep time, decreasing (forward in
// time), each once; EvalIndex finds each.
TEST(MarsApproachReferenceTest, EvaluationTimesAreDecreasingAndFound) {
  MarsApproachConfig cfg = SmallMarsConfig();
  cfg.t_p_days = {0.5, 2.2, 1.0};  // the sweep's 1 day repeated
  const MarsApproachNominal nominal = BuildMarsApproachNominal(cfg);
  const mars::ApproachSetup setup(cfg, nominal);
  ASSERT_EQ(setup.eval.size(), 3u);
  EXPECT_EQ(setup.eval[0], 2.2 * c::kSecondsPerDay);
  EXPECT_EQ(setup.eval[2], 0.5 * c::kSecondsPerDay);
  EXPECT_EQ(setup.EvalIndex(1.0), 1u);
  EXPECT_EQ(setup.EvalIndex(0.5), 2u);
}

}  // namespace
}  // namespace lincov
