#include "models/arrival_map.h"

namespace lincov::models {

Matrix64d ArrivalJacobian(const Vector4d& zeta, const ArrivalGeometry& g) {
  using Jet = ceres::Jet<double, 4>;
  Eigen::Matrix<Jet, 4, 1> z;
  for (int i = 0; i < 4; ++i) z(i) = Jet(zeta(i), i);
  const Eigen::Matrix<Jet, 6, 1> x = ArrivalMap(z, g);
  Matrix64d jac;
  for (int i = 0; i < 6; ++i) jac.row(i) = x(i).v.transpose();
  return jac;
}

}  // namespace lincov::models
