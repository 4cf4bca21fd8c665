// Lagrange and Hermite interpolation of sampled states (issue 19). Oracle: an interpolant of
// degree d reproduces every polynomial of degree <= d exactly (to round-off) and not one of
// degree d + 1; it returns the sample itself at a sample time.
#include "transition/state_interpolation.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <vector>

namespace lincov::transition {
namespace {

// Position p(t) = sum_k c_k s^k per axis (s = t / T), velocity p'(t).
Vector6d PolynomialState(int degree, double t) {
  constexpr double kT = 12000.0;  // the span: s in [0, 1], terms of one size
  const double s = t / kT;
  Vector6d x = Vector6d::Zero();
  for (int k = 0; k <= degree; ++k) {
    const Vector3d c(1.0 + k, -0.5 * k, 0.25 * k * k);
    x.head<3>() += c * std::pow(s, k);
    if (k > 0) x.tail<3>() += c * k * std::pow(s, k - 1) / kT;
  }
  return x;
}

std::vector<double> UnevenTimes(int n) {
  std::vector<double> t;
  for (int i = 0; i < n; ++i) t.push_back(600.0 * i + 37.0 * std::sin(i));  // not a grid
  return t;
}

StateInterpolator Make(InterpolationMethod m, int degree, int samples_degree, int n) {
  std::vector<double> t = UnevenTimes(n);
  std::vector<Vector6d> x;
  for (double ti : t) x.push_back(PolynomialState(samples_degree, ti));
  return StateInterpolator(t, x, m, degree);
}

// Degree 8 through 9 of 20 samples: a degree-8 polynomial to 1e-12 of its size (terms of one
// size on s in [0, 1]: round-off ~1e-15 times the Lebesgue constant of 9 uneven points, ~1e2),
// a degree-9 one off by far more.
TEST(StateInterpolation, LagrangeReproducesItsDegreeOnly) {
  const StateInterpolator exact = Make(InterpolationMethod::kLagrange, 8, 8, 20);
  const StateInterpolator over = Make(InterpolationMethod::kLagrange, 8, 9, 20);
  double worst = 0.0, over_worst = 0.0;
  for (double t = 0.0; t <= exact.back(); t += 97.0) {
    const Vector6d x = PolynomialState(8, t);
    worst = std::max(worst, (exact.State(t) - x).head<3>().norm() / x.head<3>().norm());
    const Vector6d y = PolynomialState(9, t);
    over_worst = std::max(over_worst, (over.State(t) - y).head<3>().norm() / y.head<3>().norm());
  }
  EXPECT_LT(worst, 1e-12);
  // One degree more is not reproduced: its error is round-off times 1e3 at least (a window of
  // d points, i.e. degree d - 1, would also miss the degree-d polynomial above by far more).
  EXPECT_GT(over_worst, 1e3 * std::max(worst, 1e-16));
}

// Hermite degree 7: 4 samples with positions and velocities, a degree-7 polynomial's position and
// velocity reproduced (velocity relative to its size ~1e-1 km/s), a degree-8 one not.
TEST(StateInterpolation, HermiteReproducesItsDegreeAndDerivative) {
  EXPECT_EQ(SamplesNeeded(InterpolationMethod::kHermite, 7), 4);
  EXPECT_EQ(SamplesNeeded(InterpolationMethod::kHermite, 8), 5);
  EXPECT_EQ(SamplesNeeded(InterpolationMethod::kLagrange, 8), 9);
  const StateInterpolator exact = Make(InterpolationMethod::kHermite, 7, 7, 12);
  const StateInterpolator over = Make(InterpolationMethod::kHermite, 7, 8, 12);
  double worst_r = 0.0, worst_v = 0.0, over_worst = 0.0;
  for (double t = 0.0; t <= exact.back(); t += 53.0) {
    const Vector6d x = PolynomialState(7, t);
    const Vector6d d = exact.State(t) - x;
    worst_r = std::max(worst_r, d.head<3>().norm() / x.head<3>().norm());
    worst_v = std::max(worst_v, d.tail<3>().norm() / x.tail<3>().norm());
    const Vector6d y = PolynomialState(8, t);
    over_worst = std::max(over_worst, (over.State(t) - y).head<3>().norm() / y.head<3>().norm());
  }
  EXPECT_LT(worst_r, 1e-12);
  EXPECT_LT(worst_v, 1e-11);
  EXPECT_GT(over_worst, 1e3 * std::max(worst_r, 1e-16));
}

TEST(StateInterpolation, SampleTimesReturnTheSamplesAndBadInputIsRefused) {
  const StateInterpolator lag = Make(InterpolationMethod::kLagrange, 8, 9, 20);
  const StateInterpolator her = Make(InterpolationMethod::kHermite, 7, 9, 20);
  for (std::size_t i = 0; i < lag.times().size(); ++i) {
    EXPECT_EQ(lag.State(lag.times()[i]), lag.states()[i]);
    EXPECT_EQ(her.State(her.times()[i]), her.states()[i]);
  }
  EXPECT_THROW(lag.State(-1.0), std::out_of_range);
  EXPECT_THROW(Make(InterpolationMethod::kLagrange, 8, 8, 8), std::invalid_argument);
  EXPECT_THROW(Make(InterpolationMethod::kHermite, 9, 8, 4), std::invalid_argument);
  EXPECT_THROW(StateInterpolator({0.0, 1.0, 1.0}, std::vector<Vector6d>(3, Vector6d::Zero()),
                                 InterpolationMethod::kLagrange, 1),
               std::invalid_argument);
}

}  // namespace
}  // namespace lincov::transition
