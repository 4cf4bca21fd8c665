#include "lincov/sampling/psd_check.h"

#include <fmt/core.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>

namespace lincov {
namespace {

void RequireSquare(const Eigen::Ref<const Eigen::MatrixXd>& m, const char* where) {
  if (m.rows() != m.cols()) {
    throw std::invalid_argument(
        fmt::format("{}: matrix is {}x{}, not square", where, m.rows(), m.cols()));
  }
}

}  // namespace

PsdReport CheckCovariance(const Eigen::Ref<const Eigen::MatrixXd>& m) {
  RequireSquare(m, "CheckCovariance");
  constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  PsdReport report{kNaN, kNaN, kNaN, m.allFinite()};
  if (!report.finite) return report;
  if (m.size() == 0) {
    report.min_eigenvalue = report.max_eigenvalue = report.asymmetry = 0.0;
    return report;
  }
  report.asymmetry = (m - m.transpose()).cwiseAbs().maxCoeff();
  const Eigen::MatrixXd sym = 0.5 * (m + m.transpose());
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(sym, Eigen::EigenvaluesOnly);
  // Eigen returns eigenvalues in increasing order.
  report.min_eigenvalue = eig.eigenvalues()(0);
  report.max_eigenvalue = eig.eigenvalues()(eig.eigenvalues().size() - 1);
  return report;
}

void RequirePsd(const Eigen::Ref<const Eigen::MatrixXd>& m, const std::string& what) {
  RequireSquare(m, what.c_str());
  for (Eigen::Index j = 0; j < m.cols(); ++j) {
    for (Eigen::Index i = 0; i < m.rows(); ++i) {
      if (!std::isfinite(m(i, j))) {
        throw NumericalError(fmt::format("{} in {} (entry ({}, {}))",
                                         std::isnan(m(i, j)) ? "NaN" : "Inf", what, i, j));
      }
    }
  }
  const PsdReport report = CheckCovariance(m);
  const double threshold = -kPsdRelativeTolerance * std::max(report.max_eigenvalue, 0.0);
  if (report.min_eigenvalue < threshold) {
    throw NumericalError(fmt::format(
        "{}: not positive semi-definite: smallest eigenvalue {:.6g}, largest {:.6g} (allowed "
        "smallest >= -{:g} x largest)",
        what, report.min_eigenvalue, report.max_eigenvalue, kPsdRelativeTolerance));
  }
}

Matrix6d Symmetrize(const Matrix6d& m) { return 0.5 * (m + m.transpose()); }

}  // namespace lincov
