#include "models/guidance.h"

#include <Eigen/LU>
#include <string>

namespace lincov::models {
namespace {
// Below this reciprocal condition number (estimated by Eigen's LU) a 3x3 block is treated as
// singular: its inverse would amplify rounding (1e-16) beyond 1e-4 relative.
constexpr double kMinReciprocalCondition = 1e-12;

Matrix3d InverseOrThrow(const Matrix3d& m, const char* what) {
  const Eigen::PartialPivLU<Matrix3d> lu(m);
  const double rcond = lu.rcond();
  if (!(rcond > kMinReciprocalCondition)) {
    throw GuidanceSingularity(std::string(what) + " is singular (reciprocal condition " +
                              std::to_string(rcond) + ")");
  }
  return lu.inverse();
}
}  // namespace

Matrix36d FtaGain(const Matrix6d& phi_tp_t) {
  const Matrix3d phi1 = phi_tp_t.topLeftCorner<3, 3>();
  const Matrix3d phi2 = phi_tp_t.topRightCorner<3, 3>();
  Matrix36d g;
  g.leftCols<3>() = -InverseOrThrow(phi2, "Phi2 of Phi(t_p, t) (FTA guidance)") * phi1;
  g.rightCols<3>() = -Matrix3d::Identity();
  return g;
}

FlsGuidance ComputeFlsGuidance(const Matrix6d& phi_t_tp, const Matrix64d& psi_p) {
  FlsGuidance out;
  out.psi = phi_t_tp * psi_p;
  const Matrix3d psi1 = out.psi.topLeftCorner<3, 3>();
  const Matrix3d psi2 = out.psi.bottomLeftCorner<3, 3>();
  const Vector3d rho1 = out.psi.topRightCorner<3, 1>();
  const Vector3d rho2 = out.psi.bottomRightCorner<3, 1>();
  const Matrix3d psi1_inv = InverseOrThrow(psi1, "psi1 (FLS guidance)");
  out.M = psi2 * psi1_inv;
  const Vector3d w = out.M * rho1 - rho2;
  out.k = w.norm();
  if (!(out.k > 0.0)) throw GuidanceSingularity("FLS guidance: k = |M rho1 - rho2| is zero");
  out.u = -w / out.k;
  const Matrix3d proj = Matrix3d::Identity() - out.u * out.u.transpose();
  out.G.leftCols<3>() = proj * out.M;
  out.G.rightCols<3>() = -proj;
  // App. E, (E5) and (E7).
  const Eigen::RowVector3d ut = out.u.transpose();
  out.psi_star.topLeftCorner<3, 3>() =
      psi1_inv * (Matrix3d::Identity() + rho1 * (ut * out.M) / out.k);
  out.psi_star.topRightCorner<3, 3>() = -psi1_inv * rho1 * ut / out.k;
  out.psi_star.bottomLeftCorner<1, 3>() = -(ut * out.M) / out.k;
  out.psi_star.bottomRightCorner<1, 3>() = ut / out.k;
  return out;
}

}  // namespace lincov::models
