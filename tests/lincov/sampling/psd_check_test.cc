#include "lincov/sampling/psd_check.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <limits>
#include <string>

#include "tests/test_random.h"
#include "tests/test_util.h"

namespace lincov {
namespace {

/// Q diag(lambda) Q^T with a fixed rotation Q: a symmetric matrix whose eigenvalues are known
/// exactly by construction (the oracle for CheckCovariance).
Matrix6d WithEigenvalues(const Vector6d& lambda) {
  const Matrix6d q =
      Eigen::HouseholderQR<Matrix6d>(lincov::testing::RandomMatrix<Matrix6d>()).householderQ();
  return Symmetrize(q * lambda.asDiagonal() * q.transpose());
}

/// The message of the NumericalError that RequirePsd throws, or "" if it does not throw.
std::string RequirePsdMessage(const Eigen::MatrixXd& m, const std::string& what) {
  try {
    RequirePsd(m, what);
  } catch (const NumericalError& e) {
    return e.what();
  }
  return "";
}

TEST(PsdCheckTest, ReportsConstructedEigenvaluesAndAsymmetry) {
  lincov::testing::SeedTestRandom(1);
  Vector6d lambda;
  lambda << 3.0e-7, 2.0e-3, 0.5, 1.0, 7.0, 4.0e2;
  Matrix6d m = WithEigenvalues(lambda);
  m(1, 4) += 2.5e-9;  // known asymmetry; changes the symmetric part's eigenvalues by 1.25e-9
  const PsdReport r = CheckCovariance(m);
  EXPECT_TRUE(r.finite);
  // Eigenvalues of a 6x6 of norm 400 are computed to a few eps x 400 ~ 1e-13, and the
  // asymmetry shifts them by at most |perturbation|/2 = 1.25e-9 (Weyl): 2e-9 covers both.
  EXPECT_NEAR(r.min_eigenvalue, 3.0e-7, 2e-9);
  EXPECT_NEAR(r.max_eigenvalue, 4.0e2, 2e-9);
  // The asymmetry is one entry difference, exact up to the rounding of m(1,4) (eps x |m|).
  EXPECT_NEAR(r.asymmetry, 2.5e-9, 1e-13);
}

TEST(PsdCheckTest, AcceptsPsdIncludingSingularAndZero) {
  lincov::testing::SeedTestRandom(2);
  Vector6d lambda;
  lambda << 0.0, 1e-12, 1e-6, 1.0, 2.0, 1e2;
  EXPECT_NO_THROW(RequirePsd(WithEigenvalues(lambda), "W (singular)"));
  EXPECT_NO_THROW(RequirePsd(Matrix6d::Zero(), "zero covariance"));
  EXPECT_NO_THROW(RequirePsd(Matrix6d::Identity(), "identity"));
}

TEST(PsdCheckTest, ToleranceIsOnePartIn1e12OfTheLargestEigenvalue) {
  lincov::testing::SeedTestRandom(3);
  // Margins of 2x either side of the threshold -1e-12 x 1e2 = -1e-10; eigenvalue rounding here
  // is ~ few eps x 1e2 ~ 1e-13, far below the 5e-11 margin, so the two verdicts are sharp.
  Vector6d inside, outside;
  inside << -0.5e-10, 1e-3, 1.0, 2.0, 3.0, 1e2;
  outside << -2.0e-10, 1e-3, 1.0, 2.0, 3.0, 1e2;
  EXPECT_NO_THROW(RequirePsd(WithEigenvalues(inside), "inside"));
  EXPECT_THROW(RequirePsd(WithEigenvalues(outside), "outside"), NumericalError);
}

TEST(PsdCheckTest, RejectsIndefiniteWithEigenvaluesInMessage) {
  lincov::testing::SeedTestRandom(4);
  Vector6d lambda;
  lambda << -3.25e-2, 1e-3, 1.0, 2.0, 3.0, 4.5e2;
  const std::string what = "W after correction 2 (FLS) at t = 33.0 h";
  const std::string msg = RequirePsdMessage(WithEigenvalues(lambda), what);
  ASSERT_FALSE(msg.empty()) << "indefinite matrix accepted";
  EXPECT_EQ(msg.rfind(what, 0), 0u) << msg;  // starts with the event's name
  EXPECT_NE(msg.find("smallest eigenvalue -0.0325"), std::string::npos) << msg;
  EXPECT_NE(msg.find("largest 450"), std::string::npos) << msg;
  EXPECT_EQ(msg.find('\n'), std::string::npos) << "message must be one line: " << msg;
  // Negative definite: largest < 0, still rejected.
  EXPECT_THROW(RequirePsd(-Matrix6d::Identity(), "negative"), NumericalError);
}

TEST(PsdCheckTest, RejectsNaNAndInfNamingThem) {
  Matrix6d m = Matrix6d::Identity();
  m(2, 3) = std::numeric_limits<double>::quiet_NaN();
  const std::string what = "P after observation 17 at t = 12.5 h";
  const std::string msg = RequirePsdMessage(m, what);
  EXPECT_EQ(msg.rfind("NaN in " + what, 0), 0u) << msg;
  EXPECT_FALSE(CheckCovariance(m).finite);
  EXPECT_TRUE(std::isnan(CheckCovariance(m).min_eigenvalue));

  m(2, 3) = std::numeric_limits<double>::infinity();
  EXPECT_EQ(RequirePsdMessage(m, "W").rfind("Inf in W", 0), 0u);
}

TEST(PsdCheckTest, RejectsNonSquare) {
  EXPECT_THROW(CheckCovariance(Eigen::MatrixXd::Zero(3, 4)), std::invalid_argument);
  EXPECT_THROW(RequirePsd(Eigen::MatrixXd::Zero(3, 4), "H"), std::invalid_argument);
}

TEST(PsdCheckTest, WorksForOtherSizes) {
  // A 3x3 indefinite matrix (eigenvalues 3, -1, 1 of [[1,2,0],[2,1,0],[0,0,1]]).
  Eigen::Matrix3d m;
  m << 1, 2, 0, 2, 1, 0, 0, 0, 1;
  const PsdReport r = CheckCovariance(m);
  EXPECT_NEAR(r.min_eigenvalue, -1.0, 1e-15);  // eps-level eigen-solver rounding
  EXPECT_NEAR(r.max_eigenvalue, 3.0, 1e-14);
  EXPECT_THROW(RequirePsd(m, "C"), NumericalError);
}

TEST(PsdCheckTest, SymmetrizeIsTheSymmetricPart) {
  lincov::testing::SeedTestRandom(5);
  const Matrix6d m = lincov::testing::RandomMatrix<Matrix6d>();
  const Matrix6d s = Symmetrize(m);
  // Exactly symmetric: s(i,j) and s(j,i) are the same floating-point sum.
  EXPECT_EQ((s - s.transpose()).cwiseAbs().maxCoeff(), 0.0);
  // s + antisymmetric part reproduces m to rounding of one addition (eps x |m| ~ 2e-16).
  EXPECT_TRUE(testing::CompareMatrices(s + 0.5 * (m - m.transpose()), m, 1e-15));
}

}  // namespace
}  // namespace lincov
