#include "lincov/engine/process_noise.h"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

#include "tests/test_util.h"

namespace lincov {
namespace {

using Eigen::MatrixXd;
using lincov::testing::CompareMatrices;
using lincov::testing::Tolerance;

// Oracle: the closed form of a white acceleration on a double integrator, per axis,
//   Phi = [1 dt; 0 1],  Q_d = q [dt^3/3, dt^2/2; dt^2/2, dt],
// for an hour's step (km, km/s; q = 1e-12 km^2/s^3), where the blocks of Van Loan's matrix span
// 3600 (dt) to 4e-9 (q dt). Tolerance 1e-12 relative per entry: the Pade exponential of a
// nilpotent matrix is exact up to the rounding of scaling and squaring (measured 6e-14, the
// squarings of a matrix whose entries span 1e12). Fails for: Q_d read as F12 without the Phi
// factor, Phi taken as F22 rather than its transpose (an error of the sign of dt in the
// off-diagonal), q dt written as q.
TEST(ProcessNoise, DoubleIntegratorClosedForm) {
  const double dt = 3600.0, q = 1e-12;
  MatrixXd A = MatrixXd::Zero(2, 2);
  A(0, 1) = 1.0;
  MatrixXd lqlt = MatrixXd::Zero(2, 2);
  lqlt(1, 1) = q;
  const DiscreteProcessNoise d = VanLoanProcessNoise(A, lqlt, dt);
  MatrixXd phi(2, 2), qd(2, 2);
  phi << 1.0, dt, 0.0, 1.0;
  qd << q * dt * dt * dt / 3.0, q * dt * dt / 2.0, q * dt * dt / 2.0, q * dt;
  EXPECT_TRUE(CompareMatrices(d.phi, phi, 1e-12, Tolerance::kRelative));
  for (int i = 0; i < 2; ++i)
    for (int j = 0; j < 2; ++j) EXPECT_NEAR(d.q(i, j), qd(i, j), 1e-12 * std::abs(qd(i, j)));
}

// Oracle: the first-order Gauss-Markov state dx/dt = -x/tau + w, PSD 2 sigma^2/tau (steady-state
// variance sigma^2): Phi = exp(-dt/tau), Q_d = sigma^2 (1 - exp(-2 dt/tau)), for steps from
// 0.01 tau to 10 tau (5 arcsec, tau = 2 h). Tolerance 1e-12 relative (measured 3e-16). Also the
// three-axis case with different time constants (diagonal: each axis its own closed form). Fails
// for: Q_c taken as sigma^2 (the factor 2/tau), the exponential's sign of A.
TEST(ProcessNoise, GaussMarkovClosedForm) {
  const double sigma = 5.0 * 4.84813681109536e-6, tau = 7200.0;
  for (double dt : {72.0, 3600.0, 7200.0, 72000.0}) {
    const DiscreteProcessNoise d =
        VanLoanProcessNoise(MatrixXd::Constant(1, 1, -1.0 / tau),
                            MatrixXd::Constant(1, 1, 2.0 * sigma * sigma / tau), dt);
    EXPECT_NEAR(d.phi(0, 0), std::exp(-dt / tau), 1e-12) << dt;
    const double qd = sigma * sigma * -std::expm1(-2.0 * dt / tau);
    EXPECT_NEAR(d.q(0, 0), qd, 1e-12 * qd) << dt;
  }
  const Eigen::Vector3d taus(600.0, 7200.0, 86400.0);
  MatrixXd A = MatrixXd::Zero(3, 3), lqlt = MatrixXd::Zero(3, 3);
  for (int i = 0; i < 3; ++i) {
    A(i, i) = -1.0 / taus(i);
    lqlt(i, i) = 2.0 * sigma * sigma / taus(i);
  }
  const DiscreteProcessNoise d = VanLoanProcessNoise(A, lqlt, 3600.0);
  for (int i = 0; i < 3; ++i) {
    const double qd = sigma * sigma * -std::expm1(-2.0 * 3600.0 / taus(i));
    EXPECT_NEAR(d.q(i, i), qd, 1e-12 * qd) << i;
    EXPECT_NEAR(d.phi(i, i), std::exp(-3600.0 / taus(i)), 1e-12) << i;
    for (int j = 0; j < 3; ++j) {
      if (j != i) {
        EXPECT_EQ(d.q(i, j), 0.0);
      }
    }
  }
}

// A zero step is the identity and no noise; bad sizes and steps are refused with what was given.
TEST(ProcessNoise, ZeroStepAndBadInput) {
  MatrixXd A = MatrixXd::Zero(2, 2);
  A(0, 1) = 1.0;
  const DiscreteProcessNoise d = VanLoanProcessNoise(A, MatrixXd::Identity(2, 2), 0.0);
  EXPECT_EQ(d.phi, MatrixXd::Identity(2, 2));
  EXPECT_EQ(d.q, MatrixXd::Zero(2, 2));
  try {
    VanLoanProcessNoise(A, MatrixXd::Identity(3, 3), 1.0);
    ADD_FAILURE() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("A is 2x2 and L Q_c L^T 3x3"), std::string::npos)
        << e.what();
  }
  EXPECT_THROW(VanLoanProcessNoise(A, MatrixXd::Identity(2, 2), -1.0), std::invalid_argument);
  EXPECT_THROW(VanLoanProcessNoise(A, MatrixXd::Identity(2, 2), std::nan("")),
               std::invalid_argument);
}

}  // namespace
}  // namespace lincov
