#include "transition/shooting.h"

#include <gtest/gtest.h>

#include <ceres/types.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace lincov::transition {
namespace {

// Steps of 1e-6 on O(1) unknowns: the central-difference truncation error of the Jacobian is
// ~1e-12 relative, so it changes the path of the iteration, not the point it converges to.
constexpr ShootingVector kSteps = {1e-6, 1e-6, 1e-6, 1e-6};

// Two residuals over u1, u2 with u0 = a held (a coefficient) and u3 held (unused):
//   r0 = u1^2 + a u2 - 6,  r1 = u1 - u2^3 - 1,
// with the root (u1, u2) = (2, 1) for a = 2 (for a = 0 it is u1 = sqrt(6) instead, so the held
// value must reach the residuals). Jacobian at the root [[4, 2], [1, -3]],
// determinant -14: well conditioned, so residuals near 1e-12 put u within ~1e-12 of the root.
void HeldCoefficientSystem(const ShootingVector& u, double* r) {
  r[0] = u[1] * u[1] + u[0] * u[2] - 6.0;
  r[1] = u[1] - u[2] * u[2] * u[2] - 1.0;
}

TEST(SolveShootingTest, SolvesTheFreeUnknownsAndLeavesTheHeldOnesAlone) {
  ShootingVector u = {2.0, 2.3, 0.8, 7.5};
  ShootingOptions opt;
  opt.jacobian_steps = kSteps;
  const ceres::Solver::Summary s =
      SolveShooting(HeldCoefficientSystem, 2, {false, true, true, false}, opt, &u);
  EXPECT_TRUE(s.IsSolutionUsable()) << s.BriefReport();
  // 1e-10: a margin of 100 over the ~1e-12 the conditioning above allows.
  EXPECT_NEAR(u[1], 2.0, 1e-10);
  EXPECT_NEAR(u[2], 1.0, 1e-10);
  EXPECT_EQ(u[0], 2.0);  // held: bit for bit
  EXPECT_EQ(u[3], 7.5);
  EXPECT_LT(s.final_cost, 1e-20);
}

TEST(SolveShootingTest, SquareLinearSystemWithAllUnknownsFree) {
  // r = A u - b with b = A u*: central differences are exact for a linear map (up to rounding),
  // so Gauss-Newton lands on u* to rounding (1e-12 relative on O(1) entries).
  const double A[4][4] = {{4, 1, 0, 0}, {1, 3, 1, 0}, {0, 1, 5, 2}, {1, 0, 2, 6}};
  const ShootingVector u_star = {1.0, -2.0, 3.0, 0.5};
  double b[4];
  for (int i = 0; i < 4; ++i) {
    b[i] = 0.0;
    for (int k = 0; k < 4; ++k) b[i] += A[i][k] * u_star[k];
  }
  ShootingVector u = {0.0, 0.0, 0.0, 0.0};
  ShootingOptions opt;
  opt.jacobian_steps = kSteps;
  const ceres::Solver::Summary s = SolveShooting(
      [&](const ShootingVector& x, double* r) {
        for (int i = 0; i < 4; ++i) {
          r[i] = -b[i];
          for (int k = 0; k < 4; ++k) r[i] += A[i][k] * x[k];
        }
      },
      4, {true, true, true, true}, opt, &u);
  EXPECT_TRUE(s.IsSolutionUsable()) << s.BriefReport();
  for (int k = 0; k < 4; ++k) EXPECT_NEAR(u[k], u_star[k], 1e-12) << "unknown " << k;
}

TEST(SolveShootingTest, StartThatCannotBeEvaluatedFailsWithoutCallingCeres) {
  int calls = 0;
  ShootingVector u = {2.0, -1.0, 0.8, 7.5};
  const ShootingVector start = u;
  ShootingOptions opt;
  opt.jacobian_steps = kSteps;
  const ceres::Solver::Summary s = SolveShooting(
      [&](const ShootingVector& x, double* r) {
        ++calls;
        if (x[1] < 0.0) throw std::runtime_error("undefined for u1 < 0");
        HeldCoefficientSystem(x, r);
      },
      2, {false, true, true, false}, opt, &u);
  EXPECT_EQ(s.termination_type, ceres::FAILURE);
  EXPECT_EQ(s.final_cost, std::numeric_limits<double>::infinity());
  EXPECT_FALSE(s.IsSolutionUsable());
  EXPECT_EQ(s.message, "the starting point does not evaluate");
  // Ceres fills in the problem's sizes (default -1) as soon as it is called: it was not.
  EXPECT_EQ(s.num_parameters, -1);
  EXPECT_EQ(s.num_residuals, -1);
  EXPECT_TRUE(s.iterations.empty());
  EXPECT_EQ(calls, 1);  // only the check of the start
  EXPECT_EQ(u, start);
}

TEST(SolveShootingTest, UndefinedTrialPointsShrinkTheStep) {
  // r0 = u1^2 - 9, undefined (throws) above u1 = 5. From u1 = 0.1 the Gauss-Newton step
  // (-r0 / 2 u1 = 44.95) lands at u1 ~ 45, where the residual is undefined: Ceres must reject
  // that trial and shrink its trust region, and still reach the root u1 = 3.
  int undefined = 0;
  ShootingVector u = {0.0, 0.1, 0.0, 0.0};
  ShootingOptions opt;
  opt.jacobian_steps = kSteps;
  const ceres::Solver::Summary s = SolveShooting(
      [&](const ShootingVector& x, double* r) {
        if (x[1] > 5.0) {
          ++undefined;
          throw std::runtime_error("undefined above 5");
        }
        r[0] = x[1] * x[1] - 9.0;
      },
      1, {false, true, false, false}, opt, &u);
  EXPECT_TRUE(s.IsSolutionUsable()) << s.BriefReport();
  EXPECT_GT(undefined, 0);
  // d r / d u1 = 6 at the root: a residual of 1e-12 is 2e-13 in u1; 1e-10 leaves a wide margin.
  EXPECT_NEAR(u[1], 3.0, 1e-10);
}

TEST(SolveShootingTest, StopCostEndsTheSolveEarly) {
  ShootingOptions opt;
  opt.jacobian_steps = kSteps;
  ShootingVector full = {2.0, 2.3, 0.8, 7.5};
  const ceres::Solver::Summary s_full =
      SolveShooting(HeldCoefficientSystem, 2, {false, true, true, false}, opt, &full);
  opt.stop_cost = 1e-3;
  ShootingVector early = {2.0, 2.3, 0.8, 7.5};
  const ceres::Solver::Summary s_early =
      SolveShooting(HeldCoefficientSystem, 2, {false, true, true, false}, opt, &early);
  EXPECT_EQ(s_early.termination_type, ceres::USER_SUCCESS) << s_early.FullReport();
  EXPECT_LT(s_early.final_cost, 1e-3);
  EXPECT_GT(s_early.final_cost, s_full.final_cost);
  EXPECT_LT(s_early.iterations.size(), s_full.iterations.size());
}

// The analytic Jacobian of HeldCoefficientSystem over all four unknowns (2 x 4, row-major); the
// held columns (0 and 3) are NaN so that a wrong column mapping poisons the solve.
void HeldCoefficientJacobian(const ShootingVector& u, double* r, double* jacobian) {
  HeldCoefficientSystem(u, r);
  constexpr double kNan = std::numeric_limits<double>::quiet_NaN();
  const double row0[4] = {kNan, 2.0 * u[1], u[0], kNan};
  const double row1[4] = {kNan, 1.0, -3.0 * u[2] * u[2], kNan};
  for (int k = 0; k < 4; ++k) {
    jacobian[k] = row0[k];
    jacobian[4 + k] = row1[k];
  }
}

TEST(SolveShootingTest, CallersJacobianReplacesTheCentralDifferences) {
  // With the caller's Jacobian the residual callback is called only at trial points (Ceres'
  // cost-only evaluations), never at the +-step points central differences need, and the steps
  // are not required (all zero here, refused without a Jacobian: BadInputThrows).
  int residual_calls = 0;
  int jacobian_calls = 0;
  ShootingVector u = {2.0, 2.3, 0.8, 7.5};
  ShootingOptions opt;  // jacobian_steps all zero
  const ceres::Solver::Summary s = SolveShooting(
      [&](const ShootingVector& x, double* r) {
        ++residual_calls;
        HeldCoefficientSystem(x, r);
      },
      [&](const ShootingVector& x, double* r, double* jacobian) {
        ++jacobian_calls;
        HeldCoefficientJacobian(x, r, jacobian);
      },
      2, {false, true, true, false}, opt, &u);
  EXPECT_TRUE(s.IsSolutionUsable()) << s.BriefReport();
  // As SolvesTheFreeUnknownsAndLeavesTheHeldOnesAlone: 1e-10 is 100 times the conditioning's
  // 1e-12.
  EXPECT_NEAR(u[1], 2.0, 1e-10);
  EXPECT_NEAR(u[2], 1.0, 1e-10);
  EXPECT_EQ(u[0], 2.0);
  EXPECT_EQ(u[3], 7.5);
  EXPECT_GT(jacobian_calls, 0);
  // One Jacobian evaluation per successful step; the cost-only calls are the start check plus
  // one per trial point: never more than the iterations + 1 (central differences would add 4
  // residual calls per Jacobian).
  EXPECT_LE(residual_calls, static_cast<int>(s.iterations.size()) + 1);
}

TEST(SolveShootingTest, UndampedStartTakesTheGaussNewtonStep) {
  // r = A u - b, A = [[1, 1], [1, 1 + 1e-3]]: singular values ~2 and ~5e-4. A linear map's
  // Gauss-Newton step lands on the root at once; Levenberg-Marquardt with Ceres' default initial
  // radius 1e4 (damping 1e-4 of diag(J^T J) ~ 2e-4) leaves most of the weak direction (sigma^2
  // ~ 2.5e-7) uncorrected and needs more steps (measured: 2). With radius 1e12 (damping ~2e-12
  // against 2.5e-7: 1e-5 of the weak component left) the first step brings the cost from 4.0
  // below 1e-10 (stop_cost), so the solve ends after one step.
  const auto linear = [](const ShootingVector& x, double* r) {
    r[0] = x[1] + x[2] - 2.0;
    r[1] = x[1] + (1.0 + 1e-3) * x[2] - 2.001;
  };
  const auto jac = [&](const ShootingVector& x, double* r, double* j) {
    linear(x, r);
    const double J[8] = {0, 1, 1, 0, 0, 1, 1.0 + 1e-3, 0};
    std::copy(J, J + 8, j);
  };
  ShootingOptions opt;
  opt.stop_cost = 1e-10;
  ShootingVector damped = {0.0, 0.0, 0.0, 0.0};
  const ceres::Solver::Summary s_damped =
      SolveShooting(linear, jac, 2, {false, true, true, false}, opt, &damped);
  opt.initial_trust_region_radius = 1e12;
  ShootingVector undamped = {0.0, 0.0, 0.0, 0.0};
  const ceres::Solver::Summary s_undamped =
      SolveShooting(linear, jac, 2, {false, true, true, false}, opt, &undamped);
  EXPECT_EQ(s_undamped.termination_type, ceres::USER_SUCCESS) << s_undamped.FullReport();
  EXPECT_EQ(s_undamped.iterations.size(), 2u);  // iteration 0 (the start) and one step
  EXPECT_GT(s_damped.iterations.size(), 2u) << s_damped.FullReport();
  // The root (1, 1): the cost below 1e-10 bounds |A (u - u*)| by 1.4e-5, i.e. |u - u*| <
  // 1.4e-5 / 5e-4 = 0.03 along the weak direction.
  EXPECT_NEAR(undamped[1], 1.0, 0.03);
  EXPECT_NEAR(undamped[2], 1.0, 0.03);
}

TEST(SolveShootingTest, FloorCostEndsTheSolveAtTheFirstFailedStepBelowIt) {
  // r = u1 - 1 + noise(u1), the noise a deterministic +-1e-6 pattern changing with every 1e-9 of
  // u1 (as an adaptive integrator's step sequence changes the residuals): the cost cannot go
  // below ~1e-12, so stop_cost 1e-20 is never met. Once below floor_cost 1e-10 a step fails (the
  // Jacobian ignores the noise) and the solve must end there, successfully, at the last accepted
  // point; without the floor it goes on to max_num_iterations or a tolerance.
  const auto noisy = [](const ShootingVector& x, double* r) {
    const double cell = std::floor(x[1] * 1e9);
    r[0] = x[1] - 1.0 + 1e-6 * std::sin(1e3 * cell);
  };
  const auto jac = [&](const ShootingVector& x, double* r, double* j) {
    noisy(x, r);
    const double J[4] = {0, 1, 0, 0};
    std::copy(J, J + 4, j);
  };
  ShootingOptions opt;
  opt.stop_cost = 1e-20;
  opt.initial_trust_region_radius = 1e12;
  ShootingVector without = {0.0, 0.0, 0.0, 0.0};
  const ceres::Solver::Summary s_without =
      SolveShooting(noisy, jac, 1, {false, true, false, false}, opt, &without);
  opt.floor_cost = 1e-10;
  ShootingVector with = {0.0, 0.0, 0.0, 0.0};
  const ceres::Solver::Summary s_with =
      SolveShooting(noisy, jac, 1, {false, true, false, false}, opt, &with);
  EXPECT_EQ(s_with.termination_type, ceres::USER_SUCCESS) << s_with.FullReport();
  EXPECT_LT(s_with.final_cost, 1e-10);
  EXPECT_FALSE(s_with.iterations.back().step_is_successful);
  EXPECT_LT(s_with.iterations.size(), s_without.iterations.size()) << s_without.FullReport();
  // The point returned is the last accepted one: its cost is the summary's.
  double r = 0.0;
  noisy(with, &r);
  EXPECT_DOUBLE_EQ(0.5 * r * r, s_with.final_cost);
}

TEST(SolveShootingTest, BadInputThrows) {
  ShootingOptions opt;
  opt.jacobian_steps = kSteps;
  ShootingVector u = {2.0, 2.3, 0.8, 7.5};
  EXPECT_THROW(SolveShooting(HeldCoefficientSystem, 0, {false, true, true, false}, opt, &u),
               std::invalid_argument);
  EXPECT_THROW(SolveShooting(HeldCoefficientSystem, 2, {false, false, false, false}, opt, &u),
               std::invalid_argument);
  EXPECT_THROW(SolveShooting(HeldCoefficientSystem, 2, {false, true, true, false}, opt, nullptr),
               std::invalid_argument);
  ShootingOptions zero_step = opt;
  zero_step.jacobian_steps[2] = 0.0;
  EXPECT_THROW(SolveShooting(HeldCoefficientSystem, 2, {false, true, true, false}, zero_step, &u),
               std::invalid_argument);
  // A zero step on a held unknown is fine (it is never perturbed).
  zero_step.jacobian_steps = {0.0, 1e-6, 1e-6, 0.0};
  EXPECT_NO_THROW(
      SolveShooting(HeldCoefficientSystem, 2, {false, true, true, false}, zero_step, &u));
}

}  // namespace
}  // namespace lincov::transition
