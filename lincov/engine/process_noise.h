#pragma once
// Discrete process noise of a constant-coefficient linear segment, by Van Loan's method
// (C. F. Van Loan, "Computing integrals involving the matrix exponential", IEEE Trans. Automatic
// Control 23(3), 1978): for dx/dt = A x + L w, w white with PSD Q_c, over [t, t + dt],
//   Phi = exp(A dt),   Q_d = int_0^dt exp(A s) L Q_c L^T exp(A s)^T ds,
// both read off one exponential of the 2n x 2n block matrix
//   M = [-A, L Q_c L^T; 0, A^T] dt,   exp(M) = [F11, F12; 0, F22]:   Phi = F22^T,  Q_d = Phi F12.
// The engine's transitions use it for segments on which A is constant (first-order Gauss-Markov
// states, white accelerations on a double integrator); an error state's Q_d enters the engine
// through AugmentedTransition::ProcessNoise (augmented_model.h). The exponential is Eigen's
// (unsupported/Eigen/MatrixFunctions: scaling and squaring with a Pade approximant).
//
// Example (a first-order Gauss-Markov state, sigma, tau): A = [-1/tau], L Q_c L^T = [2 sigma^2 /
// tau] gives Phi = exp(-dt/tau) and Q_d = sigma^2 (1 - exp(-2 dt/tau)).
#include <Eigen/Core>

namespace lincov {

/// Phi (n x n, dimensionless or in the units of A's states) and Q_d (n x n, the states' units
/// squared) of one segment.
struct DiscreteProcessNoise {
  Eigen::MatrixXd phi;
  Eigen::MatrixXd q;
};

/// Van Loan's Phi and Q_d (file comment) of dx/dt = A x + L w over dt seconds.
/// A: n x n (1/s); lqlt: L Q_c L^T, n x n, symmetric PSD (state unit^2 / s); dt >= 0 (s).
/// Q_d is symmetrised.
/// @throws std::invalid_argument if the sizes do not match, dt is negative or not finite, or an
/// entry of A or lqlt is not finite.
DiscreteProcessNoise VanLoanProcessNoise(const Eigen::MatrixXd& A, const Eigen::MatrixXd& lqlt,
                                         double dt);

}  // namespace lincov
