#pragma once
// The covariance events of seed 001 App. C as free functions: propagation (C1), observation
// (C2, in Joseph form), velocity correction (C3 with C4 or C5) and the statistics of a
// correction (C14, the (C16) term of Table III).
//
// Conventions for every function here:
//  - W: 6x6 covariance of the dispersions x of the actual trajectory from the reference;
//    P: 6x6 covariance of the estimation error x - x_hat. State [r; v] in GCRS, so entries are
//    km^2 (position block), km^2/s (cross blocks), km^2/s^2 (velocity block).
//  - A velocity correction changes only the velocity: x+ = x + B dv with B = [0; I] (6x3).
//    S (mechanization errors) and S_M (errors in measuring the correction made) are 3x3,
//    km^2/s^2, GCRS, and act on the velocity block through B S B^T.
//  - G = d(dv)/d(x_hat) is the 3x6 guidance matrix (km/s per km, km/s per km/s), G = [G1 G2].
//  - Results are symmetrised ((M + M^T)/2); checking them for PSD is the caller's job
//    (RequirePsd in psd_check.h names the event in its message).
//
// Example (one correction of the fixed-landing-site law with (C5)):
//   PropagateCovariance(phi, &W);  PropagateCovariance(phi, &P);          // (C1)
//   ObserveJoseph(H, Q, &P);                                             // (C2)
//   const Matrix3d C = CorrectionCovariance(W, P, G, S);                 // (C14)
//   ApplyCorrection({G, S, S_M}, WUpdate::kC5, &W, &P);                  // (C3), (C5)
#include <Eigen/Core>

#include "models/types.h"

namespace lincov {

/// Which W update the FLS law uses after a correction (seed 001 (C4) or (C5)).
enum class WUpdate { kC4, kC5 };

/// (C1) of 001: M <- Phi M Phi^T, symmetrised. Used for both W and P between events.
/// phi: 6x6 state transition matrix Phi(t, t_o) of the reference (blocks as (C7)).
/// m: 6x6 covariance at t_o on input, at t on output (units above). Must not be null.
void PropagateCovariance(const Matrix6d& phi, Matrix6d* m);

/// (C2) of 001, in Joseph form: the Kalman update of P by one observation of M quantities
/// (M = 3 angles in the lunar return, M = 1 star-horizon angle in the circumlunar flight),
///   K = P H^T (H P H^T + Q)^-1,   P <- (I - K H) P (I - K H)^T + K Q K^T,
/// which equals (C2)'s P - P H^T (H P H^T + Q)^-1 H P in exact arithmetic and, unlike it, is a
/// sum of PSD terms. It is evaluated as a Gram matrix of square-root factors
/// ([(I-KH)L_P, K L_Q][...]^T with P = L_P L_P^T, Q = L_Q L_Q^T), so that rounding cannot make
/// the result indefinite by more than a few eps x its own largest eigenvalue, however
/// ill-conditioned P is. The MxM innovation covariance is factored (LLT), never inverted.
/// W is unchanged by an observation (text after (C2)). The one Joseph update of lincov.
/// H: Mx6 partials of the observed quantities w.r.t. [r; v] (e.g. rad/km, rad/(km/s)).
/// Q: MxM covariance of the measurement errors (e.g. rad^2), symmetric positive definite.
/// P: 6x6 estimation error covariance before (in) and after (out) the observation.
/// Returns K, the 6xM Kalman gain (e.g. km/rad, km/s/rad).
/// @throws NumericalError if H P H^T + Q is not positive definite (e.g. Q singular).
template <int M>
Eigen::Matrix<double, 6, M> ObserveJoseph(const Eigen::Matrix<double, M, 6>& H,
                                          const Eigen::Matrix<double, M, M>& Q, Matrix6d* P);

// The sizes lincov uses (1: a scalar sighting, 3: three angles, 6: a full-state fix) are
// compiled once, in covariance_events.cc.
extern template Eigen::Matrix<double, 6, 1> ObserveJoseph<1>(const Eigen::Matrix<double, 1, 6>&,
                                                             const Eigen::Matrix<double, 1, 1>&,
                                                             Matrix6d*);
extern template Matrix63d ObserveJoseph<3>(const Matrix36d&, const Matrix3d&, Matrix6d*);
extern template Matrix6d ObserveJoseph<6>(const Matrix6d&, const Matrix6d&, Matrix6d*);

/// The three-angle form of seed 001 (M = 3): ObserveJoseph<3>, also for Q given as an Eigen
/// expression (e.g. sigma^2 * Matrix3d::Identity()).
inline Matrix63d ObserveJoseph(const Matrix36d& H, const Matrix3d& Q, Matrix6d* P) {
  return ObserveJoseph<3>(H, Q, P);
}

/// The scalar form (M = 1) for a measurement of variance `variance` (units^2):
/// ObserveJoseph<1>(H, [variance], P). Returns K (6x1).
Vector6d ObserveJosephScalar(const RowVector6d& H, double variance, Matrix6d* P);

/// (C2) of 001 exactly as printed: P <- P - P H^T (H P H^T + Q)^-1 H P, NOT symmetrised.
/// Kept as a test oracle for ObserveJoseph and to show why the engine does not use it (on an
/// ill-conditioned P it loses definiteness). Arguments and throws as ObserveJoseph.
void ObserveStandard(const Matrix36d& H, const Matrix3d& Q, Matrix6d* P);

/// What a velocity correction needs (seed 001 App. B, App. C).
struct CorrectionInputs {
  Matrix36d G{Matrix36d::Zero()};  ///< guidance matrix d(dv)/d(x_hat), 3x6 (1/s, -), = [G1 G2]
  Matrix3d S{Matrix3d::Zero()};    ///< mechanization error covariance, 3x3, km^2/s^2, GCRS
  Matrix3d S_M{Matrix3d::Zero()};  ///< correction measurement error covariance, 3x3, km^2/s^2
};

/// B S B^T: a 3x3 velocity covariance (km^2/s^2) embedded in the 6x6 velocity block, B = [0; I].
Matrix6d EmbedVelocityCovariance(const Matrix3d& s);

/// A = [I 0; G1 (G2 + I)] = I + B G (6x6), the map of the estimated deviation x_hat through a
/// correction dv = G x_hat: the matrix of (C4) and (C8).
Matrix6d PostCorrectionMap(const Matrix36d& G);

/// (C14) of 001: C_n = G (W - P) G^T + S, the 3x3 covariance (km^2/s^2) of the velocity
/// correction actually made; its trace is the mean-square correction. W, P: 6x6, just before
/// the correction. G: 3x6. S: 3x3 mechanization error covariance, km^2/s^2. Symmetrised.
Matrix3d CorrectionCovariance(const Matrix6d& W, const Matrix6d& P, const Matrix36d& G,
                              const Matrix3d& S);

/// A velocity correction dv = G x_hat made with error e ~ (0, S) and measured with error
/// ~ (0, S_M). With P_o, W_o the covariances just before it:
///   (C3)  P <- P_o + B S_M B^T
///   (C4)  W <- A (W_o - P_o) A^T + P_o + B S B^T,   A = PostCorrectionMap(G)
///   (C5)  W <- P_o + B S B^T                        (the first term of (C4) dropped)
/// The seed writes "+ S" and "+ S_M" with 3x3 S, S_M: they act on the velocity block (B = [0;I]).
/// (C4) is E[x+ x+^T] for x+ = x + B (G x_hat + e) with x_hat uncorrelated with x - x_hat, so
/// that E[x_hat x_hat^T] = W_o - P_o (the seed's ref. 2). Results symmetrised.
/// W, P: 6x6, in and out; must not be null.
void ApplyCorrection(const CorrectionInputs& in, WUpdate w_update, Matrix6d* W, Matrix6d* P);

/// The term of (C16) of 001 whose trace is Table III's mean-square part of correction n due to
/// the errors in making correction n-1:  G_n Phi (B S_{n-1} B^T) Phi^T G_n^T  (3x3, km^2/s^2).
/// G_n: 3x6 guidance matrix at correction n; phi_n_nm1: 6x6 Phi(t_n, t_{n-1});
/// S_nm1: 3x3 mechanization error covariance of correction n-1, km^2/s^2. Symmetrised.
Matrix3d PreviousCorrectionTerm(const Matrix36d& G_n, const Matrix6d& phi_n_nm1,
                                const Matrix3d& S_nm1);

}  // namespace lincov
