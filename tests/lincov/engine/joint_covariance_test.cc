// The joint [x; e] maps against the event equations applied to vectors: for Sigma = z z^T
// (rank one) each map must give (z') (z')^T with z' the vector after the event, written here
// from the equations of joint_covariance.h (e = x - x_hat), and each noise term must add its
// covariance to the right block only. A sign error in any block (e.g. x_hat = x + e, the
// convention circumlunar once used) changes z' and fails.
#include "lincov/engine/joint_covariance.h"

#include <gtest/gtest.h>

#include "tests/test_util.h"

namespace lincov {
namespace {

using testing::CompareMatrices;
using Vector12d = Eigen::Matrix<double, 12, 1>;

// Entries O(1) with mixed signs; deterministic (no library random numbers).
template <int R, int C>
Eigen::Matrix<double, R, C> Pattern(double seed) {
  Eigen::Matrix<double, R, C> m;
  for (int i = 0; i < R; ++i) {
    for (int j = 0; j < C; ++j) m(i, j) = std::sin(seed + 1.3 * i + 0.7 * j * j + 0.1 * i * j);
  }
  return m;
}

// Products of O(1) entries in 12x12 maps: rounding of a few 1e-16 per operation; 1e-12 absolute
// on O(10) entries leaves room for the dozen products and sums while catching any sign error
// (which changes entries by O(1)).
constexpr double kTol = 1e-12;

TEST(JointCovariance, PropagationActsOnBothHalves) {
  const Matrix6d phi = Pattern<6, 6>(0.3);
  const Vector12d z = Pattern<12, 1>(1.1);
  Vector12d z1;
  z1 << phi * z.head<6>(), phi * z.tail<6>();
  Matrix12d sigma = z * z.transpose();
  PropagateJoint(phi, &sigma);
  EXPECT_TRUE(CompareMatrices(sigma, z1 * z1.transpose(), kTol));
}

TEST(JointCovariance, ObservationMovesOnlyTheErrorAndAddsKRKt) {
  const Eigen::Matrix<double, 6, 3> K = Pattern<6, 3>(0.5);
  const Eigen::Matrix<double, 3, 6> H = Pattern<3, 6>(2.0);
  const Vector12d z = Pattern<12, 1>(0.9);
  Vector12d z1 = z;
  z1.tail<6>() = z.tail<6>() - K * (H * z.tail<6>());  // e <- (I - K H) e
  Matrix12d sigma = z * z.transpose();
  ObserveJoint<3>(K, H, Matrix3d::Zero(), &sigma);
  EXPECT_TRUE(CompareMatrices(sigma, z1 * z1.transpose(), kTol));
  // Noise: only the ee block gains K R K^T.
  const Matrix3d R = Vector3d(1.0, 2.0, 3.0).asDiagonal();
  Matrix12d with_noise = z * z.transpose();
  ObserveJoint<3>(K, H, R, &with_noise);
  Matrix12d expected = z1 * z1.transpose();
  expected.bottomRightCorner<6, 6>() += K * R * K.transpose();
  EXPECT_TRUE(CompareMatrices(with_noise, expected, kTol));
}

TEST(JointCovariance, ScalarObservationIsTheOneRowCase) {
  const Vector6d K = Pattern<6, 1>(0.2);
  const RowVector6d H = Pattern<1, 6>(1.7);
  const Vector12d z = Pattern<12, 1>(0.4);
  Vector12d z1 = z;
  z1.tail<6>() -= K * H.dot(z.tail<6>());
  Matrix12d sigma = z * z.transpose();
  ObserveJoint<1>(K, H, Eigen::Matrix<double, 1, 1>::Zero(), &sigma);
  EXPECT_TRUE(CompareMatrices(sigma, z1 * z1.transpose(), kTol));
}

TEST(JointCovariance, CorrectionUsesTheEstimateXMinusE) {
  const Matrix36d G = Pattern<3, 6>(0.8);
  const Vector12d z = Pattern<12, 1>(1.9);
  const Vector6d x = z.head<6>(), e = z.tail<6>();
  const Vector3d dv = G * (x - e);  // commanded from the estimate x_hat = x - e
  Vector12d z1 = z;
  z1.segment<3>(3) += dv;
  Matrix12d sigma = z * z.transpose();
  EXPECT_TRUE(CompareMatrices(CommandedCovariance(G, sigma), dv * dv.transpose(), kTol));
  EXPECT_TRUE(CompareMatrices(EstimateCovariance(sigma), (x - e) * (x - e).transpose(), kTol));
  const Matrix3d S = Vector3d(1.0, 4.0, 9.0).asDiagonal();
  const Matrix3d S_M = Vector3d(2.0, 3.0, 5.0).asDiagonal();
  CorrectJoint(G, S, S_M, &sigma);
  Matrix12d expected = z1 * z1.transpose();
  expected.block<3, 3>(3, 3) += S;    // eta moves x (and x_hat alike): e unchanged by it
  expected.block<3, 3>(9, 9) += S_M;  // mu: the measured correction's error enters e
  EXPECT_TRUE(CompareMatrices(sigma, expected, kTol));
}

}  // namespace
}  // namespace lincov
