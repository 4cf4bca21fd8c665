#include "transition/shooting.h"

#include <ceres/ceres.h>

#include <exception>
#include <limits>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

namespace lincov::transition {
namespace {

class StopBelowCost : public ceres::IterationCallback {
 public:
  explicit StopBelowCost(double stop_cost) : stop_cost_(stop_cost) {}
  ceres::CallbackReturnType operator()(const ceres::IterationSummary& summary) override {
    return summary.cost < stop_cost_ ? ceres::SOLVER_TERMINATE_SUCCESSFULLY
                                     : ceres::SOLVER_CONTINUE;
  }

 private:
  double stop_cost_;
};

// The first num_residuals residuals over the free unknowns (one parameter block of their
// count); Jacobian by central differences with the steps of the options.
class ShootingCost : public ceres::CostFunction {
 public:
  ShootingCost(const ShootingResiduals& residuals, const ShootingVector& fixed,
               const ShootingMask& free, int num_residuals, const ShootingVector& steps)
      : residuals_(residuals), fixed_(fixed), free_(free), steps_(steps) {
    int n = 0;
    for (bool f : free_) n += f ? 1 : 0;
    mutable_parameter_block_sizes()->push_back(n);
    set_num_residuals(num_residuals);
  }

  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override {
    const ShootingVector u = Expand(parameters[0]);
    try {
      residuals_(u, residuals);
      if (jacobians != nullptr && jacobians[0] != nullptr) {
        const int n = parameter_block_sizes()[0];
        std::vector<double> rp(num_residuals()), rm(num_residuals());
        int col = 0;
        for (int k = 0; k < kShootingUnknowns; ++k) {
          if (!free_[k]) continue;
          ShootingVector up = u, um = u;
          up[k] += steps_[k];
          um[k] -= steps_[k];
          residuals_(up, rp.data());
          residuals_(um, rm.data());
          for (int i = 0; i < num_residuals(); ++i) {
            jacobians[0][i * n + col] = (rp[i] - rm[i]) / (2.0 * steps_[k]);
          }
          ++col;
        }
      }
    } catch (const std::exception&) {
      return false;  // an undefined trial point: Ceres shrinks the step
    }
    return true;
  }

  ShootingVector Expand(const double* p) const {
    ShootingVector u = fixed_;
    int col = 0;
    for (int k = 0; k < kShootingUnknowns; ++k) {
      if (free_[k]) u[k] = p[col++];
    }
    return u;
  }

 private:
  const ShootingResiduals& residuals_;
  ShootingVector fixed_;
  ShootingMask free_;
  ShootingVector steps_;
};

}  // namespace

ceres::Solver::Summary SolveShooting(const ShootingResiduals& residuals, int num_residuals,
                                     const ShootingMask& free, const ShootingOptions& options,
                                     ShootingVector* u) {
  if (u == nullptr) throw std::invalid_argument("SolveShooting: u is null");
  if (num_residuals < 1) {
    throw std::invalid_argument("SolveShooting: num_residuals = " + std::to_string(num_residuals) +
                                ", expected >= 1");
  }
  std::vector<double> p;
  for (int k = 0; k < kShootingUnknowns; ++k) {
    if (!free[k]) continue;
    if (!(options.jacobian_steps[k] > 0.0)) {
      throw std::invalid_argument("SolveShooting: Jacobian step of free unknown " +
                                  std::to_string(k) + " is " +
                                  std::to_string(options.jacobian_steps[k]) + ", expected > 0");
    }
    p.push_back((*u)[k]);
  }
  if (p.empty()) throw std::invalid_argument("SolveShooting: no unknown is free");

  auto cost =
      std::make_unique<ShootingCost>(residuals, *u, free, num_residuals, options.jacobian_steps);
  // A start where the residuals are undefined (e.g. no perilune) is an expected outcome, reported
  // as a failed solve, without Ceres logging an error for it.
  {
    std::vector<double> r(num_residuals);
    const double* params[] = {p.data()};
    if (!cost->Evaluate(params, r.data(), nullptr)) {
      ceres::Solver::Summary failed;
      failed.termination_type = ceres::FAILURE;
      failed.final_cost = std::numeric_limits<double>::infinity();
      failed.message = "the starting point does not evaluate";
      return failed;
    }
  }
  const ShootingCost& expand = *cost;
  ceres::Problem problem;
  problem.AddResidualBlock(cost.release(), nullptr, p.data());
  ceres::Solver::Options ceres_options;
  ceres_options.linear_solver_type = ceres::DENSE_QR;
  ceres_options.max_num_iterations = options.max_num_iterations;
  ceres_options.function_tolerance = 1e-16;
  ceres_options.gradient_tolerance = 1e-16;
  ceres_options.parameter_tolerance = options.parameter_tolerance;
  ceres_options.logging_type = ceres::SILENT;
  StopBelowCost stop(options.stop_cost);
  ceres_options.callbacks.push_back(&stop);
  ceres::Solver::Summary summary;
  ceres::Solve(ceres_options, &problem, &summary);
  *u = expand.Expand(p.data());
  return summary;
}

}  // namespace lincov::transition
