#pragma once
// Central-difference Jacobian of a function of a state vector, one step per component:
//   J(:, j) = (f(x + h_j e_j) - f(x - h_j e_j)) / (2 h_j)
// (truncation O(h^2 f'''), rounding O(eps |f| / h)). The callers choose and justify h: the
// guidance matrix G and the circumlunar terminal map (lincov/circumlunar_analysis.h), the entry
// Jacobian (lincov/entry_phase.h). f may throw; the exception propagates.
#include <Eigen/Core>

namespace lincov {

/// f: Eigen::Matrix<double, N, 1> -> Eigen::Matrix<double, M, 1>; x, h: N x 1. Returns M x N.
template <int M, int N, typename F>
Eigen::Matrix<double, M, N> CentralDifference(F&& f, const Eigen::Matrix<double, N, 1>& x,
                                              const Eigen::Matrix<double, N, 1>& h) {
  Eigen::Matrix<double, M, N> J;
  for (int j = 0; j < N; ++j) {
    Eigen::Matrix<double, N, 1> xp = x, xm = x;
    xp(j) += h(j);
    xm(j) -= h(j);
    J.col(j) = (f(xp) - f(xm)) / (2.0 * h(j));
  }
  return J;
}

/// Steps for N / 6 stacked [r; v] vectors: h_r on the position, h_v on the velocity components.
template <int N>
Eigen::Matrix<double, N, 1> StateSteps(double h_r, double h_v) {
  Eigen::Matrix<double, N, 1> h;
  for (int j = 0; j < N; ++j) h(j) = (j % 6) < 3 ? h_r : h_v;
  return h;
}

}  // namespace lincov
