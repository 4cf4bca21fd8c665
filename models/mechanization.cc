#include "models/mechanization.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <boost/math/quadrature/tanh_sinh.hpp>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <vector>

namespace lincov::models {
namespace {

/// Eigenvalues in [-kNegativeEigenvalueTolerance * max|lambda|, 0) are taken as round-off.
constexpr double kNegativeEigenvalueTolerance = 1e-12;
/// Largest asymmetry accepted, relative to the largest entry (callers symmetrise covariances
/// after each event, DESIGN.md "Covariances", so any larger asymmetry is a bug upstream).
constexpr double kSymmetryTolerance = 1e-10;
/// Termination tolerance of the tanh-sinh quadrature (relative change between refinement levels).
/// Tanh-sinh converges doubly exponentially, so the error at termination is far below this
/// (about its square for smooth integrands); the tests check tr E[u u^T] = 1 to 1e-12.
constexpr double kQuadratureTolerance = 1e-10;
/// Eigenvalues at or below this fraction of max|lambda| are indistinguishable from round-off.
constexpr double kUnresolvedEigenvalue = 16.0 * std::numeric_limits<double>::epsilon();
/// Break points sqrt(mu_k) above this are not needed (the feature is broad) and are skipped.
constexpr double kBreakPointMax = 0.1;

std::string Format(const Matrix3d& m) {
  std::ostringstream os;
  os.precision(17);
  os << "[" << m.row(0) << "; " << m.row(1) << "; " << m.row(2) << "]";
  return os.str();
}

}  // namespace

Matrix3d ExpectedDirectionOuterProduct(const Matrix3d& C) {
  if (!C.allFinite()) {
    throw std::invalid_argument("ExpectedDirectionOuterProduct: covariance not finite: " +
                                Format(C));
  }
  const double scale = C.cwiseAbs().maxCoeff();
  if ((C - C.transpose()).cwiseAbs().maxCoeff() > kSymmetryTolerance * scale) {
    throw std::invalid_argument("ExpectedDirectionOuterProduct: covariance not symmetric: " +
                                Format(C));
  }
  if (scale == 0.0) return Matrix3d::Identity() / 3.0;  // C = 0: direction isotropic

  const Eigen::SelfAdjointEigenSolver<Matrix3d> eig(0.5 * (C + C.transpose()));
  Vector3d lambda = eig.eigenvalues();  // ascending
  const double lambda_abs_max = lambda.cwiseAbs().maxCoeff();
  if (lambda(0) < -kNegativeEigenvalueTolerance * lambda_abs_max) {
    std::ostringstream os;
    os.precision(17);
    os << "ExpectedDirectionOuterProduct: covariance is not positive semi-definite (eigenvalues "
       << lambda.transpose() << "): " << Format(C);
    throw std::invalid_argument(os.str());
  }
  // Eigenvalues below the solver's resolution (its absolute error is O(eps max|lambda|)) carry no
  // information: set them to zero, which makes a rank-deficient C exact. Their true contribution
  // E[u_k^2] ~ sqrt(lambda_k / tr) is below sqrt(kUnresolvedEigenvalue) = 6e-8.
  for (int k = 0; k < 3; ++k) {
    if (lambda(k) <= kUnresolvedEigenvalue * lambda_abs_max) lambda(k) = 0.0;
  }
  // Isotropic to round-off: E = I/3 exactly, whatever eigenbasis the solver chose.
  if (lambda(2) - lambda(0) <= 4.0 * std::numeric_limits<double>::epsilon() * lambda(2)) {
    return Matrix3d::Identity() / 3.0;
  }

  // Scale t by 1/tr(C): mu_k = lambda_k / tr, sum mu_k = 1. With 1 + 2 t tr = 1/x^2 and
  // a_k(x) = mu_k + x^2 (1 - mu_k) (so that 1 + 2 mu_k t tr = a_k / x^2):
  //   E[u_i^2] = int_0^1 mu_i x^2 / (a_i prod_k sqrt(a_k)) dx.
  // A zero mu_k has sqrt(a_k) = x; that factor is cancelled against x^2 analytically so the
  // integrand stays bounded at x = 0 (at most two eigenvalues are zero here).
  const Vector3d mu = lambda / lambda.sum();
  int zero_count = 0;
  for (int k = 0; k < 3; ++k) zero_count += (mu(k) == 0.0) ? 1 : 0;
  // Boost 1.74's tanh_sinh::integrate is not const (it may grow its abscissa tables), so each
  // thread keeps its own integrator.
  thread_local boost::math::quadrature::tanh_sinh<double> integrator;
  // A small mu_k makes a_k turn from mu_k to x^2 around x = sqrt(mu_k): a sharp feature when mu_k
  // is tiny (round-off eigenvalues of a rank-deficient C are ~1e-17). Splitting [0, 1] there
  // puts each feature at an end point, where tanh-sinh samples densely.
  std::vector<double> breaks = {0.0, 1.0};
  for (int k = 0; k < 3; ++k) {
    const double x_k = std::sqrt(mu(k));
    if (x_k > 0.0 && x_k < kBreakPointMax) breaks.push_back(x_k);
  }
  std::sort(breaks.begin(), breaks.end());
  breaks.erase(std::unique(breaks.begin(), breaks.end()), breaks.end());
  Vector3d expected_u2 = Vector3d::Zero();
  for (int i = 0; i < 3; ++i) {
    if (mu(i) == 0.0) continue;  // E[u_i^2] = 0 exactly for a zero eigenvalue
    const auto integrand = [&mu, i, zero_count](double x) {
      const double x2 = x * x;
      double denominator = mu(i) + x2 * (1.0 - mu(i));
      for (int k = 0; k < 3; ++k) {
        if (mu(k) > 0.0) denominator *= std::sqrt(mu(k) + x2 * (1.0 - mu(k)));
      }
      const double numerator = zero_count == 0 ? x2 : (zero_count == 1 ? x : 1.0);
      return mu(i) * numerator / denominator;
    };
    double sum = 0.0;
    for (std::size_t b = 0; b + 1 < breaks.size(); ++b) {
      sum += integrator.integrate(integrand, breaks[b], breaks[b + 1], kQuadratureTolerance);
    }
    expected_u2(i) = sum;
  }
  const Matrix3d& V = eig.eigenvectors();
  const Matrix3d E = V * expected_u2.asDiagonal() * V.transpose();
  return 0.5 * (E + E.transpose());
}

Matrix3d MechanizationCovariance(const Matrix3d& C_d, const MechanizationErrors& errors) {
  if (!(errors.cutoff_sigma_kms >= 0.0) || !(errors.proportional_sigma >= 0.0) ||
      !(errors.pointing_sigma_rad >= 0.0)) {
    std::ostringstream os;
    os << "MechanizationCovariance: error sigmas must be >= 0, got cutoff "
       << errors.cutoff_sigma_kms << " km/s, proportional " << errors.proportional_sigma
       << ", pointing " << errors.pointing_sigma_rad << " rad";
    throw std::invalid_argument(os.str());
  }
  const Matrix3d C = 0.5 * (C_d + C_d.transpose());
  const Matrix3d E = ExpectedDirectionOuterProduct(C_d);  // validates C_d
  const double sc2 = errors.cutoff_sigma_kms * errors.cutoff_sigma_kms;
  const double sp2 = errors.proportional_sigma * errors.proportional_sigma;
  const double se2 = errors.pointing_sigma_rad * errors.pointing_sigma_rad;
  const Matrix3d S = sc2 * E + sp2 * C + 0.5 * se2 * (C.trace() * Matrix3d::Identity() - C);
  return 0.5 * (S + S.transpose());
}

}  // namespace lincov::models
