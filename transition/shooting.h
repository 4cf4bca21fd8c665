#pragma once
// Forward shooting: a Ceres least-squares solve over a chosen subset of a fixed-size unknown
// vector u (kShootingUnknowns entries, e.g. the reference targets' [epoch offset (h), position
// angle (rad), speed (km/s), entry range angle (rad)]), with the residuals from a callback.
//
// The unknowns not marked free stay at their value in *u. The Jacobian is by central differences
// with a step per unknown (each residual evaluation is typically a full trajectory propagation,
// so steps are chosen by the caller against its integration noise). A trial point the callback
// cannot evaluate (it throws) is an undefined point to Ceres, which shrinks its step; a starting
// point that cannot be evaluated is an expected outcome, returned as a failed summary without
// calling Ceres (so Ceres logs nothing for it).
//
// Example (2 residuals over unknowns 1 and 2; unknowns 0 and 3 held):
//   ShootingVector u = {0.0, theta_guess, speed_guess, phi_guess};
//   ShootingOptions opt;
//   opt.jacobian_steps = {1e-6, 1e-8, 1e-8, 1e-8};
//   opt.stop_cost = 1e-9;
//   const ceres::Solver::Summary s = SolveShooting(
//       [&](const ShootingVector& x, double* r) { Fill(x, r); },  // throws if undefined
//       2, {false, true, true, false}, opt, &u);
//   // u now holds the solution (or the last iterate); s.final_cost is 0.5 sum r^2
#include <ceres/solver.h>

#include <array>
#include <functional>

namespace lincov::transition {

/// Size of the unknown vector of every shooting problem.
inline constexpr int kShootingUnknowns = 4;
/// The full unknown vector; units are the caller's (one per entry).
using ShootingVector = std::array<double, kShootingUnknowns>;
/// free[k]: whether unknown k is solved for (true) or held at its starting value (false).
using ShootingMask = std::array<bool, kShootingUnknowns>;

/// Writes the first num_residuals residuals at the full unknown vector u to r.
/// @throws std::exception if u cannot be evaluated (e.g. a trial trajectory without a perilune).
using ShootingResiduals = std::function<void(const ShootingVector& u, double* r)>;

/// Solver settings (Ceres trust region, DENSE_QR, function and gradient tolerances 1e-16 fixed).
struct ShootingOptions {
  /// Central-difference step of each unknown, in that unknown's units; > 0 for the free ones.
  ShootingVector jacobian_steps{};
  /// The solve stops successfully as soon as the cost 0.5 sum r^2 falls below this (units of r
  /// squared); 0 disables the early stop.
  double stop_cost{0.0};
  /// Ceres Solver::Options::max_num_iterations.
  int max_num_iterations{50};
  /// Ceres Solver::Options::parameter_tolerance (relative step size).
  double parameter_tolerance{1e-14};
};

/// Minimises 0.5 sum_{i < num_residuals} r_i(u)^2 over the unknowns u[k] with free[k], starting
/// from *u; on return *u holds the final iterate (held unknowns unchanged). If the callback throws
/// at the starting point, returns a summary with termination_type FAILURE and infinite
/// final_cost, *u unchanged, without calling Ceres.
/// @throws std::invalid_argument if num_residuals < 1, no unknown is free, a free unknown's
/// Jacobian step is not > 0, or u is null.
ceres::Solver::Summary SolveShooting(const ShootingResiduals& residuals, int num_residuals,
                                     const ShootingMask& free, const ShootingOptions& options,
                                     ShootingVector* u);

}  // namespace lincov::transition
