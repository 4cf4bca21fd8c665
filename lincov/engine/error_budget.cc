#include "lincov/engine/error_budget.h"

#include <functional>

namespace lincov {
namespace {

using Matrix12d = Eigen::Matrix<double, 12, 12>;

Matrix12d BlockDiag(const Matrix6d& phi) {
  Matrix12d f = Matrix12d::Zero();
  f.topLeftCorner<6, 6>() = phi;
  f.bottomRightCorner<6, 6>() = phi;
  return f;
}

// Which noise a source switches on.
struct SourceMask {
  bool injection{false};
  bool observations{false};
  int mechanization{0};  ///< correction number whose eta is on (0: none; -1: all)
  bool measurement{false};
  bool Mechanization(int n) const { return mechanization == -1 || mechanization == n; }
};

BudgetSource Run(const EngineSetup& setup, const EngineResult& run, const SourceMask& mask,
                 std::string name, Matrix6d* cross_end) {
  const transition::StmTable& table = *setup.table;
  BudgetSource out;
  out.name = std::move(name);
  Matrix12d sigma = Matrix12d::Zero();
  if (mask.injection) {
    // x0 ~ W0; x_hat0 has covariance W0 - P0 and is uncorrelated with e0, so E[x e^T] = P0.
    sigma.topLeftCorner<6, 6>() = setup.W0;
    sigma.topRightCorner<6, 6>() = setup.P0;
    sigma.bottomLeftCorner<6, 6>() = setup.P0;
    sigma.bottomRightCorner<6, 6>() = setup.P0;
  }
  double t = setup.t_start;
  std::size_t corr = 0;
  for (const Event& e : setup.events) {
    const Matrix12d f = BlockDiag(table.Phi(e.t, t));
    sigma = f * sigma * f.transpose();
    t = e.t;
    if (e.kind == EventKind::kObservation) {
      const models::AngleMeasurement& m = setup.measurements.at(e.number - 1);
      const Matrix63d& k = run.kalman_gains.at(e.number - 1);
      Matrix12d a = Matrix12d::Identity();
      a.bottomRightCorner<6, 6>() -= k * m.H;
      sigma = a * sigma * a.transpose();
      if (mask.observations) sigma.bottomRightCorner<6, 6>() += k * m.Q * k.transpose();
      continue;
    }
    const CorrectionRecord& rec = run.corrections.at(corr++);
    // dv = G (x - e) + eta.
    Eigen::Matrix<double, 3, 12> d;
    d.leftCols<6>() = rec.G;
    d.rightCols<6>() = -rec.G;
    Matrix3d share = d * sigma * d.transpose();
    if (mask.Mechanization(rec.number)) share += rec.S;
    out.C.push_back(0.5 * (share + share.transpose()));
    Matrix12d a = Matrix12d::Identity();
    a.block<3, 12>(3, 0) += d;
    sigma = a * sigma * a.transpose();
    if (mask.Mechanization(rec.number)) sigma.block<3, 3>(3, 3) += rec.S;
    if (mask.measurement) sigma.block<3, 3>(9, 9) += setup.S_M;
  }
  const Matrix12d f = BlockDiag(table.Phi(setup.t_end, t));
  sigma = f * sigma * f.transpose();
  out.W_end = {setup.t_end, setup.frame, sigma.topLeftCorner<6, 6>()};
  out.P_end = {setup.t_end, setup.frame, sigma.bottomRightCorner<6, 6>()};
  *cross_end += sigma.topRightCorner<6, 6>();
  return out;
}

}  // namespace

ErrorBudget ComputeErrorBudget(const EngineSetup& setup, const EngineResult& run) {
  ErrorBudget b;
  SourceMask m;
  m.injection = true;
  b.sources.push_back(Run(setup, run, m, "injection", &b.cross_end));
  m = {};
  m.observations = true;
  b.sources.push_back(Run(setup, run, m, "observations", &b.cross_end));
  if (setup.mechanization_errors) {
    for (const CorrectionRecord& rec : run.corrections) {
      m = {};
      m.mechanization = rec.number;
      b.sources.push_back(Run(setup, run, m, "S_" + std::to_string(rec.number), &b.cross_end));
    }
  }
  m = {};
  m.measurement = true;
  b.sources.push_back(Run(setup, run, m, "S_M", &b.cross_end));
  Matrix6d unused = Matrix6d::Zero();
  b.total =
      Run(setup, run, {true, true, setup.mechanization_errors ? -1 : 0, true}, "total", &unused);
  return b;
}

}  // namespace lincov
