#include "lincov/engine/covariance_events.h"

#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <Eigen/QR>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>

#include "lincov/sampling/psd_check.h"
#include "models/constants.h"
#include "models/kepler.h"
#include "tests/test_random.h"
#include "tests/test_util.h"

namespace lincov {
namespace {

using testing::CompareMatrices;
using testing::RandomMatrix;
using testing::SeedTestRandom;
using testing::Tolerance;

constexpr double kEps = std::numeric_limits<double>::epsilon();

/// A random rotation (orthogonal 6x6) from the QR of a random matrix (tests/test_random.h:
/// deterministic on every C library).
Matrix6d RandomRotation() {
  return Eigen::HouseholderQR<Matrix6d>(RandomMatrix<Matrix6d>()).householderQ();
}

/// V diag(lambda) V^T with a random rotation V: a covariance with known eigenvalues.
Matrix6d CovarianceWithEigenvalues(const Vector6d& lambda) {
  const Matrix6d v = RandomRotation();
  return Symmetrize(v * lambda.asDiagonal() * v.transpose());
}

/// A random symmetric positive definite n x n matrix with eigenvalues in [lo, hi].
template <int N>
Eigen::Matrix<double, N, N> RandomSpd(double lo, double hi) {
  using M = Eigen::Matrix<double, N, N>;
  using V = Eigen::Matrix<double, N, 1>;
  const M q = Eigen::HouseholderQR<M>(RandomMatrix<M>()).householderQ();
  const V lambda = lo + (hi - lo) * 0.5 * (RandomMatrix<V>().array() + 1.0);
  const M m = q * lambda.asDiagonal() * q.transpose();
  return 0.5 * (m + m.transpose());
}

double MinEigenvalue(const Matrix6d& m) {
  return Eigen::SelfAdjointEigenSolver<Matrix6d>(Symmetrize(m), Eigen::EigenvaluesOnly)
      .eigenvalues()(0);
}
double MaxEigenvalue(const Matrix6d& m) {
  return Eigen::SelfAdjointEigenSolver<Matrix6d>(Symmetrize(m), Eigen::EigenvaluesOnly)
      .eigenvalues()(5);
}

// ---------------------------------------------------------------------------------------------
// (C1) propagation.

TEST(CovarianceEventsTest, PropagateIsPhiMPhiTransposeBySums) {
  SeedTestRandom(11);
  const Matrix6d phi = RandomMatrix<Matrix6d>() * 3.0;
  const Matrix6d m0 = RandomSpd<6>(0.1, 10.0);
  // Oracle: the double sum (Phi M Phi^T)_ij = sum_kl Phi_ik M_kl Phi_jl written out.
  Matrix6d expected = Matrix6d::Zero();
  for (int i = 0; i < 6; ++i)
    for (int j = 0; j < 6; ++j)
      for (int k = 0; k < 6; ++k)
        for (int l = 0; l < 6; ++l) expected(i, j) += phi(i, k) * m0(k, l) * phi(j, l);
  Matrix6d m = m0;
  PropagateCovariance(phi, &m);
  // Two different summation orders of 36 terms of size <= |Phi|^2 |M| ~ 9 x 10 x 36: rounding
  // ~ 36 eps relative to the largest entry; 1e-13 relative leaves a 10x margin.
  EXPECT_TRUE(CompareMatrices(m, expected, 1e-13, Tolerance::kRelative));
  EXPECT_EQ((m - m.transpose()).cwiseAbs().maxCoeff(), 0.0);  // symmetrised exactly
}

// ---------------------------------------------------------------------------------------------
// (C2) observation.

TEST(CovarianceEventsTest, JosephEqualsStandardFormWhenWellConditioned) {
  SeedTestRandom(21);
  const Matrix6d p0 = RandomSpd<6>(0.5, 5.0);
  const Matrix36d H = RandomMatrix<Matrix36d>();
  const Matrix3d Q = RandomSpd<3>(0.2, 2.0);
  Matrix6d p_joseph = p0, p_standard = p0;
  const Matrix63d K = ObserveJoseph(H, Q, &p_joseph);
  ObserveStandard(H, Q, &p_standard);
  // Condition numbers <= 10 for P and Q and O(1) entries: both forms are accurate to ~100 eps
  // relative; 1e-12 relative is the brief's bound with a margin of ~50.
  EXPECT_TRUE(CompareMatrices(p_joseph, p_standard, 1e-12, Tolerance::kRelative));
  // The gain is the textbook one, P H^T (H P H^T + Q)^-1 by an explicit inverse (oracle only).
  const Matrix63d k_expected = p0 * H.transpose() * (H * p0 * H.transpose() + Q).inverse();
  EXPECT_TRUE(CompareMatrices(K, k_expected, 1e-12, Tolerance::kRelative));
}

TEST(CovarianceEventsTest, JosephMatchesInformationForm) {
  SeedTestRandom(22);
  const Matrix6d p0 = RandomSpd<6>(0.3, 3.0);
  const Matrix36d H = RandomMatrix<Matrix36d>() * 2.0;
  const Matrix3d Q = RandomSpd<3>(0.1, 1.0);
  Matrix6d p = p0;
  ObserveJoseph(H, Q, &p);
  // Independent formula: P+^-1 = P-^-1 + H^T Q^-1 H (full-rank P-).
  const Matrix6d info = p0.inverse() + H.transpose() * Q.inverse() * H;
  // P+^-1 has condition ~ 1e2 here; inverses lose ~ cond x eps ~ 2e-14 relative each:
  // 1e-11 relative leaves a margin of ~100.
  EXPECT_TRUE(CompareMatrices(p.inverse(), info, 1e-11, Tolerance::kRelative));
}

TEST(CovarianceEventsTest, ScalarMeasurementGivesPqOverPPlusQ) {
  // Direct measurements of x, y, z (H = [I 0]) of a state with diagonal P: each axis is a
  // 1-D problem, p+ = p q / (p + q), gain p / (p + q); velocity untouched.
  Vector6d p_diag;
  p_diag << 4.0, 0.25, 9.0, 1e-2, 2e-2, 3e-2;
  const Eigen::Vector3d q(1.0, 0.75, 1e-4);
  Matrix6d P = p_diag.asDiagonal();
  Matrix36d H = Matrix36d::Zero();
  H.leftCols<3>() = Matrix3d::Identity();
  const Matrix63d K = ObserveJoseph(H, q.asDiagonal(), &P);
  for (int i = 0; i < 3; ++i) {
    const double p = p_diag(i);
    // A handful of roundings in a 6x9 Gram product: 1e-14 relative.
    EXPECT_NEAR(P(i, i), p * q(i) / (p + q(i)), 1e-14 * p) << "axis " << i;
    EXPECT_NEAR(K(i, i), p / (p + q(i)), 1e-14) << "axis " << i;
  }
  Matrix6d expected = Matrix6d::Zero();
  for (int i = 0; i < 3; ++i) expected(i, i) = p_diag(i) * q(i) / (p_diag(i) + q(i));
  expected.bottomRightCorner<3, 3>() = p_diag.tail<3>().asDiagonal();
  // Off-diagonals are exactly zero in exact arithmetic; eigenvector rounding leaves ~eps x 9.
  EXPECT_TRUE(CompareMatrices(P, expected, 1e-14, Tolerance::kRelative));
}

// ObserveScalarAlong against the full Joseph update it reads out (its own code path: gain by
// triangular solves, P+ as a Gram matrix): slope = g.K and variance_after = g^T P+ g, for a
// noisy and for an exact observation (q = 0, the Mars approach's regression of r_p on D), on a
// covariance with eigenvalues over six decades. 1e-12 relative: a few roundings of sums over six
// terms whose size is at most the largest eigenvalue (1e2), against results >= 1e-4 of it.
TEST(CovarianceEventsTest, ScalarObservationAlongEqualsTheJosephUpdateReadAlongG) {
  SeedTestRandom(23);
  Vector6d lambda;
  lambda << 1e2, 30.0, 5.0, 1.0, 0.2, 1e-4;
  const Matrix6d P = CovarianceWithEigenvalues(lambda);
  const Vector6d a = RandomMatrix<Vector6d>(), g = RandomMatrix<Vector6d>();
  for (const double q : {0.7, 0.0}) {
    Matrix6d joseph = P;
    const Vector6d k = ObserveJosephScalar(a.transpose(), q, &joseph);
    const ScalarObservationMoments m = ObserveScalarAlong(a, q, g, P);
    EXPECT_NEAR(m.slope, g.dot(k), 1e-12 * std::abs(g.dot(k))) << "q = " << q;
    EXPECT_NEAR(m.variance_after, g.dot(joseph * g), 1e-12 * g.dot(P * g)) << "q = " << q;
    EXPECT_EQ(m.variance_before, g.dot(P * g));
    EXPECT_LT(m.variance_after, m.variance_before);
  }
  // y = D itself, observed exactly: nothing left; y orthogonal in P's metric: nothing learnt.
  EXPECT_NEAR(ObserveScalarAlong(a, 0.0, a, P).variance_after, 0.0, 1e-13 * a.dot(P * a));
  EXPECT_NEAR(ObserveScalarAlong(a, 0.0, a, P).slope, 1.0, 1e-15);
  // An observation with no variance at all tells nothing: slope undefined, variance kept.
  const ScalarObservationMoments none = ObserveScalarAlong(Vector6d::Zero(), 0.0, g, P);
  EXPECT_TRUE(std::isnan(none.slope));
  EXPECT_EQ(none.variance_after, g.dot(P * g));
}

TEST(CovarianceEventsTest, JosephStaysPsdWhereStandardFormFails) {
  // P with eigenvalues 1e2 ... 1e-12; three precise angle-like measurements (Q = 1e-16 I) of
  // exactly the three most uncertain directions. P+ keeps the three small eigenvalues
  // (1e-4, 1e-8, 1e-12) and gets ~Q = 1e-16 in the measured ones: max 1e-4, min 1e-16, so the
  // true min/max is +1e-12. (C2) subtracts terms of size 1e2, so its rounding (~eps x 1e2 ~
  // 2e-14 absolute) is ~2e-10 of P+'s scale, far beyond the -1e-12 x largest tolerance.
  // Over 20 random orientations: Joseph must pass every time; the standard form must fail the
  // same check at least once (it does in most orientations), which is why the engine uses
  // Joseph.
  Vector6d lambda;
  lambda << 1e2, 1e1, 1.0, 1e-4, 1e-8, 1e-12;
  const Matrix3d Q = 1e-16 * Matrix3d::Identity();
  int standard_failures = 0;
  double standard_worst = 1.0, standard_worst_asymmetry = 0.0;
  for (unsigned seed = 100; seed < 120; ++seed) {
    SeedTestRandom(seed);
    const Matrix6d v = RandomRotation();
    const Matrix6d p0 = Symmetrize(v * lambda.asDiagonal() * v.transpose());
    const Matrix36d H = v.leftCols<3>().transpose();
    Matrix6d p_joseph = p0, p_standard = p0;
    ObserveJoseph(H, Q, &p_joseph);
    ObserveStandard(H, Q, &p_standard);

    const double j_min = MinEigenvalue(p_joseph), j_max = MaxEigenvalue(p_joseph);
    EXPECT_NO_THROW(RequirePsd(p_joseph, "P after the ill-conditioned observation (Joseph)"));
    EXPECT_GE(j_min, -kPsdRelativeTolerance * j_max) << "seed " << seed;
    // The largest eigenvalue of P+ is the untouched 1e-4 (to ~eps x 1e2 absolute, 1e-12 bound).
    EXPECT_NEAR(j_max, 1e-4, 1e-12) << "seed " << seed;

    const double s_min = MinEigenvalue(p_standard), s_max = MaxEigenvalue(p_standard);
    standard_worst = std::min(standard_worst, s_min / s_max);
    standard_worst_asymmetry =
        std::max(standard_worst_asymmetry,
                 (p_standard - p_standard.transpose()).cwiseAbs().maxCoeff() / s_max);
    if (s_min < -kPsdRelativeTolerance * s_max) ++standard_failures;
  }
  std::printf(
      "standard form (C2): %d of 20 not PSD within tolerance; worst min/max %.3e, "
      "worst asymmetry / max %.3e\n",
      standard_failures, standard_worst, standard_worst_asymmetry);
  EXPECT_GT(standard_failures, 0);
}

TEST(CovarianceEventsTest, JosephStaysPsdOverRandomIllConditionedCases) {
  // 500 random P with eigenvalues 10^U(-8, 8) (condition up to 1e16), H either random or nearly
  // aligned with P's eigenvectors, Q = 10^U(-20, -8) I. Whatever the input, the Gram-form
  // Joseph update must stay within the PSD tolerance (rounding of a Gram matrix perturbs its
  // eigenvalues by ~ n eps x its largest, 1e-15 relative, 3 orders inside the tolerance).
  int checked = 0;
  for (unsigned seed = 1000; seed < 1500; ++seed) {
    SeedTestRandom(seed);
    Vector6d lambda;
    const Vector6d exponent = 8.0 * RandomMatrix<Vector6d>();
    for (int i = 0; i < 6; ++i) lambda(i) = std::pow(10.0, exponent(i));
    const Matrix6d v = RandomRotation();
    const Matrix6d p0 = Symmetrize(v * lambda.asDiagonal() * v.transpose());
    const Matrix36d H =
        (seed % 2) ? Matrix36d(v.leftCols<3>().transpose() + 1e-6 * RandomMatrix<Matrix36d>())
                   : Matrix36d(RandomMatrix<Matrix36d>());
    const double q = std::pow(10.0, -14.0 + 6.0 * RandomMatrix<Eigen::Matrix<double, 1, 1>>()(0));
    Matrix6d P = p0;
    ObserveJoseph(H, q * Matrix3d::Identity(), &P);
    EXPECT_GE(MinEigenvalue(P), -kPsdRelativeTolerance * MaxEigenvalue(P)) << "seed " << seed;
    ++checked;
  }
  EXPECT_EQ(checked, 500);
}

TEST(CovarianceEventsTest, EstimateGainIsWhatPLoses) {
  // Oracle: (C2) as printed, P- - P+ = P H^T (H P H^T + Q)^-1 H P by an explicit inverse, on a
  // well-conditioned case (condition <= 10, O(1) entries): ~100 eps, 1e-12 relative.
  SeedTestRandom(23);
  const Matrix6d p0 = RandomSpd<6>(0.5, 5.0);
  const Matrix36d H = RandomMatrix<Matrix36d>();
  const Matrix3d Q = RandomSpd<3>(0.2, 2.0);
  Matrix6d p = p0, gain;
  ObserveJoseph(H, Q, &p, &gain);
  const Matrix6d expected = p0 * H.transpose() * (H * p0 * H.transpose() + Q).inverse() * H * p0;
  EXPECT_TRUE(CompareMatrices(gain, expected, 1e-12, Tolerance::kRelative));
  EXPECT_EQ((gain - gain.transpose()).cwiseAbs().maxCoeff(), 0.0);  // symmetrised exactly
  // The scalar form gives the same as M = 1 of the template.
  const RowVector6d h1 = H.row(0);
  Matrix6d p1 = p0, p1b = p0, g1, g1b;
  ObserveJosephScalar(h1, 0.7, &p1, &g1);
  ObserveJoseph<1>(h1, Eigen::Matrix<double, 1, 1>::Constant(0.7), &p1b, &g1b);
  EXPECT_EQ(g1, g1b);
}

TEST(CovarianceEventsTest, EstimateGainStaysPsdWhereTheDifferenceDoesNot) {
  // An observation that adds almost nothing (Q 1e12 x H P H^T): P- - P+ is a difference of two
  // nearly equal matrices whose rounding (eps |P| ~ 1e-16) exceeds the true gain (~1e-12 |P|
  // along one direction, zero along five): formed as a difference it is indefinite by ~eps |P|;
  // the Gram form F^T F is PSD by construction (smallest eigenvalue >= -eps x its largest).
  SeedTestRandom(24);
  Vector6d lambda;
  lambda << 1e4, 1e2, 1.0, 1e-2, 1e-4, 1e-6;  // km^2 .. km^2/s^2-like spread
  const Matrix6d p0 = CovarianceWithEigenvalues(lambda);
  const RowVector6d h = RandomMatrix<RowVector6d>();
  const double variance = 1e12 * (h * p0 * h.transpose())(0, 0);
  Matrix6d p = p0, gain;
  ObserveJosephScalar(h, variance, &p, &gain);
  EXPECT_GE(MinEigenvalue(gain), -4.0 * kEps * MaxEigenvalue(gain));
  // Exact-arithmetic value: rank one, P h^T h P / (h P h^T + q).
  const Vector6d ph = p0 * h.transpose();
  const Matrix6d exact = ph * ph.transpose() / ((h * ph)(0, 0) + variance);
  EXPECT_TRUE(CompareMatrices(gain, exact, 1e-13, Tolerance::kRelative));
  const Matrix6d difference = Symmetrize(p0 - p);
  std::printf("gain trace %.3e; P- - P+: min eig %.3e, max %.3e\n", gain.trace(),
              MinEigenvalue(difference), MaxEigenvalue(difference));
}

/// A flight of random events on O(1), well-conditioned covariances: W, P carried by the seed's
/// recursions with W - P formed where the seed forms it ((C4), (C14)), against E carried by
/// ApplyCorrection / ObserveJoseph's gain. The exact-arithmetic identity E = W - P.
TEST(CovarianceEventsTest, CarriedEstimateEqualsWMinusPOnAWellConditionedFlight) {
  SeedTestRandom(25);
  for (WUpdate mode : {WUpdate::kC4, WUpdate::kC5}) {
    const Matrix6d p0 = RandomSpd<6>(0.5, 2.0);
    Matrix6d W = p0 + RandomSpd<6>(0.5, 2.0), P = p0;
    Matrix6d E = W - P;  // the datum E0 = W0 - P0, formed once
    Matrix6d w_seed = W, p_seed = P;
    for (int event = 0; event < 12; ++event) {
      // A mildly expanding Phi (|Phi| ~ 1), then 2 observations, then a correction.
      const Matrix6d phi = Matrix6d::Identity() + 0.3 * RandomMatrix<Matrix6d>();
      for (Matrix6d* m : {&W, &P, &E, &w_seed, &p_seed}) PropagateCovariance(phi, m);
      for (int k = 0; k < 2; ++k) {
        const Matrix36d H = RandomMatrix<Matrix36d>();
        const Matrix3d Q = RandomSpd<3>(0.5, 2.0);
        Matrix6d gain;
        ObserveJoseph(H, Q, &P, &gain);
        E = Symmetrize(E + gain);
        ObserveStandard(H, Q, &p_seed);
        p_seed = Symmetrize(p_seed);
      }
      CorrectionInputs in;
      in.G = 0.3 * RandomMatrix<Matrix36d>();
      in.S = RandomSpd<3>(0.05, 0.1);
      in.S_M = RandomSpd<3>(0.001, 0.01);
      // The seed's (C14) and (C4)/(C5) written with W - P.
      const Matrix3d c_seed = in.G * (w_seed - p_seed) * in.G.transpose() + in.S;
      const Matrix3d c = CorrectionCovariance(E, in.G, in.S);
      // O(1) entries, ~40 events of a few roundings each: ~1e-14; 1e-12 leaves a margin.
      EXPECT_TRUE(CompareMatrices(c, c_seed, 1e-12, Tolerance::kRelative)) << event;
      const Matrix6d A = PostCorrectionMap(in.G);
      Matrix6d b_s = Matrix6d::Zero(), b_sm = Matrix6d::Zero();
      b_s.bottomRightCorner<3, 3>() = in.S;
      b_sm.bottomRightCorner<3, 3>() = in.S_M;
      w_seed = mode == WUpdate::kC4
                   ? Symmetrize(A * (w_seed - p_seed) * A.transpose() + p_seed + b_s)
                   : Symmetrize(p_seed + b_s);
      p_seed = Symmetrize(p_seed + b_sm);
      ApplyCorrection(in, mode, &W, &P, &E);
      EXPECT_TRUE(CompareMatrices(E, Symmetrize(w_seed - p_seed), 1e-12, Tolerance::kRelative))
          << event;
      EXPECT_TRUE(CompareMatrices(W, w_seed, 1e-12, Tolerance::kRelative)) << event;
      EXPECT_TRUE(CompareMatrices(P, p_seed, 1e-12, Tolerance::kRelative)) << event;
    }
  }
}

TEST(CovarianceEventsTest, ObservationRejectsSingularInnovation) {
  Matrix6d P = Matrix6d::Zero();
  P.bottomRightCorner<3, 3>() = Matrix3d::Identity();  // position known exactly
  Matrix36d H = Matrix36d::Zero();
  H.leftCols<3>() = Matrix3d::Identity();  // observe position with no noise: H P H^T + Q = 0
  EXPECT_THROW(ObserveJoseph(H, Matrix3d::Zero(), &P), NumericalError);
  EXPECT_THROW(ObserveStandard(H, Matrix3d::Zero(), &P), NumericalError);
}

TEST(CovarianceEventsTest, ObservationRejectsIndefiniteP) {
  Vector6d lambda;
  lambda << -1e-3, 1.0, 1.0, 1.0, 1.0, 1.0;
  SeedTestRandom(24);
  Matrix6d P = CovarianceWithEigenvalues(lambda);
  EXPECT_THROW(ObserveJoseph(RandomMatrix<Matrix36d>(), Matrix3d::Identity(), &P), NumericalError);
}

// ---------------------------------------------------------------------------------------------
// (C3)-(C5), (C14) velocity correction.

/// A consistent pair (W, P) for a correction: P random SPD, W = P + D with D = E[x_hat x_hat^T]
/// random SPD (the estimate is uncorrelated with its error, the seed's ref. 2).
struct CorrectionCase {
  Matrix6d P, D, W;
  CorrectionInputs in;
};

CorrectionCase MakeCorrectionCase(unsigned seed) {
  SeedTestRandom(seed);
  CorrectionCase c;
  c.P = RandomSpd<6>(0.1, 2.0);
  c.D = RandomSpd<6>(0.5, 5.0);
  c.W = c.P + c.D;
  c.in.G = RandomMatrix<Matrix36d>();
  c.in.S = RandomSpd<3>(0.01, 0.1);
  c.in.S_M = RandomSpd<3>(0.001, 0.01);
  return c;
}

/// The joint covariance of z = [x; x_hat; e; m] (21x1) before a correction: x the true
/// deviation, x_hat the estimate, e ~ (0, S) the mechanization error, m ~ (0, S_M) the error in
/// measuring the correction made. E[x x^T] = W, E[x_hat x_hat^T] = W - P, and
/// E[x x_hat^T] = E[(x_hat + (x - x_hat)) x_hat^T] = W - P; e, m independent of the rest.
Eigen::Matrix<double, 18, 18> JointCovariance(const CorrectionCase& c) {
  Eigen::Matrix<double, 18, 18> z = Eigen::Matrix<double, 18, 18>::Zero();
  z.block<6, 6>(0, 0) = c.W;
  z.block<6, 6>(0, 6) = c.W - c.P;
  z.block<6, 6>(6, 0) = c.W - c.P;
  z.block<6, 6>(6, 6) = c.W - c.P;
  z.block<3, 3>(12, 12) = c.in.S;
  z.block<3, 3>(15, 15) = c.in.S_M;
  return z;
}

TEST(CovarianceEventsTest, C4IsTheCovarianceOfTheCorrectedState) {
  const CorrectionCase c = MakeCorrectionCase(31);
  const Eigen::Matrix<double, 18, 18> z = JointCovariance(c);
  // x+ = x + B (G x_hat + e): the linear map [I, B G, B, 0] of z.
  Eigen::Matrix<double, 6, 18> to_x_plus = Eigen::Matrix<double, 6, 18>::Zero();
  to_x_plus.block<6, 6>(0, 0) = Matrix6d::Identity();
  to_x_plus.block<3, 6>(3, 6) = c.in.G;
  to_x_plus.block<3, 3>(3, 12) = Matrix3d::Identity();
  // Error of the new estimate x_hat+ = x_hat + B (G x_hat + e + m):
  // x+ - x_hat+ = (x - x_hat) - B m, the map [I, -I, 0, -B] of z.
  Eigen::Matrix<double, 6, 18> to_error = Eigen::Matrix<double, 6, 18>::Zero();
  to_error.block<6, 6>(0, 0) = Matrix6d::Identity();
  to_error.block<6, 6>(0, 6) = -Matrix6d::Identity();
  to_error.block<3, 3>(3, 15) = -Matrix3d::Identity();

  const Matrix6d w_expected = to_x_plus * z * to_x_plus.transpose();
  const Matrix6d p_expected = to_error * z * to_error.transpose();

  Matrix6d W = c.W, P = c.P, E = c.D;
  ApplyCorrection(c.in, WUpdate::kC4, &W, &P, &E);
  // O(1) entries, condition ~ 50: different summation orders agree to ~100 eps: 1e-12 relative.
  EXPECT_TRUE(CompareMatrices(W, w_expected, 1e-12, Tolerance::kRelative));
  EXPECT_TRUE(CompareMatrices(P, p_expected, 1e-12, Tolerance::kRelative));
  // E is the seed's W - P after the correction, A D A^T + B (S - S_M) B^T: against the
  // difference of the two oracles above (O(1) entries, no cancellation here): 1e-12.
  EXPECT_TRUE(CompareMatrices(E, w_expected - p_expected, 1e-12, Tolerance::kRelative));
  EXPECT_NO_THROW(RequirePsd(W, "W after (C4)"));
  EXPECT_NO_THROW(RequirePsd(P, "P after (C3)"));
}

TEST(CovarianceEventsTest, C5IsTheCovarianceAboutTheCorrectedEstimateFamily) {
  // (C5) keeps W_2 of the seed: the deviation of x+ from the trajectory A x_hat that the guidance
  // law would have reached with a perfect estimate, x+ - A x_hat = (x - x_hat) + B e.
  const CorrectionCase c = MakeCorrectionCase(32);
  const Eigen::Matrix<double, 18, 18> z = JointCovariance(c);
  Eigen::Matrix<double, 6, 18> map = Eigen::Matrix<double, 6, 18>::Zero();
  map.block<6, 6>(0, 0) = Matrix6d::Identity();
  map.block<6, 6>(0, 6) = -Matrix6d::Identity();
  map.block<3, 3>(3, 12) = Matrix3d::Identity();
  Matrix6d W = c.W, P = c.P, E = c.D;
  ApplyCorrection(c.in, WUpdate::kC5, &W, &P, &E);
  // As above: O(1) entries, a few roundings each.
  EXPECT_TRUE(CompareMatrices(W, map * z * map.transpose(), 1e-12, Tolerance::kRelative));
  Matrix6d p_expected = c.P;
  p_expected.bottomRightCorner<3, 3>() += c.in.S_M;
  EXPECT_TRUE(CompareMatrices(P, p_expected, 1e-15, Tolerance::kRelative));  // one addition
  // E = W - P = B (S - S_M) B^T: one subtraction per entry of the velocity block, zero elsewhere.
  Matrix6d e_expected = Matrix6d::Zero();
  e_expected.bottomRightCorner<3, 3>() = c.in.S - c.in.S_M;
  EXPECT_TRUE(CompareMatrices(E, e_expected, 1e-15, Tolerance::kRelative));
}

TEST(CovarianceEventsTest, C14IsTheCovarianceOfTheCorrectionMade) {
  const CorrectionCase c = MakeCorrectionCase(33);
  const Eigen::Matrix<double, 18, 18> z = JointCovariance(c);
  // dv made = G x_hat + e: the map [0, G, I, 0] of z.
  Eigen::Matrix<double, 3, 18> map = Eigen::Matrix<double, 3, 18>::Zero();
  map.block<3, 6>(0, 6) = c.in.G;
  map.block<3, 3>(0, 12) = Matrix3d::Identity();
  const Matrix3d C = CorrectionCovariance(c.D, c.in.G, c.in.S);
  // O(1) entries, a few products and sums: 1e-12 relative.
  EXPECT_TRUE(CompareMatrices(C, map * z * map.transpose(), 1e-12, Tolerance::kRelative));
}

TEST(CovarianceEventsTest, PostCorrectionMapBlocks) {
  SeedTestRandom(34);
  const Matrix36d G = RandomMatrix<Matrix36d>();
  const Matrix6d A = PostCorrectionMap(G);
  // [I 0; G1 (G2 + I)] entry by entry (exact: only one addition, G2 + 1 on the diagonal).
  EXPECT_TRUE(CompareMatrices(A.topLeftCorner<3, 3>(), Matrix3d::Identity(), 0.0));
  EXPECT_TRUE(CompareMatrices(A.topRightCorner<3, 3>(), Matrix3d::Zero(), 0.0));
  EXPECT_TRUE(CompareMatrices(A.bottomLeftCorner<3, 3>(), G.leftCols<3>(), 0.0));
  const Matrix3d g2_plus_i = G.rightCols<3>() + Matrix3d::Identity();
  EXPECT_TRUE(CompareMatrices(A.bottomRightCorner<3, 3>(), g2_plus_i, 0.0));
}

// ---------------------------------------------------------------------------------------------
// Fixed-time-of-arrival identities (C6)-(C11) on the exact two-body STM of a lunar return.

/// A lunar-return-like conic about the Earth (perigee 6416 km, apogee 4e5 km, inclined 30 deg),
/// the state `hours_before_perigee` h before perigee.
Vector6d ReturnState(double hours_before_perigee) {
  const double mu = constants::kGmEarth;
  const double rp = 6416.0, ra = 4.0e5;  // km
  const double vp = std::sqrt(mu * (2.0 / rp - 2.0 / (rp + ra)));
  const double inc = 30.0 * constants::kDegToRad;
  Vector6d xp;
  xp << rp, 0.0, 0.0, 0.0, vp * std::cos(inc), vp * std::sin(inc);
  return models::PropagateKepler(xp, -hours_before_perigee * constants::kSecondsPerHour, mu);
}

/// FTA guidance matrix (C6) for Phi = Phi(t_p, t): G = [-Phi2^-1 Phi1, -I].
Matrix36d FtaGuidance(const Matrix6d& phi) {
  Matrix36d G;
  G.leftCols<3>() = -phi.topRightCorner<3, 3>().partialPivLu().solve(phi.topLeftCorner<3, 3>());
  G.rightCols<3>() = -Matrix3d::Identity();
  return G;
}

TEST(CovarianceEventsTest, FtaIdentitiesC8C10OnSymplecticStm) {
  const double hours = 30.0;
  const Vector6d x0 = ReturnState(hours);
  const Matrix6d phi =
      models::KeplerStm(x0, hours * constants::kSecondsPerHour, constants::kGmEarth);
  // Precondition of the oracle: Phi is symplectic, Phi^T J Phi = J (J = [0 I; -I 0]); the
  // inverse (C9) of the seed is this property. The Jet STM is exact to rounding of entries up
  // to |Phi| ~ 1e5 s: 1e-9 relative to |Phi|^2 is a loose bound.
  Matrix6d J = Matrix6d::Zero();
  J.topRightCorner<3, 3>() = Matrix3d::Identity();
  J.bottomLeftCorner<3, 3>() = -Matrix3d::Identity();
  ASSERT_TRUE(CompareMatrices(phi.transpose() * J * phi, J, 1e-9 * phi.squaredNorm()));

  const Matrix3d phi1 = phi.topLeftCorner<3, 3>(), phi2 = phi.topRightCorner<3, 3>();
  const Matrix3d phi3 = phi.bottomLeftCorner<3, 3>(), phi4 = phi.bottomRightCorner<3, 3>();
  const Matrix3d phi2_inv = phi2.inverse();
  const Matrix6d phi_a = phi * PostCorrectionMap(FtaGuidance(phi));

  // (C8): Phi A = [0 0; (Phi3 - Phi4 Phi2^-1 Phi1) 0]. The position rows are the residual
  // Phi1 - Phi2 (Phi2^-1 Phi1) of a backward-stable solve, ~eps |Phi2| |Phi2^-1 Phi1|; the
  // right column is exactly zero (G2 + I = 0).
  const double scale_c8 = phi2.norm() * (phi2_inv * phi1).norm();
  EXPECT_TRUE(CompareMatrices(phi_a.topRows<3>(), Eigen::Matrix<double, 3, 6>::Zero(),
                              100.0 * kEps * scale_c8));
  EXPECT_TRUE(CompareMatrices(phi_a.rightCols<3>(), Matrix63d::Zero(), 0.0));
  const Matrix3d X = phi_a.bottomLeftCorner<3, 3>();
  EXPECT_TRUE(CompareMatrices(X, phi3 - phi4 * phi2_inv * phi1, 1e-12, Tolerance::kRelative));

  // (C10): Phi3 - Phi4 Phi2^-1 Phi1 = -(Phi2^-1)^T. X is a difference of terms of size
  // |Phi4| |Phi2^-1| |Phi1|, computed with Phi2^-1 accurate to cond(Phi2) eps: tolerance
  // 100 cond(Phi2) eps relative to that size.
  const double cond2 = phi2.norm() * phi2_inv.norm();
  const double scale_c10 = phi4.norm() * phi2_inv.norm() * phi1.norm();
  EXPECT_TRUE(CompareMatrices(X, -phi2_inv.transpose(), 100.0 * cond2 * kEps * scale_c10));
  std::printf("cond(Phi2) = %.3e, |X + Phi2^-T| = %.3e, scale %.3e\n", cond2,
              (X + phi2_inv.transpose()).norm(), scale_c10);
}

TEST(CovarianceEventsTest, FtaC4PropagatedToPerigeeIsC11PlusW2) {
  // End to end: W from ApplyCorrection's (C4), carried to reference perigee by (C1), is
  // W_1 + W_2 with W_2 = Phi (P_o + B S B^T) Phi^T and W_1 = (C11): zero except the velocity
  // block (Phi2^-1)^T (W_o - P_o)_rr Phi2^-1.
  const double hours = 20.0;
  const Vector6d x0 = ReturnState(hours);
  const Matrix6d phi =
      models::KeplerStm(x0, hours * constants::kSecondsPerHour, constants::kGmEarth);
  CorrectionCase c = MakeCorrectionCase(41);
  c.in.G = FtaGuidance(phi);
  Matrix6d W = c.W, P = c.P, E = c.D;
  ApplyCorrection(c.in, WUpdate::kC4, &W, &P, &E);
  PropagateCovariance(phi, &W);

  const Matrix3d phi2_inv = phi.topRightCorner<3, 3>().inverse();
  Matrix6d w1 = Matrix6d::Zero();
  w1.bottomRightCorner<3, 3>() = phi2_inv.transpose() * c.D.topLeftCorner<3, 3>() * phi2_inv;
  Matrix6d b_s = Matrix6d::Zero();
  b_s.bottomRightCorner<3, 3>() = c.in.S;
  const Matrix6d w2 = phi * (c.P + b_s) * phi.transpose();
  // W has entries up to |Phi|^2 |W| ~ 1e10 km^2; the (C8) cancellation in the position rows is
  // ~eps |Phi2||G1| per entry of Phi A, i.e. ~1e-16 x 1e10 x (few) absolute after the product:
  // 1e-12 relative to the largest entry bounds it with a margin.
  EXPECT_TRUE(CompareMatrices(W, w1 + w2, 1e-12, Tolerance::kRelative));
}

TEST(CovarianceEventsTest, FtaSuccessiveCorrectionsMakeC4AndC5AgreeOnCn) {
  // The seed's remark after (C16): a trajectory corrected at t_{n-1} needs no correction at
  // t_n, G_n Phi(t_n, t_{n-1}) A_{n-1} = 0, so W's first (C4) term adds nothing to C_n and
  // (C4) and (C5) give the same C_n. Exact FTA to the same perigee, two-body STMs.
  const double mu = constants::kGmEarth;
  const double t1 = 30.0, t2 = 10.0;  // hours before perigee of corrections n-1 and n
  const Vector6d x1 = ReturnState(t1);
  const Vector6d x2 = models::PropagateKepler(x1, (t1 - t2) * constants::kSecondsPerHour, mu);
  const Matrix6d phi_21 = models::KeplerStm(x1, (t1 - t2) * constants::kSecondsPerHour, mu);
  const Matrix36d G1 = FtaGuidance(models::KeplerStm(x1, t1 * constants::kSecondsPerHour, mu));
  const Matrix36d G2 = FtaGuidance(models::KeplerStm(x2, t2 * constants::kSecondsPerHour, mu));
  const Eigen::Matrix<double, 3, 6> residual = G2 * phi_21 * PostCorrectionMap(G1);
  // Scale: |G2| |Phi21| |A| ~ product of norms; the zero is a cancellation at that scale,
  // amplified by the conditioning of the two Phi2 solves (~1e3 here): 1e-10 relative.
  const double scale = G2.norm() * phi_21.norm() * PostCorrectionMap(G1).norm();
  EXPECT_TRUE(CompareMatrices(residual, Eigen::Matrix<double, 3, 6>::Zero(), 1e-10 * scale));

  CorrectionCase c = MakeCorrectionCase(42);
  c.in.G = G1;
  Matrix6d w4 = c.W, p4 = c.P, e4 = c.D, w5 = c.W, p5 = c.P, e5 = c.D;
  ApplyCorrection(c.in, WUpdate::kC4, &w4, &p4, &e4);
  ApplyCorrection(c.in, WUpdate::kC5, &w5, &p5, &e5);
  for (Matrix6d* m : {&e4, &e5}) PropagateCovariance(phi_21, m);
  const Matrix3d S2 = 0.5 * c.in.S;
  const Matrix3d c4 = CorrectionCovariance(e4, G2, S2);
  const Matrix3d c5 = CorrectionCovariance(e5, G2, S2);
  // The (C4) E is larger by Phi A D A^T Phi^T (entries ~1e4 |D|) which G2 maps to ~zero: the
  // difference is rounding of that term, ~1e-10 relative as above.
  EXPECT_TRUE(CompareMatrices(c4, c5, 1e-10, Tolerance::kRelative));
}

// ---------------------------------------------------------------------------------------------
// The (C16) term of Table III.

TEST(CovarianceEventsTest, PreviousCorrectionTermIsTheShareOfSnm1InCn) {
  // Oracle by superposition: W is linear in S_{n-1} and P does not depend on it, so C_n with
  // S_{n-1} minus C_n with S_{n-1} = 0 is exactly the part due to S_{n-1}, whichever W update,
  // with observations (which change P only) in between.
  const double hours_between = 16.0;
  const Vector6d x1 = ReturnState(36.0);
  const Matrix6d phi =
      models::KeplerStm(x1, hours_between * constants::kSecondsPerHour, constants::kGmEarth);
  CorrectionCase c = MakeCorrectionCase(51);
  SeedTestRandom(52);
  const Matrix36d G_n = RandomMatrix<Matrix36d>() * 1e-3;
  const Matrix36d H = RandomMatrix<Matrix36d>();
  const Matrix3d Q = RandomSpd<3>(0.1, 1.0);
  const Matrix3d S_n = RandomSpd<3>(1e-3, 1e-2);
  const Matrix3d term = PreviousCorrectionTerm(G_n, phi, c.in.S);
  // Direct form of the term, G Phi (B S B^T) Phi^T G^T, with the 6x6 embedding written out.
  Matrix6d b_s = Matrix6d::Zero();
  b_s.bottomRightCorner<3, 3>() = c.in.S;
  const Matrix3d direct = G_n * phi * b_s * phi.transpose() * G_n.transpose();
  EXPECT_TRUE(CompareMatrices(term, direct, 1e-12, Tolerance::kRelative));  // ~eps x sizes

  for (WUpdate mode : {WUpdate::kC4, WUpdate::kC5}) {
    Matrix3d cn[2];
    for (int with_s = 0; with_s < 2; ++with_s) {
      CorrectionInputs in = c.in;
      if (with_s == 0) in.S.setZero();
      Matrix6d W = c.W, P = c.P, E = c.D;
      ApplyCorrection(in, mode, &W, &P, &E);
      PropagateCovariance(phi, &P);
      PropagateCovariance(phi, &E);
      for (int k = 0; k < 3; ++k) {
        Matrix6d gain;
        ObserveJoseph(H, Q, &P, &gain);
        E = Symmetrize(E + gain);
      }
      cn[with_s] = CorrectionCovariance(E, G_n, S_n);
    }
    // The difference of two C_n's is formed from entries of G E G^T (~|G|^2 |Phi|^2 |W|):
    // rounding ~100 eps of that size; the term itself is a fair fraction of it here.
    const double size = cn[1].cwiseAbs().maxCoeff();
    EXPECT_TRUE(CompareMatrices(cn[1] - cn[0], term, 1e-12 * size))
        << (mode == WUpdate::kC4 ? "(C4)" : "(C5)");
  }
}

// ---------------------------------------------------------------------------------------------
// The direct scalar Joseph form, the scalar reduction and the (C3) step on P alone.

/// A badly scaled covariance as a translunar flight's: D S D with D = diag(10 km x 3,
/// 1e-5 km/s x 3) and S a random SPD "correlation" with eigenvalues in [0.3, 3].
Matrix6d BadlyScaledP(Vector6d* scale) {
  *scale << 10.0, 10.0, 10.0, 1e-5, 1e-5, 1e-5;
  return Symmetrize(scale->asDiagonal() * RandomSpd<6>(0.3, 3.0) * scale->asDiagonal());
}

TEST(CovarianceEventsTest, DirectJosephEqualsTheSquareRootFormWhenWellConditioned) {
  SeedTestRandom(71);
  const Matrix6d p0 = RandomSpd<6>(0.3, 3.0);
  const RowVector6d H = RandomMatrix<RowVector6d>() * 2.0;
  const double variance = 0.4;
  Matrix6d p_direct = p0, p_root = p0;
  const Vector6d k_direct = ObserveJosephDirect(H, variance, &p_direct);
  const Vector6d k_root = ObserveJosephScalar(H, variance, &p_root);
  // Two evaluations of the same update of a condition-10 problem: a few tens of eps relative;
  // 1e-13 leaves a margin of ~10.
  EXPECT_TRUE(CompareMatrices(p_direct, p_root, 1e-13, Tolerance::kRelative));
  EXPECT_TRUE(CompareMatrices(k_direct, k_root, 1e-13, Tolerance::kRelative));
  EXPECT_EQ((p_direct - p_direct.transpose()).cwiseAbs().maxCoeff(), 0.0);  // symmetrised
}

TEST(CovarianceEventsTest, DirectJosephKeepsEachEntrysAccuracyOnABadlyScaledState) {
  SeedTestRandom(72);
  Vector6d d;
  const Matrix6d p0 = BadlyScaledP(&d);
  RowVector6d H = RowVector6d::Zero();  // a star-horizon angle: rad/km, velocity columns zero
  H.head<3>() = RandomMatrix<Eigen::RowVector3d>() * 1e-4;
  const double variance = 1e-11;  // (3e-6 rad)^2: an observation that dominates P's position
  // Oracle: the update in the scaled state y = D^-1 x (P_y = D^-1 P D^-1 of condition ~10,
  // H_y = H D) in long double, mapped back: P+ = D P_y+ D. Each entry is then known to
  // ~1e-18 relative to sqrt(P_ii P_jj), whatever the scales.
  using MatL = Eigen::Matrix<long double, 6, 6>;
  using VecL = Eigen::Matrix<long double, 6, 1>;
  const VecL dl = d.cast<long double>();
  const MatL py =
      dl.cwiseInverse().asDiagonal() * p0.cast<long double>() * dl.cwiseInverse().asDiagonal();
  const VecL hy = (H.cast<long double>() * dl.asDiagonal()).transpose();
  const VecL pyh = py * hy;
  const MatL py_after = py - pyh * pyh.transpose() / (hy.dot(pyh) + variance);
  const MatL expected = dl.asDiagonal() * py_after * dl.asDiagonal();
  Matrix6d p = p0;
  ObserveJosephDirect(H, variance, &p);
  // Each entry's error relative to sqrt(P+_ii P+_jj) (the entry's own scale): the direct form
  // forms products and sums of entries of one scale, a few eps of that scale (measured 1.5e-16);
  // 1e-14 leaves a margin of ~50. The Gram form of ObserveJosephScalar fails this bound: it
  // factors P by its eigen-decomposition, whose error ~eps x 1e2 km^2 is up to
  // ~eps x (10 / 1e-5)^2 of a velocity variance (measured 2.6e-10 here, 1.6e-14 at a scale
  // ratio of 1e5): the reason the circumlunar sightings use this form.
  double worst = 0.0;
  for (int i = 0; i < 6; ++i) {
    for (int j = 0; j < 6; ++j) {
      const long double scale = std::sqrt(expected(i, i) * expected(j, j));
      worst = std::max(worst, static_cast<double>(std::abs(p(i, j) - expected(i, j)) / scale));
    }
  }
  EXPECT_LT(worst, 1e-14);
}

TEST(CovarianceEventsTest, ScalarReductionIsWhatTheDirectUpdateRemovesFromEachVariance) {
  SeedTestRandom(73);
  Vector6d d;
  const Matrix6d p0 = BadlyScaledP(&d);
  RowVector6d H = RowVector6d::Zero();
  H.head<3>() = RandomMatrix<Eigen::RowVector3d>() * 1e-4;
  const double variance = 1e-9;
  const Vector6d reduction = ScalarObservationReduction(H, variance, p0);
  Matrix6d p = p0;
  ObserveJosephDirect(H, variance, &p);
  // Oracle: diag(P- - P+) of the update itself (another formula: the Joseph form's sum). Each
  // component's difference of two variances loses up to their ratio to the reduction; the
  // reduction is >= 1e-3 of each variance here; 1e-10 relative leaves a margin of ~10.
  for (int i = 0; i < 6; ++i) {
    EXPECT_NEAR(reduction(i), p0(i, i) - p(i, i), 1e-10 * reduction(i)) << "component " << i;
    EXPECT_GE(reduction(i), 0.0);
  }
}

TEST(CovarianceEventsTest, DirectJosephRejectsANullCovariance) {
  EXPECT_THROW(ObserveJosephDirect(RowVector6d::Ones(), 1.0, nullptr), std::invalid_argument);
}

TEST(CovarianceEventsTest, AddVelocityCovarianceChangesOnlyTheVelocityBlock) {
  SeedTestRandom(74);
  const Matrix6d m0 = RandomSpd<6>(0.3, 3.0);
  const Matrix3d s = RandomSpd<3>(0.1, 1.0);
  Matrix6d m = m0;
  AddVelocityCovariance(s, &m);
  // B s B^T with B = [0; I]: exact (one addition per entry of the velocity block).
  Matrix6d expected = m0;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) expected(3 + i, 3 + j) = m0(3 + i, 3 + j) + s(i, j);
  EXPECT_EQ(m, expected);
  EXPECT_THROW(AddVelocityCovariance(s, nullptr), std::invalid_argument);
}

}  // namespace
}  // namespace lincov
