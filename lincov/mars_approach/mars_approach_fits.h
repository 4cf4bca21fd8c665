#pragma once
// The regression fits of the Mars approach (seed 003): the linear statistics of the periapsis
// radius (or the inclination) given the deviation D along a direction (the conditional sigma
// from W, by the engine's ObserveScalarAlong), and the same fitted through the Monte Carlo
// points (least-squares line and parabola), as the seed's "lines faired through the data".
#include <cstddef>
#include <utility>
#include <vector>

#include "lincov/mars_approach/mars_approach_monte_carlo.h"
#include "lincov/mars_approach/mars_approach_reference.h"
#include "models/types.h"

namespace lincov {

/// Gradient of the periapsis radius of the osculating conic w.r.t. the state (6x1: km/km,
/// km/(km/s)), exact (ceres::Jet).
Vector6d PeriapsisRadiusGradient(const Vector6d& x, double mu);

/// Linear-Gaussian statistics of y = g.dx given D = a.dx for dx ~ (0, W): slope Cov(y, D) /
/// Var(D), scatter sqrt(Var(y) - Cov^2 / Var(D)) (the conditional sigma of y given D), sigma_y.
struct ConditionalFit {
  double slope{0.0};
  double scatter{0.0};
  double sigma_y{0.0};
};
ConditionalFit ConditionalLinearFit(const Vector6d& a, const Vector6d& g, const Matrix6d& w);

/// Least-squares line y = c0 + k d through the points (d[i], y[i]): {k, residual sigma with
/// n - 2 degrees of freedom} (units of y per unit of d, units of y).
std::pair<double, double> FitLine(const std::vector<double>& d, const std::vector<double>& y);

namespace mars {

/// The osculating conic's periapsis radius (km) and inclination (rad, to the x-y plane) of a
/// state [r; v] (6x1, km, km/s), as templates (ceres::Jet for exact gradients).
template <typename T>
T PeriapsisRadiusT(const Eigen::Matrix<T, 6, 1>& x, double mu) {
  const Eigen::Matrix<T, 3, 1> r = x.template head<3>(), v = x.template tail<3>();
  const Eigen::Matrix<T, 3, 1> h = r.cross(v);
  const Eigen::Matrix<T, 3, 1> e_vec = v.cross(h) / mu - r / sqrt(r.squaredNorm());
  const T e = sqrt(e_vec.squaredNorm());
  return h.squaredNorm() / mu / (T(1.0) + e);
}

template <typename T>
T InclinationT(const Eigen::Matrix<T, 6, 1>& x) {
  const Eigen::Matrix<T, 3, 1> h = x.template head<3>().cross(x.template tail<3>());
  return atan2(sqrt(h(0) * h(0) + h(1) * h(1)), h(2));
}

/// Gradient of the inclination (rad per km, rad per km/s), exact (ceres::Jet).
Vector6d InclinationGradient(const Vector6d& x);

/// Residual sigma about the least-squares parabola y = c0 + c1 D + c2 D^2 (n - 3 degrees of
/// freedom; units of y): the seed's lines were "faired through the data points", i.e. not
/// necessarily straight; the curvature of r_p(D) for large dispersions (pattern B) is not
/// scatter.
double QuadraticResidual(const std::vector<double>& d, const std::vector<double>& y);

/// Linear and Monte Carlo statistics of a quantity (r_p or inclination) against D along l.
struct Stats {
  ConditionalFit lin;
  double slope_mc, scatter_mc, scatter_mc_quadratic;
};

/// Stats at evaluation time j (nominal xn there, W there) for pattern index pi.
Stats FitStats(const ApproachSetup& s, const ApproachMonteCarlo& mc, int pi, std::size_t j,
               const Vector6d& xn, const Matrix6d& w, const Vector3d& l, bool inclination);

}  // namespace mars
}  // namespace lincov
