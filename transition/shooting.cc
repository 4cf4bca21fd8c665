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

// Ends the solve successfully once the cost is below stop_cost, or once a step fails after the
// cost got below floor_cost (the residuals' noise floor: further steps chase noise). A failed
// step leaves the iterate at the last accepted point, which is the one returned.
class StopBelowCost : public ceres::IterationCallback {
 public:
  StopBelowCost(double stop_cost, double floor_cost)
      : stop_cost_(stop_cost), floor_cost_(floor_cost) {}
  ceres::CallbackReturnType operator()(const ceres::IterationSummary& summary) override {
    if (summary.step_is_successful) {
      below_floor_ = summary.cost < floor_cost_;
      return summary.cost < stop_cost_ ? ceres::SOLVER_TERMINATE_SUCCESSFULLY
                                       : ceres::SOLVER_CONTINUE;
    }
    return below_floor_ ? ceres::SOLVER_TERMINATE_SUCCESSFULLY : ceres::SOLVER_CONTINUE;
  }

 private:
  double stop_cost_;
  double floor_cost_;
  bool below_floor_{false};
};

// The first num_residuals residuals over the free unknowns (one parameter block of their
// count); Jacobian from the caller's callback if given (jacobian non-null), else by central
// differences with the steps of the options.
class ShootingCost : public ceres::CostFunction {
 public:
  ShootingCost(const ShootingResiduals& residuals, const ShootingJacobian* jacobian,
               const ShootingVector& fixed, const ShootingMask& free, int num_residuals,
               const ShootingVector& steps)
      : residuals_(residuals), jacobian_(jacobian), fixed_(fixed), free_(free), steps_(steps) {
    int n = 0;
    for (bool f : free_) n += f ? 1 : 0;
    mutable_parameter_block_sizes()->push_back(n);
    set_num_residuals(num_residuals);
  }

  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override {
    const ShootingVector u = Expand(parameters[0]);
    try {
      if (jacobians != nullptr && jacobians[0] != nullptr && jacobian_ != nullptr) {
        const int n = parameter_block_sizes()[0];
        std::vector<double> full(static_cast<size_t>(num_residuals()) * kShootingUnknowns);
        (*jacobian_)(u, residuals, full.data());
        for (int i = 0; i < num_residuals(); ++i) {
          int col = 0;
          for (int k = 0; k < kShootingUnknowns; ++k) {
            if (free_[k]) jacobians[0][i * n + col++] = full[i * kShootingUnknowns + k];
          }
        }
        return true;
      }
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
  const ShootingJacobian* jacobian_;  ///< null: central differences
  ShootingVector fixed_;
  ShootingMask free_;
  ShootingVector steps_;
};

ceres::Solver::Summary Solve(const ShootingResiduals& residuals, const ShootingJacobian* jacobian,
                             int num_residuals, const ShootingMask& free,
                             const ShootingOptions& options, ShootingVector* u) {
  if (u == nullptr) throw std::invalid_argument("SolveShooting: u is null");
  if (num_residuals < 1) {
    throw std::invalid_argument("SolveShooting: num_residuals = " + std::to_string(num_residuals) +
                                ", expected >= 1");
  }
  std::vector<double> p;
  for (int k = 0; k < kShootingUnknowns; ++k) {
    if (!free[k]) continue;
    if (jacobian == nullptr && !(options.jacobian_steps[k] > 0.0)) {
      throw std::invalid_argument("SolveShooting: Jacobian step of free unknown " +
                                  std::to_string(k) + " is " +
                                  std::to_string(options.jacobian_steps[k]) + ", expected > 0");
    }
    p.push_back((*u)[k]);
  }
  if (p.empty()) throw std::invalid_argument("SolveShooting: no unknown is free");

  auto cost = std::make_unique<ShootingCost>(residuals, jacobian, *u, free, num_residuals,
                                             options.jacobian_steps);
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
  ceres_options.initial_trust_region_radius = options.initial_trust_region_radius;
  ceres_options.logging_type = ceres::SILENT;
  StopBelowCost stop(options.stop_cost, options.floor_cost);
  ceres_options.callbacks.push_back(&stop);
  ceres::Solver::Summary summary;
  ceres::Solve(ceres_options, &problem, &summary);
  *u = expand.Expand(p.data());
  return summary;
}

}  // namespace

ceres::Solver::Summary SolveShooting(const ShootingResiduals& residuals, int num_residuals,
                                     const ShootingMask& free, const ShootingOptions& options,
                                     ShootingVector* u) {
  return Solve(residuals, nullptr, num_residuals, free, options, u);
}

ceres::Solver::Summary SolveShooting(const ShootingResiduals& residuals,
                                     const ShootingJacobian& jacobian, int num_residuals,
                                     const ShootingMask& free, const ShootingOptions& options,
                                     ShootingVector* u) {
  return Solve(residuals, &jacobian, num_residuals, free, options, u);
}

}  // namespace lincov::transition
