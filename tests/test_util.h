#pragma once
// Shared test helpers: one matrix comparison that explains failures (after Drake's
// CompareMatrices), and a central-difference Jacobian (one template taking a lambda).
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <sstream>
#include <string>
#include <vector>

namespace lincov::testing {

/// kAbsolute: |a-b| <= tol. kRelative: |a-b| <= tol * max(|a|_max, |b|_max) over the whole matrix.
/// kRelativePerBlock: the same, but each 3x3 block (position, cross and velocity blocks of a 6x6
/// covariance or STM, or the columns-in-units blocks of a 3x6 gain) with its own scale, so a
/// matrix of mixed units (km^2 beside km^2/s^2: ~1e6 apart) has every block checked to tol rather
/// than only its largest one.
enum class Tolerance { kAbsolute, kRelative, kRelativePerBlock };

/// Side of the blocks of Tolerance::kRelativePerBlock (position / velocity triples).
inline constexpr Eigen::Index kUnitBlock = 3;

/// Compares a and b element-wise (see Tolerance; relative to the largest entry, so tiny entries
/// of a large matrix do not dominate). On failure prints both matrices, the difference and the
/// worst entry (and, per block, which block failed).
template <typename DA, typename DB>
::testing::AssertionResult CompareMatrices(const Eigen::MatrixBase<DA>& a,
                                           const Eigen::MatrixBase<DB>& b, double tol,
                                           Tolerance kind = Tolerance::kAbsolute) {
  if (a.rows() != b.rows() || a.cols() != b.cols()) {
    return ::testing::AssertionFailure() << "size mismatch: " << a.rows() << "x" << a.cols()
                                         << " vs " << b.rows() << "x" << b.cols();
  }
  if (kind == Tolerance::kRelativePerBlock) {
    if (a.rows() % kUnitBlock != 0 || a.cols() % kUnitBlock != 0) {
      return ::testing::AssertionFailure() << "kRelativePerBlock needs sizes in multiples of 3";
    }
    for (Eigen::Index bi = 0; bi < a.rows(); bi += kUnitBlock) {
      for (Eigen::Index bj = 0; bj < a.cols(); bj += kUnitBlock) {
        const Eigen::MatrixXd ab = a.template cast<double>().block(bi, bj, kUnitBlock, kUnitBlock);
        const Eigen::MatrixXd bb = b.template cast<double>().block(bi, bj, kUnitBlock, kUnitBlock);
        ::testing::AssertionResult r = CompareMatrices(ab, bb, tol, Tolerance::kRelative);
        if (!r) {
          return ::testing::AssertionFailure()
                 << "block (" << bi / kUnitBlock << "," << bj / kUnitBlock << "): " << r.message();
        }
      }
    }
    return ::testing::AssertionSuccess();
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

/// Taylor test of a Jacobian J (m x n) of f: R^n -> R^m at x along the direction dx (n):
/// r(eps) = |w .* (f(x + eps dx) - f(x) - eps J dx)| for each eps, w (m) weighting the outputs into
/// one unit. f is evaluated directly (not through J's differences along the axes), so a wrong
/// column, step or unit in J shows: with J right, r(eps) = O(eps^2) (the curvature term), with J
/// wrong by E, r(eps) ~ eps |E dx| (first order). See ExpectSecondOrder.
template <typename F>
std::vector<double> TaylorRemainders(F&& f, const Eigen::VectorXd& x, const Eigen::MatrixXd& jac,
                                     const Eigen::VectorXd& dx, const Eigen::VectorXd& w,
                                     const std::vector<double>& eps) {
  const Eigen::VectorXd f0 = f(x);
  std::vector<double> out;
  for (double e : eps) {
    const Eigen::VectorXd fe = f(Eigen::VectorXd(x + e * dx));
    out.push_back(w.cwiseProduct(fe - f0 - e * jac * dx).norm());
  }
  return out;
}

/// Asserts that remainders r_k at steps eps_k (decreasing) fall as eps^2: the observed order
/// log(r_k / r_{k+1}) / log(eps_k / eps_{k+1}) of every successive pair within [lo, hi]. A first-
/// order remainder (a wrong Jacobian) gives 1; noise-dominated remainders give ~0 or erratic
/// orders, so the steps must stay where the curvature term dominates (the caller says why).
inline ::testing::AssertionResult ExpectSecondOrder(const std::vector<double>& r,
                                                    const std::vector<double>& eps, double lo,
                                                    double hi) {
  std::ostringstream os;
  bool ok = r.size() == eps.size() && r.size() >= 2;
  for (std::size_t k = 0; k + 1 < r.size(); ++k) {
    const double order = std::log(r[k] / r[k + 1]) / std::log(eps[k] / eps[k + 1]);
    os << "eps " << eps[k] << " -> " << eps[k + 1] << ": r " << r[k] << " -> " << r[k + 1]
       << ", order " << order << "\n";
    if (!(order >= lo && order <= hi)) ok = false;
  }
  if (ok) return ::testing::AssertionSuccess() << os.str();
  return ::testing::AssertionFailure()
         << "remainder not second order in [" << lo << ", " << hi << "]:\n"
         << os.str();
}

}  // namespace lincov::testing
