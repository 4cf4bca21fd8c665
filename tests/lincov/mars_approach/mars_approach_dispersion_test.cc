#include "lincov/mars_approach/mars_approach_dispersion.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>

#include "lincov/mars_approach/mars_approach_config.h"
#include "models/approach_guidance.h"
#include "models/constants.h"
#include "models/ephemeris.h"
#include "models/kepler.h"
#include "models/time_scales.h"
#include "reports/figure.h"
#include "tests/lincov/mars_approach/mars_approach_test_util.h"
#include "tests/models/low_precision_ephemeris.h"
#include "tests/test_util.h"

namespace lincov {
namespace {

namespace c = constants;
using testing::SmallMarsConfig;
using testing::SmallMarsResults;
using testing::SmallMarsRow;

// The midcourse velocity covariance's exact moments against samples of e u(eps_in, eps_out)
// drawn here (N = 200000: relative standard error of a second moment ~ sqrt(2/N) ~ 0.3 %; the
// small out-of-plane term has a kurtosis ~ 9 from the product e sin(eps), so 4 % there).
TEST(MarsApproachDispersionTest, MidcourseCovarianceMatchesSamples) {
  const MarsApproachNominal n = BuildMarsApproachNominal(SmallMarsConfig());
  const Vector6d x = n.StateBefore(10.0 * c::kSecondsPerDay);
  const Vector3d v = x.tail<3>().normalized();
  const Vector3d h = x.head<3>().cross(x.tail<3>()).normalized();
  const Vector3d nn = v.cross(h);
  const double s_dv = 2e-3, s_in = 1.8 * c::kDegToRad, s_out = 0.7 * c::kDegToRad;
  const Matrix3d w = MidcourseVelocityCovariance(x, MidcoursePattern::kAlongV, s_dv, s_in, s_out);
  std::mt19937_64 rng(11);
  std::normal_distribution<double> normal;
  Matrix3d sample = Matrix3d::Zero();
  constexpr int kN = 200000;
  for (int i = 0; i < kN; ++i) {
    const double e = s_dv * normal(rng), ei = s_in * normal(rng), eo = s_out * normal(rng);
    const Vector3d u = std::cos(eo) * (std::cos(ei) * v + std::sin(ei) * nn) + std::sin(eo) * h;
    sample += e * e * u * u.transpose() / kN;
  }
  EXPECT_NEAR(v.dot(w * v), v.dot(sample * v), 0.015 * v.dot(w * v));
  EXPECT_NEAR(nn.dot(w * nn), nn.dot(sample * nn), 0.04 * nn.dot(w * nn));
  EXPECT_NEAR(h.dot(w * h), h.dot(sample * h), 0.04 * h.dot(w * h));
}
// Two-body W against its definition with the exact Kepler STM (models::KeplerStm, no
// integration, and the product written here): W = Phi diag(0, W_v) Phi^T, Phi = Phi(tb, t_mc),
// at the Table I and sweep times. The STM of the flow is ~1e-10 from Kepler's (reference test):
// 1e-8 of each 3x3 block. W is PSD of rank 3 (three velocity errors): its three smallest
// eigenvalues are rounding, < 1e-12 of the largest.
TEST(MarsApproachDispersionTest, TwoBodyWIsTheKeplerStmImageOfTheMidcourseCovariance) {
  const MarsApproachConfig cfg = SmallMarsConfig();
  const MarsApproachNominal n = BuildMarsApproachNominal(cfg);
  const double t_mc = cfg.midcourse_days_before_periapsis * c::kSecondsPerDay;
  const Vector6d x_mc = n.StateBefore(t_mc);
  for (MidcoursePattern p : {MidcoursePattern::kAlongV, MidcoursePattern::kNormalV}) {
    const Matrix3d wv = MidcourseVelocityCovariance(
        x_mc, p, cfg.dv_sigma_mps / 1000.0, cfg.pointing_in_plane_sigma_deg * c::kDegToRad,
        cfg.pointing_out_of_plane_sigma_deg * c::kDegToRad);
    for (const double days : {2.2, 1.0, 0.5}) {
      const double tb = days * c::kSecondsPerDay;
      const Matrix6d phi = models::KeplerStm(x_mc, t_mc - tb, n.mu);
      const Matrix6d want = phi.rightCols<3>() * wv * phi.rightCols<3>().transpose();
      const Matrix6d w = FinalMidcourseDispersion(n, cfg, p, tb);
      EXPECT_TRUE(testing::CompareMatrices(w, want, 1e-8, testing::Tolerance::kRelativePerBlock))
          << PatternName(p) << " " << days << " days";
      const Eigen::SelfAdjointEigenSolver<Matrix6d> eig(w);
      EXPECT_LT(std::abs(eig.eigenvalues()(2)), 1e-12 * eig.eigenvalues()(5));
      EXPECT_GT(eig.eigenvalues()(3), 0.0);
    }
  }
}

}  // namespace
}  // namespace lincov
