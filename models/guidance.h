#pragma once
// Linear midcourse guidance laws of seed 001: each gives the 3x6 gain G of v_d = G x
// (x = [r; v] deviation from the reference at the correction time, km and km/s, GCRS;
// v_d in km/s).
//  - Fixed time of arrival (FTA), (4) and (C6): G = [-Phi2^-1 Phi1, -I], Phi = Phi(t_p, t), so the
//    predicted position deviation at reference perigee time is zero (DESIGN.md: eq. (4) as printed
//    has the wrong sign).
//  - Fixed landing site (FLS), (3) and App. A: psi = Phi(t, t_p) psi_p (A20), partitioned as (A21)
//    psi = [psi1 rho1; psi2 rho2]; M = psi2 psi1^-1, k = |M rho1 - rho2|,
//    u = -(M rho1 - rho2)/k (A25); G = (I - u u^T)[M  -I] (3).
//    The generalized inverse psi* (App. E) maps a deviation to the arrival-parameter change
//    zeta = psi* x the law accepts; psi* psi = I4 and psi psi* psi = psi (psi psi* is a rank-4
//    projection, not I6 as the seed says: DESIGN.md).
#include <stdexcept>

#include "models/types.h"

namespace lincov::models {

/// Phi(t_p, t) has a singular Phi2 (e.g. a correction right at perigee): the law is undefined.
class GuidanceSingularity : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// FTA gain (C6) from Phi(t_p, t). Throws GuidanceSingularity if Phi2 is numerically singular
/// (reciprocal condition number below 1e-12).
Matrix36d FtaGain(const Matrix6d& phi_tp_t);

/// Everything the FLS law derives from psi at one correction time.
struct FlsGuidance {
  Matrix36d G;         ///< (3): (I - u u^T)[M -I]
  Matrix3d M;          ///< psi2 psi1^-1, 1/s
  Vector3d u;          ///< unit vector (A25), the direction the law never corrects along
  double k{0.0};       ///< |M rho1 - rho2|, km/s per km/s of V_p
  Matrix64d psi;       ///< Phi(t, t_p) psi_p, (A20)
  Matrix46d psi_star;  ///< generalized inverse (App. E)
};

/// FLS law from Phi(t, t_p) and psi_p (6x4, (A9)). Throws GuidanceSingularity if psi1 is
/// singular or k = 0.
FlsGuidance ComputeFlsGuidance(const Matrix6d& phi_t_tp, const Matrix64d& psi_p);

}  // namespace lincov::models
