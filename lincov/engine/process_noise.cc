#include "lincov/engine/process_noise.h"

#include <fmt/format.h>

#include <cmath>
#include <stdexcept>
#include <unsupported/Eigen/MatrixFunctions>

namespace lincov {

DiscreteProcessNoise VanLoanProcessNoise(const Eigen::MatrixXd& A, const Eigen::MatrixXd& lqlt,
                                         double dt) {
  const Eigen::Index n = A.rows();
  if (A.cols() != n || lqlt.rows() != n || lqlt.cols() != n) {
    throw std::invalid_argument(
        fmt::format("VanLoanProcessNoise: A is {}x{} and L Q_c L^T {}x{}; both must be n x n",
                    A.rows(), A.cols(), lqlt.rows(), lqlt.cols()));
  }
  if (!std::isfinite(dt) || dt < 0.0) {
    throw std::invalid_argument(fmt::format("VanLoanProcessNoise: dt = {} s, expected >= 0", dt));
  }
  if (!A.allFinite() || !lqlt.allFinite()) {
    throw std::invalid_argument("VanLoanProcessNoise: NaN or Inf in A or L Q_c L^T");
  }
  Eigen::MatrixXd m = Eigen::MatrixXd::Zero(2 * n, 2 * n);
  m.topLeftCorner(n, n) = -A * dt;
  m.topRightCorner(n, n) = lqlt * dt;
  m.bottomRightCorner(n, n) = A.transpose() * dt;
  const Eigen::MatrixXd f = m.exp();
  DiscreteProcessNoise out;
  out.phi = f.bottomRightCorner(n, n).transpose();
  const Eigen::MatrixXd q = out.phi * f.topRightCorner(n, n);
  out.q = 0.5 * (q + q.transpose());
  return out;
}

}  // namespace lincov
