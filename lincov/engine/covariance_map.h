#pragma once
// A covariance carried through a linear map that is not an event of the flight: onto the
// quantities a report shows (terminal conditions, a correction's components), or into another
// frame. The one place outside the events (covariance_events.h, joint_covariance.h) where lincov
// forms a congruence J S J^T, so that a scenario or a report never writes its own.
//
// For z ~ (0, S) and y = J z (J the Jacobian dy/dz of the quantities at the expansion point),
//   cov(y) = J S J^T                                              (first-order, as App. C of 001)
// whatever S is (W, P, E or a joint Sigma). Units: those of y squared. J S J^T is returned as
// evaluated, not symmetrised (symmetric to rounding): for a figure to print or a variance to
// take; where the result is carried on as a covariance, Symmetrize it (psd_check.h).
#include <Eigen/Core>

#include "lincov/sampling/psd_check.h"
#include "models/types.h"

namespace lincov {

/// cov(y) = J S J^T for y = J z, z ~ (0, S). J: R x N (units of y per unit of z); S: N x N
/// covariance of z. Returns R x R in the units of y squared.
template <int R, int N>
Eigen::Matrix<double, R, R> MapCovariance(const Eigen::Matrix<double, R, N>& J,
                                          const Eigen::Matrix<double, N, N>& S) {
  return J * S * J.transpose();
}

/// acc <- acc + J S J^T (R x R): the covariance of y = J z added to a sum of independent
/// contributions (e.g. the commanded adjustments psi* E psi*^T of every correction), formed as
/// one add-assignment of the product. acc must not be null.
template <int R, int N>
void AddMappedCovariance(const Eigen::Matrix<double, R, N>& J, const Eigen::Matrix<double, N, N>& S,
                         Eigen::Matrix<double, R, R>* acc) {
  *acc += J * S * J.transpose();
}

/// The variances of y = J z alone: diag(J S J^T) (R x 1, units of y squared), evaluated as the
/// diagonal of the product expression (Eigen forms only the R diagonal entries).
template <int R, int N>
Eigen::Matrix<double, R, 1> MappedVariances(const Eigen::Matrix<double, R, N>& J,
                                            const Eigen::Matrix<double, N, N>& S) {
  return (J * S * J.transpose()).diagonal();
}

/// A covariance C (N x N) of a vector given in frame A expressed in frame B: R C R^T with
/// R = R_BA (N x N, orthogonal: B components from A components, e.g. a local (altitude, range,
/// track) frame to GCRS, or blockdiag(R, R) for a position-velocity state). Units unchanged.
template <int N>
Eigen::Matrix<double, N, N> RotateCovariance(const Eigen::Matrix<double, N, N>& R,
                                             const Eigen::Matrix<double, N, N>& C) {
  Eigen::Matrix<double, N, N> out;
  out = R * C * R.transpose();  // assigned (through a temporary), as a frame change is written
  return out;
}

/// A state covariance (6x6, km^2 .. km^2/s^2) with independent errors along the axes of a local
/// frame, expressed in the frame of R: blockdiag(R diag(sigma_r^2) R^T, R diag(sigma_v^2) R^T),
/// symmetrised. R (3x3, orthogonal): columns the local axes' unit vectors in the target frame
/// (e.g. altitude, range and track of a state, in GCRS); sigma_r (km), sigma_v (km/s): standard
/// deviations along them. Each block is evaluated with the diagonal as a diagonal.
inline Matrix6d LocalDiagonalStateCovariance(const Matrix3d& R, const Vector3d& sigma_r,
                                             const Vector3d& sigma_v) {
  Matrix6d m = Matrix6d::Zero();
  m.topLeftCorner<3, 3>() = R * sigma_r.cwiseAbs2().asDiagonal() * R.transpose();
  m.bottomRightCorner<3, 3>() = R * sigma_v.cwiseAbs2().asDiagonal() * R.transpose();
  return Symmetrize(m);
}

}  // namespace lincov
