#include "models/angle_error_partials.h"

#include <gtest/gtest.h>

#include <stdexcept>

#include "models/constants.h"
#include "tests/test_util.h"

namespace lincov::models {
namespace {

using constants::kRadiusMoon;
using lincov::testing::ExpectSecondOrder;
using lincov::testing::TaylorRemainders;

// The names are the rows of AngleMeasurement::z (observation.h: [A, alpha, delta]); anything else
// is not an angle the lunar return measures. A swapped table (e.g. right ascension at row 2)
// fails.
TEST(AngleErrorPartials, QuantityNamesAreTheRowsOfZ) {
  EXPECT_EQ(AngleQuantityIndex("subtense"), 0);
  EXPECT_EQ(AngleQuantityIndex("right_ascension"), 1);
  EXPECT_EQ(AngleQuantityIndex("declination"), 2);
  EXPECT_FALSE(AngleQuantityIndex("range").has_value());
  EXPECT_FALSE(AngleQuantityIndex("Subtense").has_value());
  for (int i = 0; i < 3; ++i) EXPECT_EQ(AngleQuantityIndex(AngleQuantityName(i)), i);
  EXPECT_THROW(AngleQuantityName(3), std::out_of_range);
}

// A bias on listed angles: z + b e_S, so the column is exactly 1 on each listed row, 0 elsewhere.
TEST(AngleErrorPartials, BiasColumnIsOneOnEachListedAngle) {
  EXPECT_EQ(AngleBiasColumn({1}), Vector3d(0, 1, 0));
  EXPECT_EQ(AngleBiasColumn({0, 2}), Vector3d(1, 0, 1));
  EXPECT_EQ(AngleBiasColumn({2, 1, 0}), Vector3d::Ones());
  EXPECT_THROW(AngleBiasColumn({1, 1}), std::invalid_argument);
  EXPECT_THROW(AngleBiasColumn({3}), std::invalid_argument);
}

// The Moon's ephemeris position partials against ObserveBody itself with the Moon shifted by
// eps dr_M (residuals through MeasurementResidual: the right-ascension wrap does not enter):
// the Taylor remainder falls as eps^2. Geometries: the Moon 11,000 km and 60,000 km away (the
// subtense row large and small), dr_M = 30 km along random-ish directions, eps 1 .. 1/8: the
// remainders (~(30 km / rho)^2 rad ~ 1e-6 .. 1e-8 rad) stay far above rounding (~1e-16 rad).
// A wrong sign (dz/dr_M = +H_r) or a dropped subtense row gives order 1 (or a remainder ~ the
// first-order term).
TEST(AngleErrorPartials, MoonPositionPartialsPassTheTaylorTest) {
  const Vector3d r_moon(-300000.0, 200000.0, 100000.0);
  const Vector3d vehicles[] = {{-290000.0, 195000.0, 102000.0}, {-250000.0, 180000.0, 80000.0}};
  const Vector3d dirs[] = {{30.0, -10.0, 20.0}, {-5.0, 25.0, 30.0}, {0.0, 0.0, 30.0}};
  const std::vector<double> eps = {1.0, 0.5, 0.25, 0.125};
  for (const Vector3d& r : vehicles) {
    const AngleMeasurement m0 = ObserveBody(r, r_moon, kRadiusMoon);
    const Matrix3d jac = BodyPositionPartials(m0);
    const auto f = [&](const Eigen::VectorXd& dr) -> Eigen::VectorXd {
      return MeasurementResidual(ObserveBody(r, r_moon + Vector3d(dr), kRadiusMoon).z, m0.z);
    };
    for (const Vector3d& d : dirs) {
      const auto rem = TaylorRemainders(f, Eigen::VectorXd::Zero(3), Eigen::MatrixXd(jac),
                                        Eigen::VectorXd(d), Eigen::VectorXd::Ones(3), eps);
      EXPECT_TRUE(ExpectSecondOrder(rem, eps, 1.8, 2.2)) << r.transpose() << " / " << d.transpose();
    }
    // The subtense row: moving the Moon away from the vehicle shrinks the subtense.
    const Vector3d away = (r_moon - r).normalized();
    EXPECT_LT((jac * away)(0), 0.0);
  }
}

}  // namespace
}  // namespace lincov::models
