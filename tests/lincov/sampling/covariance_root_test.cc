#include "lincov/sampling/covariance_root.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <limits>
#include <string>

#include "models/types.h"
#include "tests/test_random.h"

namespace lincov {
namespace {

/// Q diag(lambda) Q^T with a fixed rotation Q, scaled by D (entries of different units, as a
/// km / km/s covariance): a PSD matrix whose rank and spectrum are known by construction.
template <int N>
Eigen::Matrix<double, N, N> Constructed(const Eigen::Matrix<double, N, 1>& lambda,
                                        const Eigen::Matrix<double, N, 1>& d) {
  using Mat = Eigen::Matrix<double, N, N>;
  const Mat q = Eigen::HouseholderQR<Mat>(lincov::testing::RandomMatrix<Mat>()).householderQ();
  const Mat m = d.asDiagonal() * q * lambda.asDiagonal() * q.transpose() * d.asDiagonal();
  return 0.5 * (m + m.transpose());
}

// F F^T reproduces W to 1e-12 of W's largest entry: the factor costs a few eps (2.2e-16) x N
// roundings per entry after unit-diagonal scaling; 1e-12 is ~4 orders above that and far below
// any error a wrong factor (a missing scale, a transposed V) would make (O(1)).
TEST(CovarianceFactor, ReproducesFullRankAndSingularW) {
  Vector6d d;
  d << 1e3, 2e3, 5e2, 1e-3, 2e-3, 5e-4;  // km and km/s scales
  Vector6d full, singular;
  full << 4.0, 3.0, 2.0, 1.0, 0.5, 0.1;
  singular << 4.0, 3.0, 2.0, 0.0, 0.0, 0.0;  // rank 3: a Cholesky factor would refuse it
  for (const Vector6d& lambda : {full, singular}) {
    const Matrix6d w = Constructed<6>(lambda, d);
    const Matrix6d f = CovarianceFactor<6>(w, "test W");
    EXPECT_LE((f * f.transpose() - w).cwiseAbs().maxCoeff(), 1e-12 * w.cwiseAbs().maxCoeff());
  }
  const Matrix3d w3 = Constructed<3>(Vector3d(2.0, 1.0, 0.0), Vector3d(1.0, 10.0, 100.0));
  const Matrix3d f3 = CovarianceFactor<3>(w3, "test W3");
  EXPECT_LE((f3 * f3.transpose() - w3).cwiseAbs().maxCoeff(), 1e-12 * w3.cwiseAbs().maxCoeff());
  // A zero covariance (no spread) has the zero factor.
  EXPECT_EQ(CovarianceFactor<3>(Matrix3d::Zero(), "zero"), Matrix3d::Zero());
}

// A non-PSD W is refused, the message naming `what` and the smallest eigenvalue (RequirePsd).
TEST(CovarianceFactor, RefusesNonPsdNamingWhatAndItsSmallestEigenvalue) {
  const Matrix3d w = Vector3d(1.0, 2.0, -0.5).asDiagonal();
  try {
    CovarianceFactor<3>(w, "W of the test");
    FAIL() << "a W with eigenvalue -0.5 was accepted";
  } catch (const NumericalError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("W of the test"), std::string::npos) << what;
    EXPECT_NE(what.find("smallest eigenvalue -0.5,"), std::string::npos) << what;
  }
  Matrix6d nan = Matrix6d::Identity();
  nan(2, 3) = nan(3, 2) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(CovarianceFactor<6>(nan, "NaN W"), NumericalError);
}

}  // namespace
}  // namespace lincov
