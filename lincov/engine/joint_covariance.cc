#include "lincov/engine/joint_covariance.h"

namespace lincov {
namespace {

/// [I -I] (6x12): x_hat = x - e.
Eigen::Matrix<double, 6, 12> EstimateMap() {
  Eigen::Matrix<double, 6, 12> d;
  d << Matrix6d::Identity(), -Matrix6d::Identity();
  return d;
}

}  // namespace

void PropagateJoint(const Matrix6d& phi, Matrix12d* sigma) {
  Matrix12d f = Matrix12d::Zero();
  f.topLeftCorner<6, 6>() = phi;
  f.bottomRightCorner<6, 6>() = phi;
  *sigma = f * *sigma * f.transpose();
}

template <int M>
void ObserveJoint(const Eigen::Matrix<double, 6, M>& K, const Eigen::Matrix<double, M, 6>& H,
                  const Eigen::Matrix<double, M, M>& R, Matrix12d* sigma) {
  Matrix12d t = Matrix12d::Identity();
  t.bottomRightCorner<6, 6>() -= K * H;
  *sigma = t * *sigma * t.transpose();
  sigma->bottomRightCorner<6, 6>() += K * R * K.transpose();
}

template void ObserveJoint<1>(const Eigen::Matrix<double, 6, 1>&,
                              const Eigen::Matrix<double, 1, 6>&,
                              const Eigen::Matrix<double, 1, 1>&, Matrix12d*);
template void ObserveJoint<3>(const Eigen::Matrix<double, 6, 3>&,
                              const Eigen::Matrix<double, 3, 6>&,
                              const Eigen::Matrix<double, 3, 3>&, Matrix12d*);

Matrix3d CommandedCovariance(const Matrix36d& G, const Matrix12d& sigma) {
  const Eigen::Matrix<double, 3, 12> d = G * EstimateMap();
  return d * sigma * d.transpose();
}

Matrix6d EstimateCovariance(const Matrix12d& sigma) {
  const Eigen::Matrix<double, 6, 12> d = EstimateMap();
  return d * sigma * d.transpose();
}

void CorrectJoint(const Matrix36d& G, const Matrix3d& S, const Matrix3d& S_M, Matrix12d* sigma) {
  Matrix12d a = Matrix12d::Identity();
  a.block<3, 12>(3, 0) += G * EstimateMap();
  *sigma = a * *sigma * a.transpose();
  sigma->block<3, 3>(3, 3) += S;
  sigma->block<3, 3>(9, 9) += S_M;
}

}  // namespace lincov
