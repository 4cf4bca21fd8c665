#pragma once
// The reference of the Mars approach (seed 003, Hamer & Johnson 1972): the nominal approach
// hyperbola (V_inf derived from r_p and the time from the sphere of influence), oriented by a
// real 1971 Earth-Mars transfer (Lambert, eraPlan94) or explicitly, and the flow about it that
// every stage shares (ApproachSetup): the dynamics (Mars two-body, or with the Sun as a third
// body: dynamics.sun_third_body, models/mars_dynamics.h), integrated with its STM by
// transition::Propagator (RKF78 of the state and the variational equations).
//
// Frames: Mars-centred, GCRS axes (J2000 mean equator); heliocentric states on the same axes.
// Times before periapsis ("tb") are seconds, positive, decreasing forward in time.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <vector>

#include "lincov/mars_approach/mars_approach_config.h"
#include "models/constants.h"
#include "models/types.h"
#include "transition/propagator.h"

namespace lincov {

/// Which way the final midcourse errors point (seed 003, "Effect of different midcourse
/// procedure").
enum class MidcoursePattern {
  kAlongV,   ///< "A": error essentially along V
  kNormalV,  ///< "B": error essentially perpendicular to V (in the orbit plane)
};
const char* PatternName(MidcoursePattern p);  ///< "A" | "B"

/// The nominal approach.
struct MarsApproachNominal {
  double mu{0.0};           ///< km^3/s^2 (constants::kGmMars)
  double rp_km{0.0};        ///< nominal periapsis radius
  double v_inf_kms{0.0};    ///< derived: T(r_soi -> periapsis) = t_soi
  double t_periapsis{0.0};  ///< TDB s past J2000
  Vector6d x_periapsis;     ///< 6x1, km, km/s, Mars-centred GCRS axes
  Vector3d asymptote_hat;   ///< unit incoming V_inf direction
  Vector3d sun_hat;         ///< unit direction Mars -> Sun at periapsis time
  double sun_out_of_plane_rad{0.0};
  // Transfer (orientation source "transfer"); zero otherwise.
  double t_departure{0.0};
  double v_inf_departure_kms{0.0};
  double v_inf_arrival_lambert_kms{0.0};  ///< |v2 - v_Mars| of the Lambert arc (not used: V_inf
                                          ///< comes from the seed's r_p and t_soi)
  Vector3d v1_helio{Vector3d::Zero()};    ///< heliocentric velocity after departure, km/s
  Vector3d v_inf_departure_hat{Vector3d::Zero()};

  /// The nominal state t_before seconds before periapsis (two-body, exact).
  Vector6d StateBefore(double t_before_s) const;
};

/// Builds the nominal approach from the config.
/// @throws std::invalid_argument if the Sun angle cannot be met with the asymptote (the Sun
/// would have to be more than sun_out_of_plane from the asymptote direction).
MarsApproachNominal BuildMarsApproachNominal(const MarsApproachConfig& config);

/// Time (s) from radius r to the periapsis rp on the hyperbola of excess speed v_inf (km, km/s,
/// mu km^3/s^2): sqrt(-a^3/mu) (e sinh F - F) with cosh F = (1 - r/a)/e, a = -mu/v_inf^2.
double HyperbolaTimeToPeriapsis(double r, double rp, double v_inf, double mu);

/// The stages of the run and what they share (this folder's files and their tests; not the
/// scenario's interface, which is mars_approach.h and mars_approach_kind.h).
namespace mars {

/// Seconds per day; metres per second in a km/s.
inline constexpr double kDay = constants::kSecondsPerDay;
inline constexpr double kMpsPerKms = 1000.0;

/// The two patterns in the order of the results (index pi: 0 = A, 1 = B).
inline constexpr MidcoursePattern kPatterns[2] = {MidcoursePattern::kAlongV,
                                                  MidcoursePattern::kNormalV};

/// What every stage shares: the config, the nominal, the dynamics, the final-midcourse state,
/// the frame of its errors and the evaluation times.
struct ApproachSetup {
  ApproachSetup(const MarsApproachConfig& config, const MarsApproachNominal& nominal);

  /// State at tb1 (s before periapsis) from x0 at tb0 (6x1, km, km/s, Mars-centred GCRS).
  Vector6d Flow(double tb0, const Vector6d& x0, double tb1) const {
    return propagator.Propagate(nom.t_periapsis - tb0, x0, nom.t_periapsis - tb1);
  }
  /// Phi(tb, t_mc) (6x6, [r; v], km, km/s) along the flow from the final midcourse state: the
  /// variational equations integrated with the state (transition::Propagator).
  Matrix6d StmFromMidcourse(double tb) const {
    return propagator.PropagateWithStm(nom.t_periapsis - t_mc, x_mc, nom.t_periapsis - tb).phi;
  }
  /// The nominal state tb seconds before periapsis.
  Vector6d NominalAt(double tb) const {
    return cfg.sun_third_body ? Flow(0.0, nom.x_periapsis, tb) : nom.StateBefore(tb);
  }
  /// Index in `eval` of the time t_days before periapsis.
  std::size_t EvalIndex(double t_days) const {
    return static_cast<std::size_t>(
        std::find_if(eval.begin(), eval.end(),
                     [&](double t) { return std::abs(t - t_days * kDay) < 1e-6; }) -
        eval.begin());
  }

  const MarsApproachConfig& cfg;
  const MarsApproachNominal& nom;
  double mu;
  double t_mc;                        ///< final midcourse, s before periapsis
  transition::Propagator propagator;  ///< Mars (and the Sun): state and STM
  Vector6d x_mc;                      ///< nominal state at the final midcourse
  Vector6d x_frame;  ///< a state whose V and orbit normal give the midcourse error frame
  double sigma_theta, sigma_alpha, lambda, sigma_c;  ///< rad, rad, rad, km/s
  std::vector<double> eval;  ///< evaluation times, s before periapsis, decreasing
};

}  // namespace mars
}  // namespace lincov
