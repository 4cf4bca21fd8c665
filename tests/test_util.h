#pragma once
// Shared test helpers: one matrix comparison that explains failures (after Drake's
// CompareMatrices), and a central-difference Jacobian (one template taking a lambda).
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <sstream>
#include <string>

namespace lincov::testing {

enum class Tolerance { kAbsolute, kRelative };

/// Compares a and b element-wise. kAbsolute: |a-b| <= tol; kRelative: |a-b| <= tol * max(|a|_max,
/// |b|_max) (relative to the largest entry, so tiny entries of a large matrix do not dominate).
/// On failure prints both matrices, the difference and the worst entry.
template <typename DA, typename DB>
::testing::AssertionResult CompareMatrices(const Eigen::MatrixBase<DA>& a,
                                           const Eigen::MatrixBase<DB>& b, double tol,
                                           Tolerance kind = Tolerance::kAbsolute) {
  if (a.rows() != b.rows() || a.cols() != b.cols()) {
    return ::testing::AssertionFailure() << "size mismatch: " << a.rows() << "x" << a.cols()
                                         << " vs " << b.rows() << "x" << b.cols();
  }
  const Eigen::MatrixXd diff = (a.template cast<double>() - b.template cast<double>());
  double scale = 1.0;
  if (kind == Tolerance::kRelative) {
    scale = std::max(a.template cast<double>().cwiseAbs().maxCoeff(),
                     b.template cast<double>().cwiseAbs().maxCoeff());
    if (scale == 0.0) scale = 1.0;
  }
  Eigen::Index i = 0, j = 0;
  const double worst = diff.cwiseAbs().maxCoeff(&i, &j);
  if (!(worst <= tol * scale)) {  // also catches NaN
    std::ostringstream os;
    os.precision(17);
    os << "matrices differ: worst |a-b| = " << worst << " at (" << i << "," << j << "), allowed "
       << tol * scale << (kind == Tolerance::kRelative ? " (relative)" : "") << "\na =\n"
       << a << "\nb =\n"
       << b << "\na - b =\n"
       << diff;
    return ::testing::AssertionFailure() << os.str();
  }
  return ::testing::AssertionSuccess();
}

/// Central-difference Jacobian of f: R^n -> R^m at x with per-component steps h.
/// Truncation error is O(h^2 f''') and round-off O(eps |f| / h).
template <typename F, typename VecX>
Eigen::MatrixXd CentralDifferenceJacobian(F&& f, const VecX& x, const Eigen::VectorXd& h) {
  const Eigen::VectorXd x0 = x;
  const Eigen::VectorXd f0 = f(x0);
  Eigen::MatrixXd jac(f0.size(), x0.size());
  for (Eigen::Index k = 0; k < x0.size(); ++k) {
    Eigen::VectorXd xp = x0, xm = x0;
    xp(k) += h(k);
    xm(k) -= h(k);
    jac.col(k) = (f(xp) - f(xm)) / (2.0 * h(k));
  }
  return jac;
}

}  // namespace lincov::testing
