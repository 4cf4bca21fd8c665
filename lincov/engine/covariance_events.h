#pragma once
// The covariance events of seed 001 App. C as free functions: propagation (C1), observation
// (C2, in Joseph form), velocity correction (C3 with C4 or C5) and the statistics of a
// correction (C14, the (C16) term of Table III).
//
// Conventions for every function here:
//  - W: 6x6 covariance of the dispersions x of the actual trajectory from the reference;
//    P: 6x6 covariance of the estimation error x - x_hat; E: 6x6 covariance of the estimated
//    deviation x_hat (see "The estimate's covariance E" below). State [r; v] in GCRS, so entries
//    are km^2 (position block), km^2/s (cross blocks), km^2/s^2 (velocity block).
//  - A velocity correction changes only the velocity: x+ = x + B dv with B = [0; I] (6x3).
//    S (mechanization errors) and S_M (errors in measuring the correction made) are 3x3,
//    km^2/s^2, GCRS, and act on the velocity block through B S B^T.
//  - G = d(dv)/d(x_hat) is the 3x6 guidance matrix (km/s per km, km/s per km/s), G = [G1 G2].
//  - Results are symmetrised ((M + M^T)/2); checking them for PSD is the caller's job
//    (RequirePsd in psd_check.h names the event in its message).
//
//
// The estimate's covariance E.
// The seed forms W - P wherever it needs the covariance of the estimate ((C4), (C14)): "(W - P)
// is the covariance matrix of the estimated deviations" (App. C, after (C4), from its ref. 2).
// When the observations add little information W and P are nearly equal and W - P is a small
// difference of two large matrices, which rounding makes indefinite (a "near-perfect
// injection" k_sigma = 1e-4 gave a NaN RMS correction). lincov therefore carries E, which is
// W - P in exact arithmetic, by a recursion of its own in which no difference of covariances
// is formed. Derivation, event by event, from the seed's recursions of W and P:
//   start (App. C: "P and W are both set equal to the covariance of injection errors"):
//                   E = W0 - P0, a datum (0 when P0 = W0: the estimate starts at the reference);
//   (C1)            W = Phi W Phi^T, P = Phi P Phi^T          =>  E <- Phi E Phi^T;
//   (C2)            W unchanged, P <- P - P H^T (H P H^T + Q)^-1 H P
//                                                             =>  E <- E + P H^T (H P H^T + Q)^-1 H
//                                                             P,
//                   evaluated as the Gram matrix F^T F, F = L^-1 H P with L L^T = H P H^T + Q
//                   (P the prior): a sum of squares, PSD in any rounding;
//   (C3), (C4)      P <- P_o + B S_M B^T,  W <- A E_o A^T + P_o + B S B^T
//                                                             =>  E <- A E_o A^T + B (S - S_M) B^T;
//   (C3), (C5)      P <- P_o + B S_M B^T,  W <- P_o + B S B^T =>  E <- B (S - S_M) B^T;
// and the seed's W - P is replaced by E in (C4) itself and in (C14): C_n = G E G^T + S_n.
// A E A^T = E[(A x_hat)(A x_hat)^T] is the estimate just after the correction (A = I + B G) and
// is PSD in any rounding. The term B (S - S_M) B^T is the one part of the recursion that is not
// a sum of squares: in the seed's model the estimate after a correction is uncorrelated with its
// error (the premise of (C4)), which makes the measured correction the executed one less an
// independent error of covariance S_M, so that E's new part is cov(executed) - cov(error) =
// S - S_M. It is PSD when S_M <= S, i.e. when the correction is known better than it is made;
// where it is not (e.g. mechanization errors off with S_M > 0), E and W - P are indefinite in
// exact arithmetic by up to S_M, a property of the seed's (C3)/(C4) pair that no rounding
// scheme removes.
//
// Example (one correction of the fixed-landing-site law with (C5)):
//   PropagateCovariance(phi, &W);  PropagateCovariance(phi, &P);          // (C1)
//   PropagateCovariance(phi, &E);
//   Matrix6d gain;
//   ObserveJoseph(H, Q, &P, &gain);  E = Symmetrize(E + gain);           // (C2)
//   const Matrix3d C = CorrectionCovariance(E, G, S);                    // (C14)
//   ApplyCorrection({G, S, S_M}, WUpdate::kC5, &W, &P, &E);              // (C3), (C5)
#include <Eigen/Core>

#include "models/types.h"

namespace lincov {

/// Which W update the FLS law uses after a correction (seed 001 (C4) or (C5)).
enum class WUpdate { kC4, kC5 };

/// How the error in measuring a correction enters the estimate's statistics.
enum class CorrectionMeasurement {
  /// The seed's (C3)-(C5): the estimate after a correction is taken as uncorrelated with its
  /// error (the premise of (C4)), so W - P changes by B (S - S_M) B^T, which is indefinite
  /// where S < S_M in some direction (file comment). Reproduces the seed's numbers.
  kSeed,
  /// Exact: the filter is told of the measured correction dv + eta + mu, so the estimate gains
  /// B (eta + mu) and its error loses B mu; their correlation E[x_hat e^T] = -B S_M B^T is
  /// carried by the engine (with E and P, as the joint cov([x_hat; e]) of joint_covariance.h),
  /// so E is PSD by construction and W = E[x x^T] exactly. Differs from kSeed by O(S_M) from the
  /// second correction on (< 1 % of the shipped corrections).
  kCorrelated,
};

/// (C1) of 001: M <- Phi M Phi^T, symmetrised. Used for W, P and E between events.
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
/// W is unchanged by an observation (text after (C2)). lincov's Joseph update (with the direct
/// scalar form ObserveJosephDirect below for badly scaled states).
/// If `gain` is given, it receives what P loses and the estimate's covariance E gains (file
/// comment), P H^T (H P H^T + Q)^-1 H P with P the prior, as the Gram matrix F^T F,
/// F = L^-1 H P, L L^T = H P H^T + Q: PSD in any rounding.
/// H: Mx6 partials of the observed quantities w.r.t. [r; v] (e.g. rad/km, rad/(km/s)).
/// Q: MxM covariance of the measurement errors (e.g. rad^2), symmetric positive definite.
/// P: 6x6 estimation error covariance before (in) and after (out) the observation.
/// gain: 6x6 output (units of P); may be null.
/// Returns K, the 6xM Kalman gain (e.g. km/rad, km/s/rad).
/// @throws NumericalError if H P H^T + Q is not positive definite (e.g. Q singular).
template <int M>
Eigen::Matrix<double, 6, M> ObserveJoseph(const Eigen::Matrix<double, M, 6>& H,
                                          const Eigen::Matrix<double, M, M>& Q, Matrix6d* P,
                                          Matrix6d* gain = nullptr);

// The sizes lincov uses (1: a scalar sighting, 3: three angles, 6: a full-state fix) are
// compiled once, in covariance_events.cc.
extern template Eigen::Matrix<double, 6, 1> ObserveJoseph<1>(const Eigen::Matrix<double, 1, 6>&,
                                                             const Eigen::Matrix<double, 1, 1>&,
                                                             Matrix6d*, Matrix6d*);
extern template Matrix63d ObserveJoseph<3>(const Matrix36d&, const Matrix3d&, Matrix6d*, Matrix6d*);
extern template Matrix6d ObserveJoseph<6>(const Matrix6d&, const Matrix6d&, Matrix6d*, Matrix6d*);

/// The three-angle form of seed 001 (M = 3): ObserveJoseph<3>, also for Q given as an Eigen
/// expression (e.g. sigma^2 * Matrix3d::Identity()).
inline Matrix63d ObserveJoseph(const Matrix36d& H, const Matrix3d& Q, Matrix6d* P,
                               Matrix6d* gain = nullptr) {
  return ObserveJoseph<3>(H, Q, P, gain);
}

/// The scalar form (M = 1) for a measurement of variance `variance` (units^2):
/// ObserveJoseph<1>(H, [variance], P, gain). Returns K (6x1).
Vector6d ObserveJosephScalar(const RowVector6d& H, double variance, Matrix6d* P,
                             Matrix6d* gain = nullptr);

/// What one scalar observation tells of one linear function of the state: (C2) of 001 for
/// D = a.x + nu, nu ~ (0, q), read along y = g.x without forming the 6x6 update,
///   slope           = g.K = g^T P a / (a^T P a + q),   K = P a (a^T P a + q)^-1 (6x1),
///   variance_before = g^T P g,
///   variance_after  = g^T P g - (g^T P a)^2 / (a^T P a + q)   (= g^T P+ g; clamped at 0).
/// q = 0 is an exact observation of D: slope and sqrt(variance_after) are then the regression
/// coefficient of y on D and the conditional sigma of y given D (the Mars approach's dr_p/dD
/// and scatter, seed 003). Equals g.K and g^T P+ g of ObserveJosephScalar(a^T, q, P) in exact
/// arithmetic (tested). a, g: 6x1 (units of D, y per unit of x); q: units of D squared; P: 6x6.
/// Where a^T P a + q is not positive (an exact observation of a quantity P says has no
/// variance, e.g. no dispersion at all, or one rounded to a tiny negative value), nothing can be
/// conditioned on it: slope is NaN and variance_after = variance_before (no throw: a sweep over
/// directions or a zero-error config reports the point as undefined rather than stopping).
struct ScalarObservationMoments {
  double slope{0.0};            ///< units of y per unit of D
  double variance_before{0.0};  ///< units of y squared
  double variance_after{0.0};   ///< units of y squared
};
ScalarObservationMoments ObserveScalarAlong(const Vector6d& a, double q, const Vector6d& g,
                                            const Matrix6d& P);

/// (C2) of 001 for one scalar measurement in the direct Joseph form, entry by entry:
///   K = P H^T / (H P H^T + variance),
///   P <- Symmetrize((I - K H) P (I - K H)^T + variance K K^T).
/// The same update as ObserveJosephScalar in exact arithmetic. ObserveJosephScalar's Gram form
/// is PSD in any rounding but factors P by its eigen-decomposition, whose absolute error
/// (~eps x the largest eigenvalue, a position variance in km^2) is up to eps x (sigma_r /
/// sigma_v)^2 of a velocity variance (km^2/s^2): 2.6e-10 for 10 km against 1e-5 km/s
/// (covariance_events_test), and ~1e-8 in the circumlunar flight's figures; the direct form keeps
/// each entry's relative accuracy (products and sums of entries of one scale), at the price of
/// no PSD guarantee beyond the Joseph form's own (a sum of a congruence of P and a PSD term).
/// The circumlunar analysis's star-horizon sightings use it (the form of its published numbers).
/// H: 1x6 partials of the measured quantity w.r.t. [r; v] (e.g. rad/km, velocity columns zero);
/// variance: the measurement's error variance (e.g. rad^2), > 0; P: 6x6 estimation error
/// covariance before (in) and after (out). Returns K (6x1, e.g. km/rad).
/// Unchecked, as the circumlunar analysis has always been: an indefinite P (a law driven far
/// outside its range, e.g. guidance.time_coefficient near 1) gives a non-positive H P H^T +
/// variance and a meaningless update rather than an exception; a caller that must refuse it
/// checks P (RequirePsd, psd_check.h). Throws std::invalid_argument only if P is null.
Vector6d ObserveJosephDirect(const RowVector6d& H, double variance, Matrix6d* P);

/// What one scalar measurement would remove from each variance of P, without updating it: the
/// diagonal of P H^T (H P H^T + variance)^-1 H P, i.e. (P H^T)_i^2 / (H P H^T + variance) (6x1,
/// units of P's diagonal), with the K of ObserveJosephDirect. For choosing among candidate
/// measurements (e.g. the sighting that most reduces the position variance: the sum of the first
/// three). Arguments and (unchecked) behaviour as ObserveJosephDirect.
Vector6d ScalarObservationReduction(const RowVector6d& H, double variance, const Matrix6d& P);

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

/// The (C3) step of 001 on one covariance alone: m <- m + B s B^T, i.e. s (3x3, km^2/s^2,
/// GCRS) added to the velocity block of m (6x6). For an onboard filter's P after a correction
/// measured with error covariance s = S_M, where the dispersions and the estimate are carried
/// elsewhere (e.g. as the joint Sigma of joint_covariance.h, CorrectJoint). Not symmetrised: s
/// is added as given (a symmetric s keeps m as symmetric as it was); m must not be null.
void AddVelocityCovariance(const Matrix3d& s, Matrix6d* m);

/// A = [I 0; G1 (G2 + I)] = I + B G (6x6), the map of the estimated deviation x_hat through a
/// correction dv = G x_hat: the matrix of (C4) and (C8).
Matrix6d PostCorrectionMap(const Matrix36d& G);

/// (C14) of 001: C_n = G (W - P) G^T + S, the 3x3 covariance (km^2/s^2) of the velocity
/// correction actually made, with the seed's W - P carried as E (file comment):
/// C_n = G E G^T + S; its trace is the mean-square correction. E: 6x6, just before the
/// correction. G: 3x6. S: 3x3 mechanization error covariance, km^2/s^2. Symmetrised.
Matrix3d CorrectionCovariance(const Matrix6d& E, const Matrix36d& G, const Matrix3d& S);

/// A velocity correction dv = G x_hat made with error e ~ (0, S) and measured with error
/// ~ (0, S_M). With P_o, W_o, E_o the covariances just before it (E_o = W_o - P_o in exact
/// arithmetic, carried on its own: file comment):
///   (C3)  P <- P_o + B S_M B^T
///   (C4)  W <- A E_o A^T + P_o + B S B^T,   A = PostCorrectionMap(G)
///         E <- A E_o A^T + B (S - S_M) B^T
///   (C5)  W <- P_o + B S B^T                (the first term of (C4) dropped)
///         E <- B (S - S_M) B^T
/// The seed writes "+ S" and "+ S_M" with 3x3 S, S_M: they act on the velocity block (B = [0;I]).
/// (C4) is E[x+ x+^T] for x+ = x + B (G x_hat + e) with x_hat uncorrelated with x - x_hat, so
/// that E[x_hat x_hat^T] = W_o - P_o (the seed's ref. 2). A E_o A^T is formed once and used in
/// both W and E, so W - P - E after the correction is rounding of the sums alone. Results
/// symmetrised. W, P, E: 6x6, in and out; must not be null.
void ApplyCorrection(const CorrectionInputs& in, WUpdate w_update, Matrix6d* W, Matrix6d* P,
                     Matrix6d* E);

/// The term of (C16) of 001 whose trace is Table III's mean-square part of correction n due to
/// the errors in making correction n-1:  G_n Phi (B S_{n-1} B^T) Phi^T G_n^T  (3x3, km^2/s^2).
/// G_n: 3x6 guidance matrix at correction n; phi_n_nm1: 6x6 Phi(t_n, t_{n-1});
/// S_nm1: 3x3 mechanization error covariance of correction n-1, km^2/s^2. Symmetrised.
Matrix3d PreviousCorrectionTerm(const Matrix36d& G_n, const Matrix6d& phi_n_nm1,
                                const Matrix3d& S_nm1);

}  // namespace lincov
