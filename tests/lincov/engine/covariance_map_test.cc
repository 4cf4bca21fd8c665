// lincov/engine/covariance_map.h: a covariance through a linear map or into another frame.
// Oracles: the double sums written out, the invariants of a rotation (R^T (R C R^T) R = C, the
// trace), and the local frame's own axes.
#include "lincov/engine/covariance_map.h"

#include <gtest/gtest.h>

#include <Eigen/QR>

#include "models/types.h"
#include "tests/test_random.h"
#include "tests/test_util.h"

namespace lincov {
namespace {

using testing::CompareMatrices;
using testing::RandomMatrix;
using testing::SeedTestRandom;
using testing::Tolerance;

Matrix6d RandomSpd6() {
  const Matrix6d a = RandomMatrix<Matrix6d>();
  return a * a.transpose() + 0.1 * Matrix6d::Identity();
}

/// (J S J^T)_ij = sum_kl J_ik S_kl J_jl, written out.
Eigen::Matrix4d MapBySums(const Matrix46d& J, const Matrix6d& S) {
  Eigen::Matrix4d out = Eigen::Matrix4d::Zero();
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j)
      for (int k = 0; k < 6; ++k)
        for (int l = 0; l < 6; ++l) out(i, j) += J(i, k) * S(k, l) * J(j, l);
  return out;
}

TEST(CovarianceMapTest, MapCovarianceIsJSJTransposeBySums) {
  SeedTestRandom(81);
  const Matrix46d J = RandomMatrix<Matrix46d>() * 3.0;
  const Matrix6d S = RandomSpd6();
  const Eigen::Matrix4d expected = MapBySums(J, S);
  // Two summation orders of 36 terms: ~36 eps of the largest entry; 1e-13 leaves 10x margin.
  EXPECT_TRUE(CompareMatrices(MapCovariance(J, S), expected, 1e-13, Tolerance::kRelative));
  EXPECT_TRUE(
      CompareMatrices(MappedVariances(J, S), expected.diagonal(), 1e-13, Tolerance::kRelative));
  Eigen::Matrix4d acc = Eigen::Matrix4d::Identity();
  AddMappedCovariance(J, S, &acc);
  EXPECT_TRUE(CompareMatrices(acc, Eigen::Matrix4d(expected + Eigen::Matrix4d::Identity()), 1e-13,
                              Tolerance::kRelative));
}

TEST(CovarianceMapTest, RotateCovarianceIsUndoneByTheInverseRotation) {
  SeedTestRandom(82);
  const Matrix6d R = Eigen::HouseholderQR<Matrix6d>(RandomMatrix<Matrix6d>()).householderQ();
  const Matrix6d C = RandomSpd6();
  const Matrix6d rotated = RotateCovariance<6>(R, C);
  // R^T (R C R^T) R = C and tr(R C R^T) = tr(C) for orthogonal R: rounding of two 6x6
  // congruences, ~1e-15 x |C| each; 1e-13 relative leaves a wide margin.
  EXPECT_TRUE(
      CompareMatrices(Matrix6d(R.transpose() * rotated * R), C, 1e-13, Tolerance::kRelative));
  EXPECT_NEAR(rotated.trace(), C.trace(), 1e-13 * C.trace());
}

TEST(CovarianceMapTest, LocalDiagonalStateCovarianceHasTheSigmasAlongTheLocalAxes) {
  SeedTestRandom(83);
  const Matrix3d R = Eigen::HouseholderQR<Matrix3d>(RandomMatrix<Matrix3d>()).householderQ();
  const Vector3d sigma_r(1.0, 20.0, 300.0);  // km
  const Vector3d sigma_v(1e-5, 2e-4, 3e-3);  // km/s
  const Matrix6d W = LocalDiagonalStateCovariance(R, sigma_r, sigma_v);
  // Along local axis k (column k of R): variance sigma_k^2; across axes 0; no position-velocity
  // correlation (exactly). Rounding ~eps x the largest sigma^2 of the block: 1e-14 of it.
  for (int k = 0; k < 3; ++k) {
    for (int l = 0; l < 3; ++l) {
      const double pr = R.col(k).dot(W.topLeftCorner<3, 3>() * R.col(l));
      const double pv = R.col(k).dot(W.bottomRightCorner<3, 3>() * R.col(l));
      EXPECT_NEAR(pr, k == l ? sigma_r(k) * sigma_r(k) : 0.0, 1e-14 * 300.0 * 300.0);
      EXPECT_NEAR(pv, k == l ? sigma_v(k) * sigma_v(k) : 0.0, 1e-14 * 3e-3 * 3e-3);
    }
  }
  const double cross_rv = W.topRightCorner<3, 3>().cwiseAbs().maxCoeff();
  const double cross_vr = W.bottomLeftCorner<3, 3>().cwiseAbs().maxCoeff();
  EXPECT_EQ(cross_rv, 0.0);
  EXPECT_EQ(cross_vr, 0.0);
  EXPECT_EQ((W - W.transpose()).cwiseAbs().maxCoeff(), 0.0);
}

}  // namespace
}  // namespace lincov
