#pragma once
// The joint covariance of z = [x; e] (12x1) through the events of a midcourse flight, one
// convention for every user (the error budget of the lunar return, the circumlunar analysis):
//   x: deviation of the actual trajectory from the reference (6x1, [r; v], GCRS, km, km/s);
//   e = x - x_hat: the onboard estimate's error (6x1, same units), so P = cov(e) as DESIGN.md
//   defines it, and the estimate's deviation is x_hat = x - e.
// Sigma = cov(z), 12x12, blocks [W, E[x e^T]; E[e x^T], P] (km^2, km^2/s, km^2/s^2).
// The events, each a linear map of z plus independent noise (seed 001 App. C):
//   propagation (C1)    z <- diag(Phi, Phi) z
//   observation (C2)    e <- (I - K H) e - K nu,            nu ~ (0, R), R m x m
//   correction (C3)     x <- x + B (G (x - e) + eta),  e <- e - B mu,   eta ~ (0, S), mu ~ (0, S_M)
// with B = [0; I] (6x3) and G = d(dv)/d(x_hat) (3x6): the correction commanded from the estimate
// is dv = G x_hat = G (x - e); the filter is told of the measured correction, so eta moves x and
// x_hat alike and only the measurement error mu enters e.
#include <Eigen/Core>

#include "models/types.h"

namespace lincov {

using Matrix12d = Eigen::Matrix<double, 12, 12>;

/// Sigma <- diag(Phi, Phi) Sigma diag(Phi, Phi)^T. phi: 6x6 STM Phi(t, t_o) of the reference.
void PropagateJoint(const Matrix6d& phi, Matrix12d* sigma);

/// An observation with gain K (6 x M) and measurement matrix H (M x 6), measurement noise
/// covariance R (M x M, the measurement's units squared; zero to leave its share out, as an
/// error budget does for sources other than the observations):
///   Sigma <- T Sigma T^T + [0; K] R [0; K]^T,   T = diag(I, I - K H).
template <int M>
void ObserveJoint(const Eigen::Matrix<double, 6, M>& K, const Eigen::Matrix<double, M, 6>& H,
                  const Eigen::Matrix<double, M, M>& R, Matrix12d* sigma);

/// The covariance of the commanded correction dv = G (x - e): G [I -I] Sigma [I -I]^T G^T
/// (3x3, km^2/s^2; the C_d of (C14) when Sigma is the joint covariance just before).
Matrix3d CommandedCovariance(const Matrix36d& G, const Matrix12d& sigma);

/// The covariance of the estimate's deviation x_hat = x - e (6x6): [I -I] Sigma [I -I]^T.
Matrix6d EstimateCovariance(const Matrix12d& sigma);

/// A velocity correction: x <- x + B (G (x - e) + eta), e <- e - B mu, with eta ~ (0, S) the
/// execution (mechanization) error and mu ~ (0, S_M) the error in measuring the correction made,
/// both 3x3 km^2/s^2 (zero to leave a source out).
void CorrectJoint(const Matrix36d& G, const Matrix3d& S, const Matrix3d& S_M, Matrix12d* sigma);

}  // namespace lincov
