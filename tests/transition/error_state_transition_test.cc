#include "transition/error_state_transition.h"

#include <gtest/gtest.h>

#include <array>
#include <boost/math/quadrature/gauss.hpp>
#include <boost/numeric/odeint.hpp>
#include <cmath>
#include <cstdio>
#include <memory>
#include <unsupported/Eigen/MatrixFunctions>

#include "models/constants.h"
#include "models/kepler.h"
#include "models/time_scales.h"
#include "tests/test_util.h"

namespace lincov::transition {
namespace {

using lincov::testing::CompareMatrices;
using lincov::testing::ExpectSecondOrder;
using lincov::testing::TaylorRemainders;
using lincov::testing::Tolerance;
namespace c = lincov::constants;
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kHour = c::kSecondsPerHour;

// A lunar-return-like ellipse (tests/transition/propagator_test.cc's): perigee 6416 km, apogee
// ~400,000 km, started 300,000 km out, inbound, its plane tilted ~26 deg.
Vector6d ReturnLikeState() {
  const double rp = 6416.0, ra = 400000.0;
  const double a = 0.5 * (rp + ra);
  const double r = 300000.0;
  const double v = std::sqrt(c::kGmEarth * (2.0 / r - 1.0 / a));
  const double h = std::sqrt(c::kGmEarth * a * (1.0 - std::pow((ra - rp) / (ra + rp), 2)));
  const double vt = h / r;
  const double vr = -std::sqrt(v * v - vt * vt);
  Vector6d x;
  x << r, 0.0, 0.0, vr, vt * 0.9, vt * 0.43588989;
  return x;
}

// The Earth, Moon and Sun of the lunar return, 1969 (the Moon ~100,000 km from the start).
class ThreeBody : public ::testing::Test {
 protected:
  void SetUp() override {
    t0_ = models::UtcIsoToTdbSeconds("1969-07-22T05:00:00");
    eph_ = std::make_shared<models::EphemerisTable>(t0_ - 86400.0, t0_ + 4 * 86400.0);
    prop_ = std::make_unique<Propagator>(models::PointMassGravity::EarthMoonSun(eph_),
                                         PropagatorOptions{});
    x0_ = ReturnLikeState();
  }
  double t0_{};
  Vector6d x0_;
  std::shared_ptr<models::EphemerisTable> eph_;
  std::unique_ptr<Propagator> prop_;
};

// The oracle of the parameter sensitivities: the nonlinear state at t1 re-propagated with GM of
// the Earth, GM of the Moon and the Moon's position shifted by p = [dmu_E, dmu_M, dr_M, b0]
// (km^3/s^2, km^3/s^2, km, km/s^2; b0 an added acceleration b0 exp(-(t - t0)/tau_b), the
// Gauss-Markov acceleration's mean response), its own acceleration formula (not PointMassGravity's)
// and a FIXED-step RKF78 (60 s): the step sequence does not change with p, so a difference of two
// propagations has only rounding noise (~1e-12 km), not the adaptive controller's ~1e-7 km jitter.
constexpr double kTauAccel = 3.0 * kHour;

Vector6d PropagatePerturbed(const models::EphemerisTable& eph, double t0, const Vector6d& x0,
                            double t1, const Eigen::VectorXd& p) {
  using S = std::array<double, 6>;
  const double mu_e = c::kGmEarth + p(0);
  const double mu_m = c::kGmMoon + p(1);
  const Vector3d dr_m = p.segment<3>(2);
  const Vector3d b0 = p.segment<3>(5);
  auto rhs = [&](const S& s, S& ds, double t) {
    Vector3d rm, rs;
    eph.Positions(t, &rm, &rs);
    rm += dr_m;
    const Vector3d r(s[0], s[1], s[2]);
    const auto third = [&r](const Vector3d& rb, double mu) -> Vector3d {
      const Vector3d d = rb - r;
      return mu * (d / std::pow(d.norm(), 3) - rb / std::pow(rb.norm(), 3));
    };
    const Vector3d a = -mu_e * r / std::pow(r.norm(), 3) + third(rm, mu_m) + third(rs, c::kGmSun) +
                       b0 * std::exp(-(t - t0) / kTauAccel);
    for (int i = 0; i < 3; ++i) {
      ds[i] = s[3 + i];
      ds[3 + i] = a(i);
    }
  };
  S x;
  for (int i = 0; i < 6; ++i) x[i] = x0(i);
  boost::numeric::odeint::runge_kutta_fehlberg78<S> stepper;
  constexpr double kStep = 60.0;  // s
  const int n = static_cast<int>(std::round((t1 - t0) / kStep));
  const double h = (t1 - t0) / n;
  for (int k = 0; k < n; ++k) stepper.do_step(rhs, x, t0 + k * h, h);
  return Eigen::Map<const Vector6d>(x.data());
}

std::vector<ErrorStateDynamics> ConsiderParameters() {
  return {{ErrorStateEffect::kGmCentral, 0, kInf},
          {ErrorStateEffect::kGmMoon, 0, kInf},
          {ErrorStateEffect::kMoonPosition, 0, kInf},
          {ErrorStateEffect::kMoonPosition, 1, kInf},
          {ErrorStateEffect::kMoonPosition, 2, kInf}};
}

// The consider parameters and a Gauss-Markov acceleration on each axis.
std::vector<ErrorStateDynamics> ParametersAndAcceleration() {
  std::vector<ErrorStateDynamics> s = ConsiderParameters();
  for (int axis = 0; axis < 3; ++axis) {
    s.push_back({ErrorStateEffect::kAcceleration, axis, kTauAccel});
  }
  return s;
}

// d x(t1)/d p over 24 h (two segments: the product is part of what is tested) against the
// nonlinear re-propagation: the Taylor remainder |x(p0 + eps dp) - x(p0) - eps J dp| must fall as
// eps^2. Steps: dp = 40 km^3/s^2 (1e-4 of GM), 500 km^3/s^2 (1e-1 of GM: the Moon's pull on this
// arc is nearly linear in its GM, a smaller step leaves the curvature term below the oracle's
// first-order mismatch), 500 km per axis and 1e-8 km/s^2 per axis (~30 km over the arc), eps
// from 1 to 1/8. Measured remainders 1e-4 .. 1e-7
// km, far above the oracle's rounding (~1e-11 km) and the first-order mismatch between the
// adaptive sensitivities and the fixed-step oracle (~1e-10 relative of |J dp| ~ 10 km: ~1e-9 km).
// A wrong sign or a dropped indirect term in da/dp gives order 1.
TEST_F(ThreeBody, ParameterSensitivitiesPassTheTaylorTest) {
  const double t1 = t0_ + 24.0 * kHour;
  const StmTable table(*prop_, t0_, x0_, {t0_ + 10.0 * kHour, t1});
  const ErrorStateTransition tr(table, *prop_, ParametersAndAcceleration(), {});
  ASSERT_EQ(tr.size(), 14);
  const Eigen::MatrixXd phi = tr.Phi(t1, t0_);
  const Eigen::MatrixXd jac = phi.block(0, 6, 6, 8);
  const auto f = [&](const Eigen::VectorXd& p) -> Eigen::VectorXd {
    return PropagatePerturbed(*eph_, t0_, x0_, t1, p);
  };
  constexpr int kP = 8;
  const Eigen::VectorXd p0 = Eigen::VectorXd::Zero(kP);
  Eigen::VectorXd scale(kP);
  scale << 40.0, 500.0, 500.0, 500.0, 500.0, 1e-8, 1e-8, 1e-8;
  // Position (km) and velocity (km/s) in one norm: velocity weighted by 1e4 s.
  Eigen::VectorXd w(6);
  w << 1, 1, 1, 1e4, 1e4, 1e4;
  const std::vector<double> eps = {1.0, 0.5, 0.25, 0.125};
  const char* names[] = {"GM Earth", "GM Moon", "Moon x",  "Moon y",
                         "Moon z",   "accel x", "accel y", "accel z"};
  for (int k = 0; k < kP; ++k) {
    Eigen::VectorXd dp = Eigen::VectorXd::Zero(kP);
    dp(k) = scale(k);
    const auto r = TaylorRemainders(f, p0, jac, dp, w, eps);
    EXPECT_TRUE(ExpectSecondOrder(r, eps, 1.8, 2.2)) << names[k];
    std::printf("%s: |J dp| = %.3e, remainders %.3e %.3e %.3e %.3e\n", names[k],
                w.cwiseProduct(jac * dp).norm(), r[0], r[1], r[2], r[3]);
  }
  // Central differences as well (steps 1/100 of the above: truncation ~1e-4 relative of the
  // curvature term, rounding ~1e-12 km / step): the columns to 1e-6 of each column's size.
  const Eigen::MatrixXd fd = lincov::testing::CentralDifferenceJacobian(f, p0, 0.01 * scale);
  for (int k = 0; k < kP; ++k) {
    EXPECT_TRUE(CompareMatrices(jac.col(k), fd.col(k), 1e-6, Tolerance::kRelative)) << names[k];
  }
  // The x block is the table's, products included, and the p block is the identity.
  EXPECT_TRUE(
      CompareMatrices(phi.topLeftCorner(6, 6), table.Phi(t1, t0_), 1e-14, Tolerance::kRelative));
  EXPECT_TRUE(phi.block(6, 6, 5, 5).isIdentity(0.0));
  EXPECT_TRUE(phi.bottomLeftCorner(8, 6).isZero(0.0));
  const double decay = std::exp(-(t1 - t0_) / kTauAccel);
  EXPECT_NEAR(phi(11, 11), decay, 1e-15);  // exp(-dt1/tau) exp(-dt2/tau) = exp(-dt/tau) to 1 ulp
  EXPECT_EQ(phi(12, 11), 0.0);
}

// Each segment's 6x6 block is the StmTable's segment bit for bit (the same matrix: the engine's
// 6-state results must not move when error states are added); a product over non-adjacent nodes
// is a product of n x n matrices, equal to the table's 6x6 product to rounding (1e-14 relative:
// the zero blocks add exact zeros, the summation order of the two products may differ).
TEST_F(ThreeBody, TrajectoryBlockIsTheStmTables) {
  const StmTable table(*prop_, t0_, x0_, {t0_ + 1.0 * kHour, t0_ + 5.0 * kHour, t0_ + 9.0 * kHour});
  std::vector<ErrorStateDynamics> states = ConsiderParameters();
  states.push_back({ErrorStateEffect::kAcceleration, 1, 3.0 * kHour});
  states.push_back({ErrorStateEffect::kNone, 0, kHour});
  const ErrorStateTransition tr(table, *prop_, states,
                                {{ProcessNoiseInput::Kind::kGaussMarkov, {5, 6}}});
  for (std::size_t k = 0; k + 1 < table.times().size(); ++k) {
    const Eigen::MatrixXd s = tr.Phi(table.times()[k + 1], table.times()[k]);
    EXPECT_TRUE(Matrix6d(s.topLeftCorner(6, 6)) == table.Segment(k)) << "segment " << k;
  }
  const double t3 = table.times().back();
  EXPECT_TRUE(CompareMatrices(tr.Phi(t3, t0_).topLeftCorner(6, 6), table.Phi(t3, t0_), 1e-14,
                              Tolerance::kRelative));
  EXPECT_TRUE(tr.Phi(t0_, t0_).isIdentity(0.0));
  EXPECT_THROW(tr.Phi(t0_, t3), std::invalid_argument);
  EXPECT_THROW(tr.Phi(t3, t0_ + 1.0), std::out_of_range);
}

// Zero gravity (A constant): the white-acceleration double integrator's closed form,
// Q_rr = q dt^3/3, Q_rv = q dt^2/2, Q_vv = q dt (q = 1 km^2/s^3 per axis), over two segments.
// Q is a cubic in t, which RKF78 integrates exactly: 1e-12 relative per block is rounding.
// A bug dropping Q A^T (Q_rr = 0) or the product's Phi Q Phi^T fails by O(1).
TEST(ErrorStateTransition, WhiteAccelerationIsTheDoubleIntegrator) {
  const Propagator prop(models::PointMassGravity(0.0, {}, nullptr), PropagatorOptions{});
  Vector6d x0;
  x0 << 7000.0, 0.0, 0.0, 0.0, 1.0, 0.0;
  const double dt = 6.0 * kHour;
  const StmTable table(prop, 0.0, x0, {2.0 * kHour, dt});
  const ErrorStateTransition tr(table, prop, {},
                                {{ProcessNoiseInput::Kind::kWhiteAcceleration, {}}});
  Matrix6d expected;
  const Matrix3d i3 = Matrix3d::Identity();
  expected << dt * dt * dt / 3.0 * i3, dt * dt / 2.0 * i3, dt * dt / 2.0 * i3, dt * i3;
  EXPECT_TRUE(CompareMatrices(tr.UnitProcessNoise(0, dt, 0.0), expected, 1e-12,
                              Tolerance::kRelativePerBlock));
}

// Van Loan's exponential (exact for constant A; Eigen's matrix exponential, no shared code) on
// zero gravity with a Gauss-Markov acceleration on every axis (tau 1 s, sigma 1) and a
// Gauss-Markov bias (tau 0.5 s): Phi = expm(A dt) and Q from
// expm([-A, L L^T; 0, A^T] dt) = [., F12; 0, F22], Phi = F22^T, Q = Phi F12. Over 3 s (two
// segments): zero gravity has no scale of its own, and at |A dt| ~ 1 the exponential is exact to
// rounding (at |A dt| ~ 1e4, i.e. hours, its exp(-A dt) exp(A dt) cancellation loses ~1e-6).
// Per-block relative 1e-11 covers RKF78 at 1e-12 tolerances. A bug in the closed forms
// (exp(-dt/tau), 1 - exp(-2 dt/tau)), the Q_xb equation or a dropped coupling term fails by
// >= 1e-2.
TEST(ErrorStateTransition, GaussMarkovNoiseMatchesVanLoan) {
  const Propagator prop(models::PointMassGravity(0.0, {}, nullptr), PropagatorOptions{});
  Vector6d x0;
  x0 << 7000.0, 0.0, 0.0, 0.0, 1.0, 0.0;
  const double tau_a = 1.0, tau_b = 0.5;  // s
  const double dt = 3.0;                  // s
  const StmTable table(prop, 0.0, x0, {1.0, dt});
  const std::vector<ErrorStateDynamics> states = {{ErrorStateEffect::kAcceleration, 0, tau_a},
                                                  {ErrorStateEffect::kAcceleration, 1, tau_a},
                                                  {ErrorStateEffect::kAcceleration, 2, tau_a},
                                                  {ErrorStateEffect::kNone, 0, tau_b}};
  const ErrorStateTransition tr(table, prop, states,
                                {{ProcessNoiseInput::Kind::kGaussMarkov, {0, 1, 2}},
                                 {ProcessNoiseInput::Kind::kGaussMarkov, {3}}});
  constexpr int n = 10;
  Eigen::MatrixXd a = Eigen::MatrixXd::Zero(n, n);
  a.block(0, 3, 3, 3).setIdentity();
  a.block(3, 6, 3, 3).setIdentity();
  a.block(6, 6, 3, 3) = -Matrix3d::Identity() / tau_a;
  a(9, 9) = -1.0 / tau_b;
  const auto van_loan = [&](const Eigen::MatrixXd& llt) {
    Eigen::MatrixXd m = Eigen::MatrixXd::Zero(2 * n, 2 * n);
    m.topLeftCorner(n, n) = -a * dt;
    m.topRightCorner(n, n) = llt * dt;
    m.bottomRightCorner(n, n) = a.transpose() * dt;
    const Eigen::MatrixXd f = m.exp();
    const Eigen::MatrixXd phi = f.bottomRightCorner(n, n).transpose();
    return std::make_pair(phi, Eigen::MatrixXd(phi * f.topRightCorner(n, n)));
  };
  Eigen::MatrixXd l_acc = Eigen::MatrixXd::Zero(n, n);
  l_acc.block(6, 6, 3, 3) = 2.0 / tau_a * Matrix3d::Identity();
  Eigen::MatrixXd l_bias = Eigen::MatrixXd::Zero(n, n);
  l_bias(9, 9) = 2.0 / tau_b;
  const auto [phi_acc, q_acc] = van_loan(l_acc);
  const auto [phi_bias, q_bias] = van_loan(l_bias);
  // Compare on the 9 x 9 trajectory-and-acceleration part (3x3 blocks) and the bias alone.
  const Eigen::MatrixXd phi = tr.Phi(dt, 0.0);
  EXPECT_TRUE(CompareMatrices(phi.topLeftCorner(9, 9), phi_acc.topLeftCorner(9, 9), 1e-11,
                              Tolerance::kRelativePerBlock));
  EXPECT_NEAR(phi(9, 9), phi_acc(9, 9), 1e-14);
  const Eigen::MatrixXd q = tr.UnitProcessNoise(0, dt, 0.0);
  EXPECT_TRUE(CompareMatrices(q.topLeftCorner(9, 9), q_acc.topLeftCorner(9, 9), 1e-11,
                              Tolerance::kRelativePerBlock));
  EXPECT_TRUE(q.col(9).isZero(0.0));
  const Eigen::MatrixXd qb = tr.UnitProcessNoise(1, dt, 0.0);
  EXPECT_NEAR(qb(9, 9), q_bias(9, 9), 1e-14);
  EXPECT_NEAR(qb(9, 9), 1.0 - std::exp(-2.0 * dt / tau_b), 1e-15);
  EXPECT_EQ(qb.cwiseAbs().sum(), std::abs(qb(9, 9)));  // the bias reaches no other state
}

// Two-body (A time-varying): the white-acceleration Q against its definition,
// Q(t1, t0) = int_t0^t1 Phi(t1, s) E E^T Phi(t1, s)^T ds (E = [0; I]), with the exact Kepler STM
// (models::KeplerStm, automatic differentiation through Kepler's equation; no shared code) and
// 30-point Gauss-Legendre quadrature on each of 12 sub-intervals of a 12 h inbound arc (the
// integrand is smooth on the scale of the ~40 h period: the quadrature is exact to rounding).
// 1e-8 per block relative covers the integrator's ~1e-10 (rel_tol 1e-12 over 12 h). A bug that
// drops the gravity gradient from the Lyapunov equation (the zero-gravity answer) fails by ~1e-2.
TEST(ErrorStateTransition, TwoBodyWhiteAccelerationMatchesQuadratureOfKeplerStm) {
  const Propagator prop(models::PointMassGravity::EarthOnly(), PropagatorOptions{});
  const Vector6d x0 = ReturnLikeState();
  const double t1 = 12.0 * kHour;
  const StmTable table(prop, 0.0, x0, {4.0 * kHour, t1});
  const ErrorStateTransition tr(table, prop, {},
                                {{ProcessNoiseInput::Kind::kWhiteAcceleration, {}}});
  const Vector6d x1 = models::PropagateLagrange(x0, t1, c::kGmEarth);
  Matrix6d q = Matrix6d::Zero();
  constexpr int kPieces = 12;
  for (int k = 0; k < kPieces; ++k) {
    const double a = t1 * k / kPieces, b = t1 * (k + 1) / kPieces;
    for (int i = 0; i < 6; ++i) {
      for (int j = i; j < 6; ++j) {
        const auto integrand = [&](double s) {
          // Phi(t1, s) = KeplerStm(x(s), t1 - s); x(s) backward from t1 (one conic).
          const Vector6d xs = models::PropagateLagrange(x1, s - t1, c::kGmEarth);
          const Matrix6d phi = models::KeplerStm(xs, t1 - s, c::kGmEarth);
          const Eigen::Matrix<double, 6, 3> g = phi.rightCols<3>();
          return (g * g.transpose())(i, j);
        };
        q(i, j) += boost::math::quadrature::gauss<double, 30>::integrate(integrand, a, b);
        q(j, i) = q(i, j);
      }
    }
  }
  EXPECT_TRUE(
      CompareMatrices(tr.UnitProcessNoise(0, t1, 0.0), q, 1e-8, Tolerance::kRelativePerBlock));
  // The zero-gravity answer is not it: the gradient matters at this size.
  Matrix6d free = Matrix6d::Zero();
  free << t1 * t1 * t1 / 3.0 * Matrix3d::Identity(), t1 * t1 / 2.0 * Matrix3d::Identity(),
      t1 * t1 / 2.0 * Matrix3d::Identity(), t1 * Matrix3d::Identity();
  EXPECT_FALSE(CompareMatrices(free, q, 1e-3, Tolerance::kRelativePerBlock));
}

// Two-body (A time-varying), a Gauss-Markov acceleration on every axis (tau 3 h, unit sigma):
// Phi_xb and Q against their definitions with the exact Kepler STM (no shared code),
//   Phi_xb(t1, s) = int_s^t1 Phi(t1, u) [0; I] exp(-(u - s)/tau) du                 (6x3)
//   Q(t1, t0) = int_t0^t1 M(s) (2/tau) M(s)^T ds,  M(s) = [Phi_xb(t1, s); exp(-(t1 - s)/tau) I]
// by nested 20-point Gauss-Legendre quadrature on 4 pieces each (the integrands are smooth on
// the 3 h scale of tau and the ~40 h period: exact to rounding). 1e-8 per block relative covers
// the integrator's ~1e-10 over 12 h. A Lyapunov equation without the gravity gradient, a Q_xb
// without its -Q_xb/tau term or a wrong PSD (sigma^2/tau) fails by >= 1e-2.
TEST(ErrorStateTransition, TwoBodyGaussMarkovAccelerationMatchesNestedQuadrature) {
  const Propagator prop(models::PointMassGravity::EarthOnly(), PropagatorOptions{});
  const Vector6d x0 = ReturnLikeState();
  const double t1 = 12.0 * kHour, tau = 3.0 * kHour;
  const StmTable table(prop, 0.0, x0, {5.0 * kHour, t1});
  std::vector<ErrorStateDynamics> states;
  for (int axis = 0; axis < 3; ++axis)
    states.push_back({ErrorStateEffect::kAcceleration, axis, tau});
  const ErrorStateTransition tr(table, prop, states,
                                {{ProcessNoiseInput::Kind::kGaussMarkov, {0, 1, 2}}});
  const Vector6d x1 = models::PropagateLagrange(x0, t1, c::kGmEarth);
  using Gauss = boost::math::quadrature::gauss<double, 20>;
  constexpr int kPieces = 4;
  // int_a^b f (f: a matrix-valued function of time) on kPieces pieces.
  const auto integrate = [](const auto& f, double a, double b) {
    using M = decltype(f(a));
    M sum = M::Zero();
    for (int k = 0; k < kPieces; ++k) {
      const double lo = a + (b - a) * k / kPieces, hi = a + (b - a) * (k + 1) / kPieces;
      const double half = 0.5 * (hi - lo), mid = 0.5 * (hi + lo);
      for (std::size_t i = 0; i < Gauss::abscissa().size(); ++i) {
        const double xi = Gauss::abscissa()[i], wi = Gauss::weights()[i];
        sum += wi * half * f(mid + half * xi);
        if (xi != 0.0) sum += wi * half * f(mid - half * xi);
      }
    }
    return sum;
  };
  // Phi(t1, u).rightCols<3>() by the Kepler STM from x(u) (one conic, backward from t1).
  const auto phi_v = [&](double u) -> Eigen::Matrix<double, 6, 3> {
    const Vector6d xu = models::PropagateLagrange(x1, u - t1, c::kGmEarth);
    return models::KeplerStm(xu, t1 - u, c::kGmEarth).rightCols<3>();
  };
  const auto phi_xb = [&](double s) -> Eigen::Matrix<double, 6, 3> {
    return integrate(
        [&](double u) -> Eigen::Matrix<double, 6, 3> {
          return phi_v(u) * std::exp(-(u - s) / tau);
        },
        s, t1);
  };
  const Eigen::Matrix<double, 9, 9> q = integrate(
      [&](double s) -> Eigen::Matrix<double, 9, 9> {
        Eigen::Matrix<double, 9, 3> m;
        m << phi_xb(s), std::exp(-(t1 - s) / tau) * Matrix3d::Identity();
        return (2.0 / tau) * m * m.transpose();
      },
      0.0, t1);
  const Eigen::MatrixXd phi = tr.Phi(t1, 0.0);
  EXPECT_TRUE(CompareMatrices(Eigen::MatrixXd(phi.topRightCorner(6, 3)),
                              Eigen::MatrixXd(phi_xb(0.0)), 1e-8, Tolerance::kRelativePerBlock));
  EXPECT_TRUE(
      CompareMatrices(tr.UnitProcessNoise(0, t1, 0.0), q, 1e-8, Tolerance::kRelativePerBlock));
}

// The time-varying case with every kind of coupling (the Moon's position, GM, a Gauss-Markov
// acceleration): a transition over the nodes {t0, t1, t2} composed by products equals one
// integrated directly over {t0, t2} (the semigroup law the engine relies on; an independent
// integration path). 1e-9 per block relative: two adaptive integrations at rel_tol 1e-12 over
// 20 h. A sign error in A_xx in either the Phi_xp or the Lyapunov equation breaks the law by
// O(1).
TEST_F(ThreeBody, SegmentsComposeAsOneIntegration) {
  const double t1 = t0_ + 7.0 * kHour, t2 = t0_ + 20.0 * kHour;
  const StmTable fine(*prop_, t0_, x0_, {t1, t2});
  const StmTable coarse(*prop_, t0_, x0_, {t2});
  std::vector<ErrorStateDynamics> states = ConsiderParameters();
  for (int axis = 0; axis < 3; ++axis) {
    states.push_back({ErrorStateEffect::kAcceleration, axis, 4.0 * kHour});
  }
  const std::vector<ProcessNoiseInput> noises = {{ProcessNoiseInput::Kind::kGaussMarkov, {5, 6, 7}},
                                                 {ProcessNoiseInput::Kind::kWhiteAcceleration, {}}};
  const ErrorStateTransition a(fine, *prop_, states, noises);
  const ErrorStateTransition b(coarse, *prop_, states, noises);
  // Compare the x rows against the states' columns, column by column (mixed units).
  const Eigen::MatrixXd pa = a.Phi(t2, t0_), pb = b.Phi(t2, t0_);
  for (int j = 0; j < a.size(); ++j) {
    EXPECT_TRUE(
        CompareMatrices(pa.col(j).head<3>(), pb.col(j).head<3>(), 1e-9, Tolerance::kRelative))
        << "column " << j;
    EXPECT_TRUE(CompareMatrices(pa.col(j).segment<3>(3), pb.col(j).segment<3>(3), 1e-9,
                                Tolerance::kRelative))
        << "column " << j;
  }
  for (int s = 0; s < 2; ++s) {
    const Eigen::MatrixXd qa = a.UnitProcessNoise(s, t2, t0_), qb = b.UnitProcessNoise(s, t2, t0_);
    if (s == 1) {
      EXPECT_TRUE(CompareMatrices(qa.topLeftCorner(6, 6), qb.topLeftCorner(6, 6), 1e-9,
                                  Tolerance::kRelativePerBlock));
      continue;
    }
    Eigen::MatrixXd qa9(9, 9), qb9(9, 9);
    qa9 << qa.topLeftCorner(6, 6), qa.block(0, 11, 6, 3), qa.block(11, 0, 3, 6),
        qa.block(11, 11, 3, 3);
    qb9 << qb.topLeftCorner(6, 6), qb.block(0, 11, 6, 3), qb.block(11, 0, 3, 6),
        qb.block(11, 11, 3, 3);
    EXPECT_TRUE(CompareMatrices(qa9, qb9, 1e-9, Tolerance::kRelativePerBlock));
    // Symmetric PSD (the x and acceleration rows; the other states' rows are zero).
    EXPECT_TRUE(qa == qa.transpose());
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(qa9);
    EXPECT_GT(eig.eigenvalues().minCoeff(), -1e-12 * eig.eigenvalues().maxCoeff());
  }
}

// Bad models are refused with what is wrong.
TEST(ErrorStateTransition, RefusesModelsItCannotIntegrate) {
  const Propagator prop(models::PointMassGravity::EarthOnly(), PropagatorOptions{});
  const StmTable table(prop, 0.0, ReturnLikeState(), {kHour});
  EXPECT_THROW(ErrorStateTransition(table, prop, {{ErrorStateEffect::kGmMoon, 0, kInf}}, {}),
               std::invalid_argument);  // no Moon in the gravity
  EXPECT_THROW(ErrorStateTransition(table, prop, {{ErrorStateEffect::kAcceleration, 3, kInf}}, {}),
               std::invalid_argument);  // axis
  EXPECT_THROW(ErrorStateTransition(table, prop, {{ErrorStateEffect::kNone, 0, 0.0}}, {}),
               std::invalid_argument);  // tau
  EXPECT_THROW(ErrorStateTransition(table, prop, {{ErrorStateEffect::kNone, 0, kInf}},
                                    {{ProcessNoiseInput::Kind::kGaussMarkov, {0}}}),
               std::invalid_argument);  // a constant driven by noise
  EXPECT_THROW(ErrorStateTransition(table, prop, {{ErrorStateEffect::kNone, 0, kHour}},
                                    {{ProcessNoiseInput::Kind::kGaussMarkov, {1}}}),
               std::invalid_argument);  // not a state
}

}  // namespace
}  // namespace lincov::transition
