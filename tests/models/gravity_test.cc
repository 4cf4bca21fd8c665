#include "models/gravity.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <stdexcept>
#include <utility>
#include <vector>

#include "models/constants.h"
#include "models/time_scales.h"
#include "tests/test_util.h"

namespace lincov::models {
namespace {

using lincov::testing::CentralDifferenceJacobian;
using lincov::testing::CompareMatrices;
using lincov::testing::Tolerance;

class GravityTest : public ::testing::Test {
 protected:
  void SetUp() override {
    t0_ = UtcIsoToTdbSeconds("1969-07-22T05:00:00");
    ephemeris_ = std::make_shared<EphemerisTable>(t0_ - 86400.0, t0_ + 4 * 86400.0);
  }
  double t0_{};
  std::shared_ptr<EphemerisTable> ephemeris_;
};

// Oracle: central differences of the acceleration. Step h = 1e-5 of the distance to the nearest
// attracting body: truncation ~ (h/d)^2 = 1e-10 relative, round-off ~ eps / (h/d) = 1e-11
// relative, both well inside the 1e-7 relative tolerance the issue asks for.
TEST_F(GravityTest, GradientMatchesCentralDifferences) {
  const PointMassGravity g = PointMassGravity::EarthMoonSun(ephemeris_);
  const Vector3d moon = ephemeris_->Position(Body::kMoon, t0_);
  for (const Vector3d& r : {Vector3d(7000.0, 1000.0, -500.0), Vector3d(200000.0, -50000.0, 3e4),
                            Vector3d(moon + Vector3d(3000.0, -2000.0, 1000.0))}) {
    Vector3d a;
    Matrix3d grad;
    g.AccelerationAndGradient(t0_, r, &a, &grad);
    EXPECT_TRUE(CompareMatrices(a, g.Acceleration(t0_, r), 1e-15, Tolerance::kRelative));
    const double h = 1e-5 * std::min(r.norm(), (r - moon).norm());
    const Eigen::MatrixXd fd = CentralDifferenceJacobian(
        [&](const Eigen::VectorXd& x) -> Eigen::VectorXd {
          return g.Acceleration(t0_, Vector3d(x));
        },
        Eigen::VectorXd(r), Eigen::VectorXd::Constant(3, h));
    EXPECT_TRUE(CompareMatrices(grad, fd, 1e-7, Tolerance::kRelative))
        << "at r = " << r.transpose();
    // The gradient of a potential is symmetric.
    EXPECT_TRUE(CompareMatrices(grad, grad.transpose(), 1e-15, Tolerance::kRelative));
  }
}

// Oracle: Newton. Near the Earth the Moon and Sun perturb by ~1e-7 of the central term, so at
// 7000 km the acceleration is mu/r^2 to 1e-6 relative; in the Moon's vicinity the Moon dominates.
TEST_F(GravityTest, LimitsAreNewtonian) {
  const PointMassGravity g = PointMassGravity::EarthMoonSun(ephemeris_);
  const Vector3d r(7000.0, 0.0, 0.0);
  EXPECT_NEAR(g.Acceleration(t0_, r).norm(), constants::kGmEarth / (7000.0 * 7000.0),
              1e-6 * constants::kGmEarth / (7000.0 * 7000.0));
  const Vector3d moon = ephemeris_->Position(Body::kMoon, t0_);
  const Vector3d rel(1847.4, 0.0, 0.0);
  const Vector3d a = g.Acceleration(t0_, moon + rel);
  const double lunar = constants::kGmMoon / (1847.4 * 1847.4);
  EXPECT_NEAR(a.dot(-rel.normalized()), lunar, 2e-3 * lunar);  // tidal terms ~ 1e-3 of it
  const PointMassGravity earth = PointMassGravity::EarthOnly();
  EXPECT_TRUE(CompareMatrices(earth.Acceleration(0.0, r),
                              Vector3d(-constants::kGmEarth / 49e6, 0, 0), 1e-15,
                              Tolerance::kRelative));
}

// Oracle: the (t, r) forms. The forms with the bodies given (computed once per time and shared
// by the truth and the estimate in Propagator::PropagatePair) do the same operations, so the
// same bits (EXPECT_EQ); bodies taken at another time, or the Moon's indirect term paired with
// the Sun's mass, fail by far more than rounding. Also checks the Moon-and-Sun list in either
// order and a single body.
TEST_F(GravityTest, BodiesGivenOnceGiveTheSameBits) {
  const Vector3d r(150000.0, 230000.0, 90000.0);
  const std::vector<std::vector<ThirdBody>> lists = {
      {{Body::kMoon, constants::kGmMoon}, {Body::kSun, constants::kGmSun}},
      {{Body::kSun, constants::kGmSun}, {Body::kMoon, constants::kGmMoon}},
      {{Body::kMoon, constants::kGmMoon}}};
  for (const auto& list : lists) {
    const PointMassGravity g(constants::kGmEarth, list, ephemeris_);
    for (double t = t0_; t < t0_ + 3 * 86400.0; t += 7777.0) {
      const ThirdBodyPositions bodies = g.BodiesAt(t);
      EXPECT_EQ(g.Acceleration(bodies, r), g.Acceleration(t, r));
      Vector3d a1, a2;
      Matrix3d g1, g2;
      g.AccelerationAndGradient(bodies, r, &a1, &g1);
      g.AccelerationAndGradient(t, r, &a2, &g2);
      EXPECT_EQ(a1, a2);
      EXPECT_EQ(g1, g2);
      EXPECT_EQ(a1, g.Acceleration(t, r));
    }
  }
  // The indirect term is the body's r / |r|^3 (a one-body sum, by hand).
  const PointMassGravity moon_only(constants::kGmEarth, {{Body::kMoon, constants::kGmMoon}},
                                   ephemeris_);
  const Vector3d rm = ephemeris_->Position(Body::kMoon, t0_);
  const Vector3d d = rm - r;
  const Vector3d expected =
      -constants::kGmEarth / std::pow(r.norm(), 3) * r +
      constants::kGmMoon * (d / std::pow(d.norm(), 3) - rm / std::pow(rm.norm(), 3));
  EXPECT_TRUE(
      CompareMatrices(moon_only.Acceleration(t0_, r), expected, 1e-14, Tolerance::kRelative));
}

/// The Sun where the ephemeris has it, from a source of its own (as a non-geocentric scenario
/// gives its third bodies).
class SunFromTable : public BodyPositionSource {
 public:
  explicit SunFromTable(std::shared_ptr<const EphemerisTable> e) : e_(std::move(e)) {}
  Vector3d Position(double t) const override { return e_->Position(Body::kSun, t); }

 private:
  std::shared_ptr<const EphemerisTable> e_;
};

// A third body with a position source of its own gives the same acceleration and gradient bits
// as the same body from the ephemeris (the source replaces only where the position comes from),
// needs no ephemeris, and a body with neither is refused.
TEST_F(GravityTest, ThirdBodyFromItsOwnPositionSource) {
  const PointMassGravity from_ephemeris(constants::kGmEarth, {{Body::kSun, constants::kGmSun}},
                                        ephemeris_);
  const PointMassGravity from_source(
      constants::kGmEarth,
      {{Body::kSun, constants::kGmSun, std::make_shared<const SunFromTable>(ephemeris_)}}, nullptr);
  const Vector3d r(3.0e5, -1.2e5, 4.0e4);
  const double t = t0_ + 3600.0;
  EXPECT_EQ(from_source.Acceleration(t, r), from_ephemeris.Acceleration(t, r));
  Vector3d a1, a2;
  Matrix3d g1, g2;
  from_source.AccelerationAndGradient(t, r, &a1, &g1);
  from_ephemeris.AccelerationAndGradient(t, r, &a2, &g2);
  EXPECT_EQ(a1, a2);
  EXPECT_EQ(g1, g2);
  EXPECT_THROW(PointMassGravity(constants::kGmEarth, {{Body::kSun, constants::kGmSun}}, nullptr),
               std::invalid_argument);
}

TEST_F(GravityTest, ThirdBodyOffsetMovesTheBodyAndNothingElse) {
  // Oracle: the point-mass formula of the file comment evaluated here with the Moon at the
  // ephemeris position + offset. Tolerance 1e-14 relative: the same terms summed in another
  // order (a few ulps of the largest, the Earth's).
  const Vector3d offset(3.0, -2.0, 1.5);  // km
  const PointMassGravity moved(constants::kGmEarth,
                               {{Body::kMoon, constants::kGmMoon, nullptr, offset}}, ephemeris_);
  const PointMassGravity plain(constants::kGmEarth, {{Body::kMoon, constants::kGmMoon}},
                               ephemeris_);
  const Vector3d r(2.0e5, 1.5e5, -3.0e4);
  const Vector3d rm = ephemeris_->Position(Body::kMoon, t0_) + offset;
  const Vector3d d = rm - r;
  const Vector3d expected =
      -constants::kGmEarth * r / std::pow(r.norm(), 3) +
      constants::kGmMoon * (d / std::pow(d.norm(), 3) - rm / std::pow(rm.norm(), 3));
  const Vector3d a = moved.Acceleration(t0_, r);
  EXPECT_LT((a - expected).norm(), 1e-14 * expected.norm());
  // It moved: by ~6e-8 of the total here (the Moon ~2e5 km away), far above rounding (1e-16).
  EXPECT_GT((a - plain.Acceleration(t0_, r)).norm(), 1e-8 * expected.norm());
  EXPECT_EQ(moved.BodiesAt(t0_).r[0], rm);
  // A zero offset is the plain model bit for bit.
  const PointMassGravity zero(constants::kGmEarth,
                              {{Body::kMoon, constants::kGmMoon, nullptr, Vector3d::Zero()}},
                              ephemeris_);
  EXPECT_EQ(zero.Acceleration(t0_, r), plain.Acceleration(t0_, r));
}

}  // namespace
}  // namespace lincov::models
