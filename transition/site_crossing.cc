#include "transition/site_crossing.h"

#include <cmath>
#include <limits>

#include "models/constants.h"
#include "models/landing.h"

namespace lincov::transition {
namespace {

namespace c = lincov::constants;
constexpr double kScanStepH = 0.05;
constexpr double kPhiMin = 0.05, kPhiMax = 1.5;  // rad: entry ranges an Apollo-type vehicle flies
// phi = angle(u_e, u_L(t + t_F(phi))) contracts by d t_F/d phi * omega ~ 0.06 per iteration.
constexpr int kPhiIterations = 30;
// A phi jump between neighbouring scan points larger than this is a branch change, not a root.
constexpr double kPhiContinuity = 0.1;
// Score weight of the offset (rad per hour): prefer the crossing nearest the guessed epoch.
constexpr double kOffsetWeight = 0.01;

}  // namespace

double SignedPlaneAngle(const Vector3d& u_e, const Vector3d& u_l, const Vector3d& n) {
  return std::atan2(u_e.cross(u_l).dot(n), u_e.dot(u_l));
}

std::optional<SiteCrossing> ScanSiteCrossing(const models::EarthRotation& earth,
                                             const models::LandingSite& site, double entry_time,
                                             const Vector3d& u_e, const Vector3d& n,
                                             double window_h, double phi_guess_rad,
                                             double current_offset_h) {
  double best_score = std::numeric_limits<double>::infinity();
  SiteCrossing best;
  double prev_f = 0.0, prev_phi = 0.0;
  bool have_prev = false;
  for (double off = -window_h; off <= window_h; off += kScanStepH) {
    double phi = phi_guess_rad;
    Vector3d u_l;
    for (int it = 0; it < kPhiIterations; ++it) {
      u_l = earth.SiteUnitGcrs(
          site, entry_time + off * c::kSecondsPerHour + models::FlightTimeFromEntry(phi));
      phi = SignedPlaneAngle(u_e, u_l, n);
      if (phi < 0.0) phi += 2.0 * c::kPi;
    }
    const double f = n.dot(u_l);
    if (have_prev && (prev_f <= 0.0) != (f <= 0.0) && phi > kPhiMin && phi < kPhiMax &&
        std::abs(phi - prev_phi) < kPhiContinuity) {
      const double off_root = current_offset_h + off - kScanStepH * f / (f - prev_f);
      const double score = std::abs(phi - phi_guess_rad) + kOffsetWeight * std::abs(off_root);
      if (score < best_score) {
        best_score = score;
        best = {off_root, phi};
      }
    }
    prev_f = f;
    prev_phi = phi;
    have_prev = true;
  }
  if (!std::isfinite(best_score)) return std::nullopt;
  return best;
}

}  // namespace lincov::transition
