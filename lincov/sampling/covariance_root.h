#pragma once
// The one square root of a covariance used to draw Gaussian samples (issue 13 item 3): every
// Monte Carlo draws dx = F z, z ~ N(0, I_N), with F from CovarianceFactor, so that
// Cov(dx) = F F^T = W.
//
// Method: W is scaled to unit diagonal, U = D^-1 W D^-1 with D = diag(sqrt(W_ii)) (D_ii = 1
// where W_ii <= 0), so that blocks of different units (km and km/s) are commensurate; U's
// symmetric part is eigen-decomposed, U = V L V^T; eigenvalues below zero (rounding, within
// RequirePsd's tolerance) are clamped to 0; F = D V sqrt(L). A singular W (rank < N) is sampled
// correctly (its null directions get no spread), which a Cholesky factor would refuse.
//
// Example:
//   const Matrix6d F = CovarianceFactor<6>(W, "W for the entry-phase Monte Carlo");
//   const Vector6d dx = F * z;  // z: six standard normal deviates
#include <Eigen/Core>
#include <Eigen/Eigenvalues>
#include <cmath>
#include <string>
#include <string_view>

#include "lincov/sampling/psd_check.h"

namespace lincov {

/// F (N x N, units of sqrt(W) per row) with F F^T = W for a symmetric PSD covariance W (N x N,
/// any units; W_ij in units_i x units_j). See the file comment for the method.
/// @throws NumericalError naming `what` (RequirePsd's message: "NaN in <what>", or "<what>: not
///   positive semi-definite: smallest eigenvalue ...") if W is not finite or not PSD within
///   kPsdRelativeTolerance.
template <int N>
Eigen::Matrix<double, N, N> CovarianceFactor(const Eigen::Matrix<double, N, N>& W,
                                             std::string_view what) {
  using Mat = Eigen::Matrix<double, N, N>;
  using Vec = Eigen::Matrix<double, N, 1>;
  RequirePsd(W, std::string(what));
  Vec scale;
  for (int i = 0; i < N; ++i) scale(i) = W(i, i) > 0.0 ? std::sqrt(W(i, i)) : 1.0;
  const Mat unit = scale.cwiseInverse().asDiagonal() * W * scale.cwiseInverse().asDiagonal();
  const Eigen::SelfAdjointEigenSolver<Mat> eig(Mat(0.5 * (unit + unit.transpose())));
  const Vec root = eig.eigenvalues().cwiseMax(0.0).cwiseSqrt();
  return scale.asDiagonal() * eig.eigenvectors() * root.asDiagonal();
}

// The sizes lincov uses are compiled once, in covariance_root.cc.
extern template Eigen::Matrix<double, 3, 3> CovarianceFactor<3>(const Eigen::Matrix<double, 3, 3>&,
                                                                std::string_view);
extern template Eigen::Matrix<double, 6, 6> CovarianceFactor<6>(const Eigen::Matrix<double, 6, 6>&,
                                                                std::string_view);

}  // namespace lincov
