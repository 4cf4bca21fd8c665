#pragma once
// The linear dispersion of the Mars approach (seed 003): the covariance of the final midcourse
// velocity error and W, its image at a time before periapsis, W = Phi W0 Phi^T with
// W0 = diag(0, W_v) (6x6, km, km/s, Mars-centred GCRS axes), Phi from the flow's variational
// equations (ApproachSetup::StmFromMidcourse) and the propagation by the engine's
// PropagateCovariance.
#include "lincov/mars_approach/mars_approach_config.h"
#include "lincov/mars_approach/mars_approach_reference.h"
#include "models/types.h"

namespace lincov {

/// Covariance (3x3, km^2/s^2) of the final midcourse velocity error e u(eps_in, eps_out) for
/// e ~ N(0, sigma_dv), pointing angles eps ~ N(0, sigma) about the pattern's direction (V for A,
/// the in-plane normal V x h for B), exact second moments (E[cos^2 eps] = (1 + exp(-2 s^2))/2).
Matrix3d MidcourseVelocityCovariance(const Vector6d& x_midcourse, MidcoursePattern pattern,
                                     double sigma_dv_kms, double sigma_in_rad,
                                     double sigma_out_rad);

/// W at t_before_s before periapsis (6x6, km, km/s, Mars-centred GCRS axes): the final
/// midcourse velocity covariance (above) at midcourse.days_before_periapsis carried by the STM of
/// the config's dynamics (Mars two-body, or with the Sun: dynamics.sun_third_body),
/// W = Phi W0 Phi^T, W0 = diag(0, W_v), Phi from transition::Propagator's variational equations.
Matrix6d FinalMidcourseDispersion(const MarsApproachNominal& nominal,
                                  const MarsApproachConfig& config, MidcoursePattern pattern,
                                  double t_before_s);

namespace mars {

/// Linear W at t_before (s before periapsis) for pattern index pi (6x6, km, km/s, Mars-centred
/// GCRS axes): W = Phi W0 Phi^T, W0 = diag(0, W_v) the final midcourse velocity covariance in
/// the setup's error frame, Phi = Phi(t_before, t_mc) of the flow (two-body, or with the Sun).
/// @throws NumericalError if W is not PSD.
Matrix6d LinearW(const ApproachSetup& s, int pi, double t_before);

}  // namespace mars
}  // namespace lincov
