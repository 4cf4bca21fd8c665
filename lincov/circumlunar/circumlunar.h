#pragma once
// The circumlunar scenario of seed 000 (Levine 1963): the reference, the six correction points,
// the guidance procedures 1-4 and the sec. 8 rule, and the "perfect" flights (perfect injection
// and measurements) that show what the conic laws command on the reference.
//
// Correction points (times from the reference; configurable offsets):
//   1 TLI + 5 h; 2 entry into the Moon's sphere of influence (Laplace radius, see
//   transition/circumlunar_reference.h); 3 perilune - 1.5 h; 4 SOI exit; 5 SOI exit + 24 h;
//   6 entry - 12 h.
// Laws per point and procedure (seed 000 secs. 6-8):
//   point 1: position guidance to the reference position at point 2 (conic about the Earth);
//   point 2: perilune guidance (r_p and plane of the reference flyby);
//   point 3: perilune guidance (1, 2, 3); position guidance to the reference position at point 4
//            about the Moon (4); the rule: that position correction if below the threshold,
//            else perilune guidance;
//   points 4-6: perigee guidance: original (1), adjusted time (2), improved (3, 4, rule).
#include <array>
#include <string>
#include <vector>

#include "lincov/circumlunar/circumlunar_config.h"
#include "models/circumlunar_guidance.h"
#include "transition/circumlunar_reference.h"

namespace lincov {

inline constexpr int kCircumlunarPoints = 6;

struct CircumlunarScenario {
  CircumlunarConfig config;
  transition::CircumlunarSpec spec;
  transition::CircumlunarDynamics dynamics;
  transition::CircumlunarReference reference;
  std::array<double, kCircumlunarPoints> point_times{};  ///< TDB s
  /// The laws' dynamics in a flight (Monte Carlo samples): events refined to the time's
  /// resolution (Propagator::FindEventState's 4 ulps of t).
  models::GuidanceDynamics guidance_dynamics;
  /// The same with events refined to their last bits (FindEvent's precision), for the linear
  /// analysis: its guidance matrices are central differences of the laws, which divide the
  /// laws' numerical noise by the 2 km step, and its figures are printed to 4-5 digits.
  models::GuidanceDynamics guidance_dynamics_exact;
  models::PerigeeTarget perigee_target;
  double perilune_radius_km{0.0};
  Vector3d point2_target_gcrs{Vector3d::Zero()};  ///< reference position at point 2, km
  Vector3d point4_target_mci{Vector3d::Zero()};   ///< reference selenocentric position at 4, km
};

/// Targets the reference and sets up points and targets. @throws std::runtime_error.
/// like (may be null): a scenario built from a config whose reference differs at most in the
/// site's longitude or alpha0 (the geometry study's points): its ephemeris table (where it covers
/// the span) and its targeting's steps 1-2 (transition::CircumlunarTargetingStart, where it fits
/// and the integrator's tolerances are the same) are reused; the results are bit-identical to a
/// build without it.
CircumlunarScenario BuildCircumlunarScenario(const CircumlunarConfig& config,
                                             const CircumlunarScenario* like = nullptr);

/// The correction at point k (0-based) for procedure `id` from the estimate x_hat at t.
/// *law names the law used ("position", "perilune", "perigee", ...).
/// @throws std::runtime_error if the law's conic is undefined for x_hat (a non-finite dv), or
/// its integration finds no perilune / perigee.
/// exact: with guidance_dynamics_exact (the linear analysis), else guidance_dynamics.
Vector3d CircumlunarCorrection(const CircumlunarScenario& s, const std::string& id, int k, double t,
                               const Vector6d& x_hat, std::string* law = nullptr,
                               bool exact = false);

struct PerfectRun {
  std::string id;
  std::array<Vector3d, kCircumlunarPoints> dv{};  ///< km/s, GCRS
  std::array<std::string, kCircumlunarPoints> law{};
  /// State just after each correction (the nominal flight of the linear analysis).
  std::array<Vector6d, kCircumlunarPoints> state_after{};
};

/// The flight from the reference TLI state with perfect knowledge: at each point the law of the
/// procedure is applied to the true state.
PerfectRun RunPerfect(const CircumlunarScenario& s, const std::string& id);

/// Sec. 7's Delta t_p = k r_o (r_p - r'_p) against the conic: at points 4-6 of the reference,
/// k_conic = (d t_p / d r_p) / r_o (s/km^2) of the pericentre conic of step 3.
/// k_law: the same ratio for the change the law's correction actually makes: the original
/// perigee law (procedure 1) aimed at r_p +- 10 km, its dv applied, the flight integrated to
/// perigee with the full dynamics: (d t_p / d r_p achieved) / r_o.
struct TimeCoefficientStudy {
  std::array<double, 3> r0_km{};
  std::array<double, 3> k_conic_s_per_km2{};
  std::array<double, 3> k_law_s_per_km2{};
};
TimeCoefficientStudy StudyTimeCoefficient(const CircumlunarScenario& s);

}  // namespace lincov
