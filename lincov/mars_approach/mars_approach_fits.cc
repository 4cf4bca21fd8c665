#include "lincov/mars_approach/mars_approach_fits.h"

#include <ceres/jet.h>

#include <Eigen/QR>
#include <algorithm>
#include <cmath>
#include <tuple>

#include "lincov/engine/covariance_events.h"
#include "models/approach_guidance.h"

namespace lincov {
namespace {

using Jet6 = ceres::Jet<double, 6>;

Eigen::Matrix<Jet6, 6, 1> ToJet(const Vector6d& x) {
  Eigen::Matrix<Jet6, 6, 1> xj;
  for (int i = 0; i < 6; ++i) xj(i) = Jet6(x(i), i);
  return xj;
}

}  // namespace

std::pair<double, double> FitLine(const std::vector<double>& d, const std::vector<double>& y) {
  const std::size_t n = d.size();
  double md = 0, my = 0;
  for (std::size_t i = 0; i < n; ++i) md += d[i], my += y[i];
  md /= n;
  my /= n;
  double sdd = 0, sdy = 0, syy = 0;
  for (std::size_t i = 0; i < n; ++i) {
    sdd += (d[i] - md) * (d[i] - md);
    sdy += (d[i] - md) * (y[i] - my);
    syy += (y[i] - my) * (y[i] - my);
  }
  const double k = sdy / sdd;
  const double rss = std::max(0.0, syy - k * sdy);
  return {k, std::sqrt(rss / static_cast<double>(n - 2))};
}

ConditionalFit ConditionalLinearFit(const Vector6d& a, const Vector6d& g, const Matrix6d& w) {
  // An exact (noise-free) observation of D read along g (lincov/engine).
  const ScalarObservationMoments m = ObserveScalarAlong(a, 0.0, g, w);
  ConditionalFit l;
  l.slope = m.slope;
  l.scatter = std::sqrt(m.variance_after);
  l.sigma_y = std::sqrt(m.variance_before);
  return l;
}

Vector6d PeriapsisRadiusGradient(const Vector6d& x, double mu) {
  return mars::PeriapsisRadiusT(ToJet(x), mu).v;
}

namespace mars {

Vector6d InclinationGradient(const Vector6d& x) { return InclinationT(ToJet(x)).v; }

double QuadraticResidual(const std::vector<double>& d, const std::vector<double>& y) {
  const std::size_t n = d.size();
  Eigen::MatrixXd a(n, 3);
  Eigen::VectorXd b(n);
  double scale = 0;
  for (double v : d) scale = std::max(scale, std::abs(v));
  if (scale == 0) scale = 1;
  for (std::size_t i = 0; i < n; ++i) {
    const double u = d[i] / scale;
    a(i, 0) = 1;
    a(i, 1) = u;
    a(i, 2) = u * u;
    b(i) = y[i];
  }
  const Eigen::VectorXd coef = a.colPivHouseholderQr().solve(b);
  return std::sqrt((a * coef - b).squaredNorm() / static_cast<double>(n - 3));
}

Stats FitStats(const ApproachSetup& s, const ApproachMonteCarlo& mc, int pi, std::size_t j,
               const Vector6d& xn, const Matrix6d& w, const Vector3d& l, bool inclination) {
  Vector6d a = Vector6d::Zero();
  a.head<3>() = l;
  const Vector6d g = inclination ? InclinationGradient(xn) : PeriapsisRadiusGradient(xn, s.mu);
  Stats st{ConditionalLinearFit(a, g, w), 0, 0, 0};
  const int n = s.cfg.samples;
  std::vector<double> dd(n), yy(n);
  const double y0 = inclination ? models::Inclination(xn) : PeriapsisRadiusT(xn, s.mu);
  for (int k = 0; k < n; ++k) {
    const Vector6d& xa = mc[pi][k][j];
    dd[k] = models::DeviationFromPositions(l, xa.head<3>(), xn.head<3>());
    yy[k] = (inclination ? models::Inclination(xa) : PeriapsisRadiusT(xa, s.mu)) - y0;
  }
  std::tie(st.slope_mc, st.scatter_mc) = FitLine(dd, yy);
  st.scatter_mc_quadratic = QuadraticResidual(dd, yy);
  return st;
}

}  // namespace mars
}  // namespace lincov
