#include "models/mechanization.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <array>
#include <boost/math/quadrature/gauss_kronrod.hpp>
#include <cmath>
#include <random>
#include <stdexcept>
#include <vector>

#include "models/constants.h"
#include "tests/test_util.h"

namespace lincov::models {
namespace {

using constants::kPi;
using lincov::testing::CompareMatrices;
using lincov::testing::Tolerance;

/// A fixed, non-trivial rotation (so that C is not diagonal in the frame it is given in).
Matrix3d TestRotation() {
  return (Eigen::AngleAxisd(0.7, Vector3d(1.0, 2.0, -0.5).normalized()) *
          Eigen::AngleAxisd(-1.3, Vector3d::UnitZ()))
      .toRotationMatrix();
}

/// C = R diag(d) R^T, built from its eigen-decomposition so the tests know the truth.
Matrix3d Rotated(const Matrix3d& R, const Vector3d& d) {
  return R * d.asDiagonal() * R.transpose();
}

/// Sample second moment of y_n (3x3 outer products) with the standard error of each element.
struct SampleMoment {
  Matrix3d mean = Matrix3d::Zero();
  Matrix3d standard_error = Matrix3d::Zero();
};

SampleMoment MomentOf(const std::vector<Vector3d>& y) {
  SampleMoment s;
  Matrix3d sum_sq = Matrix3d::Zero();
  for (const Vector3d& v : y) {
    const Matrix3d outer = v * v.transpose();
    s.mean += outer;
    sum_sq += outer.cwiseProduct(outer);
  }
  const double n = static_cast<double>(y.size());
  s.mean /= n;
  const Matrix3d variance = (sum_sq / n - s.mean.cwiseProduct(s.mean)) * (n / (n - 1.0));
  s.standard_error = (variance / n).cwiseSqrt();
  return s;
}

/// Largest |mean - expected| in units of the element's standard error.
double WorstZ(const SampleMoment& s, const Matrix3d& expected) {
  double worst = 0.0;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) {
      const double z = std::abs(s.mean(i, j) - expected(i, j)) / s.standard_error(i, j);
      worst = std::max(worst, z);
    }
  }
  return worst;
}

/// Draws v ~ N(0, R diag(d) R^T) as R sqrt(d) z, z ~ N(0, I).
Vector3d DrawGaussian(const Matrix3d& R, const Vector3d& d, std::mt19937_64& rng) {
  std::normal_distribution<double> normal(0.0, 1.0);
  const Vector3d z(normal(rng), normal(rng), normal(rng));
  return R * d.cwiseSqrt().cwiseProduct(z);
}

// Statistical bound used below: each element of a sample second moment is a mean of N = 1e5 iid
// terms with finite fourth moments, so (mean - truth) / SE is standard normal to O(N^-1/2);
// |z| > 4 has probability 6.3e-5 per element, so a correct formula fails one of the ~60 checks
// in this file with probability < 0.4 % at a random seed (the seed is fixed, so the result is
// deterministic). 4 SE is about 4 sqrt(2/N) = 1.8 % of a diagonal element, well above the
// first-order model error of S (~0.1 %, mechanization.h) and well below what a missing or wrong
// term changes (tens of %, checked by the "power" assertions).
constexpr int kSamples = 100000;
constexpr double kZBound = 4.0;

// Oracle: E[u u^T] = I/3 for isotropic C by symmetry. Tolerance 1e-12 (quadrature and round-off,
// DESIGN.md asks for I/3 exactly; the implementation returns it for equal eigenvalues).
TEST(Mechanization, IsotropicDirectionMomentIsThirdIdentity) {
  for (double c : {1e-12, 1e-6, 1.0, 1e4}) {
    SCOPED_TRACE(c);
    EXPECT_TRUE(CompareMatrices(ExpectedDirectionOuterProduct(c * Matrix3d::Identity()),
                                Matrix3d::Identity() / 3.0, 1e-12));
    // The same, given in a rotated frame (eigenvectors arbitrary, round-off in C).
    EXPECT_TRUE(CompareMatrices(
        ExpectedDirectionOuterProduct(Rotated(TestRotation(), Vector3d::Constant(c))),
        Matrix3d::Identity() / 3.0, 1e-12));
  }
  // Nearly isotropic goes through the quadrature: E differs from I/3 by O(1e-9) only.
  // Tolerance 1e-8: ten times that first-order change.
  EXPECT_TRUE(CompareMatrices(
      ExpectedDirectionOuterProduct(Rotated(TestRotation(), Vector3d(1.0, 1.0 + 1e-9, 1.0 - 1e-9))),
      Matrix3d::Identity() / 3.0, 1e-8));
}

// Oracle: for a 2-D Gaussian with variances l1, l2, E[u1^2] = sqrt(l1) / (sqrt(l1) + sqrt(l2))
// (closed form); a zero third eigenvalue makes the 3-D problem 2-D. Tolerance 1e-12: the
// quadrature error (tanh-sinh, doubly exponential) is far below it. Ratios up to 1e8 test
// conditioning.
TEST(Mechanization, RankTwoMatchesTwoDimensionalClosedForm) {
  const std::array<std::array<double, 2>, 5> pairs = {
      {{1.0, 1.0}, {1.0, 0.25}, {3e-6, 1e-6}, {1.0, 1e-4}, {1.0, 1e-8}}};
  for (const auto& p : pairs) {
    SCOPED_TRACE(::testing::Message() << p[0] << ", " << p[1]);
    const double s1 = std::sqrt(p[0]), s2 = std::sqrt(p[1]);
    const Vector3d expected(s1 / (s1 + s2), s2 / (s1 + s2), 0.0);
    const Matrix3d E = ExpectedDirectionOuterProduct(Vector3d(p[0], p[1], 0.0).asDiagonal());
    EXPECT_TRUE(CompareMatrices(E, Matrix3d(expected.asDiagonal()), 1e-12));
    // Any order of the eigenvalues.
    const Matrix3d E2 = ExpectedDirectionOuterProduct(Vector3d(0.0, p[1], p[0]).asDiagonal());
    EXPECT_TRUE(
        CompareMatrices(E2, Matrix3d(Vector3d(0.0, expected(1), expected(0)).asDiagonal()), 1e-12));
  }
}

// Rank 2 in a rotated frame (the fixed-landing-site case): the zero eigenvalue comes out of the
// eigen-solver as +-1e-16 relative round-off, which the implementation sets to zero, so the 2-D
// closed form holds to quadrature and rotation round-off; tolerance 1e-12. (Were the round-off
// eigenvalue kept, E[u_3^2] ~ sqrt(1e-16) = 1e-8 would fail this.)
TEST(Mechanization, RotatedRankTwoMatchesClosedForm) {
  const Matrix3d R = TestRotation();
  const double l1 = 2.0e-5, l2 = 5.0e-6;  // km^2/s^2, |v_d| ~ 5 m/s
  const double s1 = std::sqrt(l1), s2 = std::sqrt(l2);
  const Matrix3d E = ExpectedDirectionOuterProduct(Rotated(R, Vector3d(l1, l2, 0.0)));
  EXPECT_TRUE(CompareMatrices(E, Rotated(R, Vector3d(s1 / (s1 + s2), s2 / (s1 + s2), 0.0)), 1e-12));
  // Rank 1: all of the direction along the one axis.
  const Matrix3d E1 = ExpectedDirectionOuterProduct(Vector3d(0.0, 0.0, 5.0).asDiagonal());
  EXPECT_TRUE(CompareMatrices(E1, Matrix3d(Vector3d(0.0, 0.0, 1.0).asDiagonal()), 1e-14));
}

// Oracle: an independent integral over the unit sphere. The direction u of v ~ N(0, diag(l))
// has density p(u) = (u^T diag(l)^-1 u)^(-3/2) / (4 pi sqrt(det)), so
// E[u_i^2] = int u_i^2 p(u) dOmega, evaluated here by nested adaptive Gauss-Kronrod in (theta,
// phi) - a different integral, variable and rule from the implementation's 1-D tanh-sinh.
// Tolerance 1e-10: the nested quadrature is asked for 1e-12 relative on each level.
TEST(Mechanization, DistinctEigenvaluesMatchSphereIntegral) {
  using boost::math::quadrature::gauss_kronrod;
  const std::array<Vector3d, 3> spectra = {Vector3d(1.0, 0.3, 0.05), Vector3d(4e-6, 1e-6, 2e-7),
                                           Vector3d(0.02, 1.0, 0.5)};
  for (const Vector3d& l : spectra) {
    SCOPED_TRACE(::testing::Message() << l.transpose());
    const double norm = 1.0 / (4.0 * kPi * std::sqrt(l.prod()));
    Vector3d expected;
    for (int i = 0; i < 3; ++i) {
      const auto over_theta = [&](double theta) {
        const auto over_phi = [&](double phi) {
          const Vector3d u(std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi),
                           std::cos(theta));
          const double q = u.cwiseProduct(u).cwiseQuotient(l).sum();
          return u(i) * u(i) * std::pow(q, -1.5);
        };
        return std::sin(theta) *
               gauss_kronrod<double, 31>::integrate(over_phi, 0.0, 2.0 * kPi, 15, 1e-12);
      };
      expected(i) = norm * gauss_kronrod<double, 31>::integrate(over_theta, 0.0, kPi, 15, 1e-12);
    }
    const Matrix3d E = ExpectedDirectionOuterProduct(l.asDiagonal());
    EXPECT_TRUE(CompareMatrices(E, Matrix3d(expected.asDiagonal()), 1e-10));
    // The same spectrum in a rotated frame: E rotates with C.
    const Matrix3d R = TestRotation();
    EXPECT_TRUE(
        CompareMatrices(ExpectedDirectionOuterProduct(Rotated(R, l)), Rotated(R, expected), 1e-10));
  }
}

// Identity: tr E[u u^T] = E[|u|^2] = 1. Each E[u_i^2] is integrated separately, so this checks
// the quadrature; tolerance 1e-12 (the quadrature must be that good for the isotropic test too).
// Conditioning up to 1e14 between eigenvalues (just above the 16 eps round-off threshold, where
// the integrand's features at x = sqrt(mu) ~ 1e-7 are sharpest), and rank 1 given in a rotated
// frame (two round-off eigenvalues).
TEST(Mechanization, DirectionMomentHasUnitTrace) {
  const std::array<Vector3d, 7> spectra = {Vector3d(1.0, 0.3, 0.05),    Vector3d(1.0, 1e-6, 1e-12),
                                           Vector3d(1e-6, 1e-6, 1e-9),  Vector3d(5.0, 5.0, 1e-3),
                                           Vector3d(1e-10, 1.0, 1e-10), Vector3d(1.0, 1e-14, 1e-15),
                                           Vector3d(0.0, 0.0, 1.0)};
  for (const Vector3d& l : spectra) {
    SCOPED_TRACE(::testing::Message() << l.transpose());
    EXPECT_NEAR(ExpectedDirectionOuterProduct(Rotated(TestRotation(), l)).trace(), 1.0, 1e-12);
  }
}

// Oracle: a sampled estimate of E[u u^T] (bound: see kZBound above).
TEST(Mechanization, DirectionMomentMatchesSamples) {
  const Matrix3d R = TestRotation();
  const Vector3d d(1.0, 0.3, 0.05);
  std::mt19937_64 rng(20240601);
  std::vector<Vector3d> u(kSamples);
  for (Vector3d& x : u) x = DrawGaussian(R, d, rng).normalized();
  const SampleMoment s = MomentOf(u);
  const Matrix3d E = ExpectedDirectionOuterProduct(Rotated(R, d));
  EXPECT_LT(WorstZ(s, E), kZBound) << "sampled\n" << s.mean << "\nquadrature\n" << E;
  // Power: the isotropic guess I/3 is rejected by the same bound.
  EXPECT_GT(WorstZ(s, Matrix3d::Identity() / 3.0), kZBound);
}

TEST(Mechanization, ZeroCovarianceGivesIsotropicCutoff) {
  const MechanizationErrors errors;
  const double sc = errors.cutoff_sigma_kms;
  EXPECT_TRUE(CompareMatrices(MechanizationCovariance(Matrix3d::Zero(), errors),
                              sc * sc * Matrix3d::Identity() / 3.0, 0.0));
}

TEST(Mechanization, ClampsRoundOffAndRejectsNonCovariances) {
  // A -1e-14 relative eigenvalue is round-off: the result is that of the clamped matrix
  // (tolerance 1e-12: the clamped entry enters S through sigma_p^2 C_d at 1e-14 only).
  const Matrix3d clamped = ExpectedDirectionOuterProduct(Vector3d(1.0, 0.5, -1e-14).asDiagonal());
  const Matrix3d exact = ExpectedDirectionOuterProduct(Vector3d(1.0, 0.5, 0.0).asDiagonal());
  EXPECT_TRUE(CompareMatrices(clamped, exact, 1e-12));
  EXPECT_THROW(ExpectedDirectionOuterProduct(Vector3d(1.0, 0.5, -1e-10).asDiagonal()),
               std::invalid_argument);
  EXPECT_THROW(ExpectedDirectionOuterProduct(-Matrix3d::Identity()), std::invalid_argument);
  Matrix3d asymmetric = Matrix3d::Identity();
  asymmetric(0, 1) = 1e-3;
  EXPECT_THROW(ExpectedDirectionOuterProduct(asymmetric), std::invalid_argument);
  Matrix3d nan = Matrix3d::Identity();
  nan(2, 2) = std::nan("");
  EXPECT_THROW(ExpectedDirectionOuterProduct(nan), std::invalid_argument);
  EXPECT_THROW(MechanizationCovariance(Matrix3d::Identity(), MechanizationErrors{-1.0, 0.01, 0.0}),
               std::invalid_argument);
}

TEST(Mechanization, NoErrorsExecutesTheCommand) {
  std::mt19937_64 rng(7);
  const Vector3d v_d(3e-3, -1e-3, 2e-3);
  const Vector3d v_a = ExecutedCorrection(v_d, MechanizationErrors{0.0, 0.0, 0.0}, rng);
  EXPECT_TRUE(CompareMatrices(v_a, v_d, 1e-18));
}

// Oracle: App. B's own numbers for a 10 m/s correction: along v_d the error is
// sqrt(0.1^2 + (0.01 v_d)^2) = 0.141 m/s rms, normal to it v_d eps = 0.175 m/s rms ("about
// 0.14" and "about 0.17"). Sampled with 1e5 draws; bound 4 SE (as above) on the mean squares.
TEST(Mechanization, TenMetresPerSecondMatchesAppendixB) {
  const MechanizationErrors errors;
  const Vector3d u = Vector3d(1.0, -2.0, 0.5).normalized();
  const Vector3d v_d = 10e-3 * u;  // km/s
  std::mt19937_64 rng(12345);
  std::vector<double> along(kSamples), normal2(kSamples);
  for (int n = 0; n < kSamples; ++n) {
    const Vector3d e = ExecutedCorrection(v_d, errors, rng) - v_d;
    along[n] = std::pow(e.dot(u), 2);
    normal2[n] = (e - e.dot(u) * u).squaredNorm();
  }
  const auto check = [](const std::vector<double>& y, double expected) {
    double mean = 0.0, mean_sq = 0.0;
    for (double v : y) {
      mean += v;
      mean_sq += v * v;
    }
    mean /= y.size();
    mean_sq /= y.size();
    const double se = std::sqrt((mean_sq - mean * mean) / y.size());
    EXPECT_LT(std::abs(mean - expected), kZBound * se) << mean << " vs " << expected;
  };
  const double sc = errors.cutoff_sigma_kms, sp = errors.proportional_sigma;
  const double se = errors.pointing_sigma_rad;
  check(along, sc * sc + sp * sp * 1e-4);
  check(normal2, 1e-4 * se * se);
  EXPECT_NEAR(std::sqrt(sc * sc + sp * sp * 1e-4) * 1e3, 0.14, 0.005);  // m/s, App. B
  EXPECT_NEAR(10.0 * se, 0.17, 0.005);                                  // m/s, App. B
}

// Oracle: Monte Carlo of App. B's error model (ExecutedCorrection, with v_d drawn from N(0, C_d))
// against the closed form S; bound 4 SE per element (see kZBound). Scales of the seed: |v_d| rms
// 1 m/s (cut-off dominates, E[u u^T] matters), 10 m/s (pointing comparable), 30 m/s (pointing
// and thrust level dominate), a rank-2 C_d (fixed-landing-site law), and C_d = 0.
TEST(Mechanization, CovarianceMatchesMonteCarlo) {
  const MechanizationErrors errors;
  const Matrix3d R = TestRotation();
  struct Case {
    const char* name;
    double rms_kms;
    Vector3d shape;  // eigenvalues / rms^2, summing to 1
  };
  const Case cases[] = {
      {"1 m/s", 1e-3, {0.6, 0.3, 0.1}},   {"10 m/s", 10e-3, {0.6, 0.3, 0.1}},
      {"30 m/s", 30e-3, {0.5, 0.4, 0.1}}, {"rank 2, 3 m/s", 3e-3, {0.8, 0.2, 0.0}},
      {"zero", 0.0, {0.0, 0.0, 0.0}},
  };
  std::mt19937_64 rng(987654321);
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    const Vector3d d = c.rms_kms * c.rms_kms * c.shape;
    std::vector<Vector3d> e(kSamples);
    for (Vector3d& x : e) {
      const Vector3d v_d = DrawGaussian(R, d, rng);
      x = ExecutedCorrection(v_d, errors, rng) - v_d;
    }
    const SampleMoment s = MomentOf(e);
    const Matrix3d C_d = Rotated(R, d);
    const Matrix3d S = MechanizationCovariance(C_d, errors);
    EXPECT_LT(WorstZ(s, S), kZBound) << "sampled\n" << s.mean << "\nS\n" << S;
    EXPECT_TRUE(CompareMatrices(S, S.transpose(), 0.0));
    // Power: dropping the pointing term (10 and 30 m/s) or using I/3 for E[u u^T] (1 m/s) is
    // rejected by the same bound.
    const double sc2 = errors.cutoff_sigma_kms * errors.cutoff_sigma_kms;
    const double se2 = errors.pointing_sigma_rad * errors.pointing_sigma_rad;
    if (c.rms_kms >= 10e-3) {
      const Matrix3d no_pointing = S - 0.5 * se2 * (C_d.trace() * Matrix3d::Identity() - C_d);
      EXPECT_GT(WorstZ(s, no_pointing), kZBound);
    } else if (c.rms_kms > 0.0) {
      const Matrix3d isotropic =
          S - sc2 * ExpectedDirectionOuterProduct(C_d) + sc2 * Matrix3d::Identity() / 3.0;
      EXPECT_GT(WorstZ(s, isotropic), kZBound);
    }
  }
}

}  // namespace
}  // namespace lincov::models
