#include "lincov/engine/covariance_events.h"

#include <fmt/core.h>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "lincov/sampling/psd_check.h"

namespace lincov {
namespace {

template <typename T>
void RequireNotNull(const T* p, const char* what) {
  if (p == nullptr) throw std::invalid_argument(fmt::format("{} must not be null", what));
}

/// A square-root factor L with L L^T = m for a symmetric PSD m (N x N), from the
/// eigen-decomposition m = V diag(lambda) V^T: L = V diag(sqrt(max(lambda, 0))). Eigenvalues
/// below zero by at most kPsdRelativeTolerance x the largest are rounding and are set to zero;
/// a more negative one means m is not a covariance.
/// @throws NumericalError naming `what` if m is not finite or not PSD within that tolerance.
template <int N>
Eigen::Matrix<double, N, N> SquareRootFactor(const Eigen::Matrix<double, N, N>& m,
                                             const char* what) {
  if (!m.allFinite()) throw NumericalError(fmt::format("NaN or Inf in {}", what));
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, N, N>> eig(0.5 * (m + m.transpose()));
  const auto& lambda = eig.eigenvalues();  // increasing
  const double largest = std::max(lambda(N - 1), 0.0);
  if (lambda(0) < -kPsdRelativeTolerance * largest) {
    throw NumericalError(
        fmt::format("{}: not positive semi-definite: smallest eigenvalue {:.6g}, largest {:.6g}",
                    what, lambda(0), lambda(N - 1)));
  }
  return eig.eigenvectors() * lambda.cwiseMax(0.0).cwiseSqrt().asDiagonal();
}

/// Cholesky factor of the innovation covariance H P H^T + Q (MxM).
template <int M>
Eigen::LLT<Eigen::Matrix<double, M, M>> InnovationFactor(const Eigen::Matrix<double, M, 6>& H,
                                                         const Eigen::Matrix<double, M, M>& Q,
                                                         const Matrix6d& P) {
  using MatM = Eigen::Matrix<double, M, M>;
  const MatM innovation = H * P * H.transpose() + Q;
  Eigen::LLT<MatM> llt(MatM(0.5 * (innovation + innovation.transpose())));
  if (llt.info() != Eigen::Success || !innovation.allFinite()) {
    throw NumericalError(
        "observation update: innovation covariance H P H^T + Q is not positive definite");
  }
  return llt;
}

}  // namespace

void PropagateCovariance(const Matrix6d& phi, Matrix6d* m) {
  RequireNotNull(m, "PropagateCovariance: m");
  *m = Symmetrize(phi * (*m) * phi.transpose());
}

template <int M>
Eigen::Matrix<double, 6, M> ObserveJoseph(const Eigen::Matrix<double, M, 6>& H,
                                          const Eigen::Matrix<double, M, M>& Q, Matrix6d* P,
                                          Matrix6d* gain) {
  RequireNotNull(P, "ObserveJoseph: P");
  const auto llt = InnovationFactor<M>(H, Q, *P);
  const Eigen::Matrix<double, M, 6> HP = H * (*P);
  // K^T = (H P H^T + Q)^-1 H P (P symmetric), by two triangular solves.
  const Eigen::Matrix<double, 6, M> K = llt.solve(HP).transpose();
  if (gain != nullptr) {
    // P H^T (L L^T)^-1 H P = F^T F, F = L^-1 H P (M x 6): what P loses, E gains.
    const Eigen::Matrix<double, M, 6> F = llt.matrixL().solve(HP);
    *gain = Symmetrize(F.transpose() * F);
  }
  const Matrix6d L_P = SquareRootFactor<6>(*P, "P before the observation update");
  const Eigen::Matrix<double, M, M> L_Q = SquareRootFactor<M>(Q, "observation error covariance Q");
  // (I - K H) P (I - K H)^T + K Q K^T = F F^T with F = [(I - K H) L_P, K L_Q] (6x(6+M)).
  Eigen::Matrix<double, 6, 6 + M> F;
  F.template leftCols<6>() = (Matrix6d::Identity() - K * H) * L_P;
  F.template rightCols<M>() = K * L_Q;
  *P = Symmetrize(F * F.transpose());
  return K;
}

template Eigen::Matrix<double, 6, 1> ObserveJoseph<1>(const Eigen::Matrix<double, 1, 6>&,
                                                      const Eigen::Matrix<double, 1, 1>&, Matrix6d*,
                                                      Matrix6d*);
template Matrix63d ObserveJoseph<3>(const Matrix36d&, const Matrix3d&, Matrix6d*, Matrix6d*);
template Matrix6d ObserveJoseph<6>(const Matrix6d&, const Matrix6d&, Matrix6d*, Matrix6d*);

Vector6d ObserveJosephScalar(const RowVector6d& H, double variance, Matrix6d* P, Matrix6d* gain) {
  return ObserveJoseph<1>(H, Eigen::Matrix<double, 1, 1>::Constant(variance), P, gain);
}

ScalarObservationMoments ObserveScalarAlong(const Vector6d& a, double q, const Vector6d& g,
                                            const Matrix6d& P) {
  const Vector6d pa = P * a;
  const double innovation = a.dot(pa) + q, cross = g.dot(pa);
  ScalarObservationMoments m;
  m.variance_before = g.dot(P * g);
  if (!(innovation > 0.0)) {  // nothing to condition on (header)
    m.slope = std::numeric_limits<double>::quiet_NaN();
    m.variance_after = m.variance_before;
    return m;
  }
  m.slope = cross / innovation;
  m.variance_after = std::max(0.0, m.variance_before - cross * cross / innovation);
  return m;
}

namespace {

/// H P H^T + variance for a scalar measurement, as the direct form divides by it (unchecked:
/// see the header).
double ScalarInnovation(const RowVector6d& H, double variance, const Matrix6d& P) {
  return H.dot(P * H.transpose()) + variance;
}

}  // namespace

Vector6d ObserveJosephDirect(const RowVector6d& H, double variance, Matrix6d* P) {
  RequireNotNull(P, "ObserveJosephDirect: P");
  const Vector6d K = (*P) * H.transpose() / ScalarInnovation(H, variance, *P);
  const Matrix6d I_KH = Matrix6d::Identity() - K * H;
  *P = Symmetrize(I_KH * (*P) * I_KH.transpose() + variance * K * K.transpose());
  return K;
}

Vector6d ScalarObservationReduction(const RowVector6d& H, double variance, const Matrix6d& P) {
  const Vector6d ph = P * H.transpose();
  return ph.cwiseAbs2() / ScalarInnovation(H, variance, P);
}

void ObserveStandard(const Matrix36d& H, const Matrix3d& Q, Matrix6d* P) {
  RequireNotNull(P, "ObserveStandard: P");
  const Eigen::LLT<Matrix3d> llt = InnovationFactor<3>(H, Q, *P);
  const Matrix63d PHt = (*P) * H.transpose();
  *P = *P - PHt * llt.solve(H * (*P));
}

Matrix6d EmbedVelocityCovariance(const Matrix3d& s) {
  Matrix6d m = Matrix6d::Zero();
  m.bottomRightCorner<3, 3>() = s;
  return m;
}

void AddVelocityCovariance(const Matrix3d& s, Matrix6d* m) {
  RequireNotNull(m, "AddVelocityCovariance: m");
  m->bottomRightCorner<3, 3>() += s;
}

Matrix6d PostCorrectionMap(const Matrix36d& G) {
  Matrix6d a = Matrix6d::Identity();
  a.bottomRows<3>() += G;  // [I 0; G1 (G2 + I)]
  return a;
}

Matrix3d CorrectionCovariance(const Matrix6d& E, const Matrix36d& G, const Matrix3d& S) {
  const Matrix3d c = G * E * G.transpose() + S;  // (C14), E = W - P
  return 0.5 * (c + c.transpose());
}

void ApplyCorrection(const CorrectionInputs& in, WUpdate w_update, Matrix6d* W, Matrix6d* P,
                     Matrix6d* E) {
  RequireNotNull(W, "ApplyCorrection: W");
  RequireNotNull(P, "ApplyCorrection: P");
  RequireNotNull(E, "ApplyCorrection: E");
  const Matrix6d P_o = *P;
  // The estimate's new part: executed correction less its measurement error (header).
  const Matrix6d s_minus_sm = EmbedVelocityCovariance(in.S - in.S_M);
  switch (w_update) {
    case WUpdate::kC4: {
      const Matrix6d A = PostCorrectionMap(in.G);
      const Matrix6d corrected = Symmetrize(A * (*E) * A.transpose());  // A E_o A^T
      *W = Symmetrize(corrected + P_o + EmbedVelocityCovariance(in.S));
      *E = Symmetrize(corrected + s_minus_sm);
      break;
    }
    case WUpdate::kC5:
      *W = Symmetrize(P_o + EmbedVelocityCovariance(in.S));
      *E = Symmetrize(s_minus_sm);
      break;
  }
  *P = Symmetrize(P_o + EmbedVelocityCovariance(in.S_M));  // (C3)
}

Matrix3d PreviousCorrectionTerm(const Matrix36d& G_n, const Matrix6d& phi_n_nm1,
                                const Matrix3d& S_nm1) {
  // G_n Phi B = G_n [Phi2; Phi4]: the response of correction n to a velocity error at n-1.
  const Matrix3d response = G_n * phi_n_nm1.rightCols<3>();
  const Matrix3d c = response * S_nm1 * response.transpose();
  return 0.5 * (c + c.transpose());
}

}  // namespace lincov
