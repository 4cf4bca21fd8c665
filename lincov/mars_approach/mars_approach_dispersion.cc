#include "lincov/mars_approach/mars_approach_dispersion.h"

#include <fmt/format.h>

#include <cmath>

#include "lincov/engine/covariance_events.h"
#include "lincov/sampling/psd_check.h"

namespace lincov {
namespace c = constants;

Matrix3d MidcourseVelocityCovariance(const Vector6d& x, MidcoursePattern pattern, double sigma_dv,
                                     double sigma_in, double sigma_out) {
  const Vector3d v_hat = x.tail<3>().normalized();
  const Vector3d h_hat = x.head<3>().cross(x.tail<3>()).normalized();
  const Vector3d n_hat = v_hat.cross(h_hat);
  const Vector3d d = pattern == MidcoursePattern::kAlongV ? v_hat : n_hat;
  const Vector3d p = pattern == MidcoursePattern::kAlongV ? n_hat : v_hat;
  auto cos2 = [](double s) { return 0.5 * (1.0 + std::exp(-2.0 * s * s)); };
  auto sin2 = [](double s) { return 0.5 * (1.0 - std::exp(-2.0 * s * s)); };
  const double s2 = sigma_dv * sigma_dv;
  return s2 * (cos2(sigma_out) * cos2(sigma_in) * d * d.transpose() +
               cos2(sigma_out) * sin2(sigma_in) * p * p.transpose() +
               sin2(sigma_out) * h_hat * h_hat.transpose());
}

Matrix6d FinalMidcourseDispersion(const MarsApproachNominal& nominal,
                                  const MarsApproachConfig& config, MidcoursePattern pattern,
                                  double t_before_s) {
  return mars::LinearW(mars::ApproachSetup(config, nominal), pattern == mars::kPatterns[0] ? 0 : 1,
                       t_before_s);
}

namespace mars {

Matrix6d LinearW(const ApproachSetup& s, int pi, double t_before) {
  const MarsApproachConfig& cfg = s.cfg;
  Matrix6d w = EmbedVelocityCovariance(
      MidcourseVelocityCovariance(s.x_frame, kPatterns[pi], cfg.dv_sigma_mps / kMpsPerKms,
                                  cfg.pointing_in_plane_sigma_deg * c::kDegToRad,
                                  cfg.pointing_out_of_plane_sigma_deg * c::kDegToRad));
  PropagateCovariance(s.StmFromMidcourse(t_before), &w);
  RequirePsd(w,
             fmt::format("W at T_p = {:.3f} days (pattern {}{})", t_before / kDay,
                         PatternName(kPatterns[pi]), cfg.sun_third_body ? ", with the Sun" : ""));
  return w;
}

}  // namespace mars
}  // namespace lincov
