#include "lincov/mars_approach/mars_approach_range.h"

#include <algorithm>
#include <boost/math/tools/roots.hpp>
#include <cmath>
#include <cstdint>

#include "models/approach_guidance.h"
#include "models/constants.h"
#include "models/ephemeris.h"

namespace lincov {
namespace c = constants;
namespace {

using mars::kDay;

/// Figure 3 abscissae: angle B, deg.
constexpr double kFig3FirstDeg = 2.0, kFig3LastDeg = 178.0, kFig3StepDeg = 1.0;

/// The vehicle-Earth range days_from_earth after departure on the geocentric escape hyperbola of
/// the Lambert V_inf (parking orbit periapsis), km.
double EscapeRangeKm(const MarsApproachConfig& cfg, const MarsApproachNominal& nom) {
  const double rp_e = c::kRadiusEarth + cfg.parking_altitude_km;
  const double vinf = nom.v_inf_departure_kms;
  const double t_out = cfg.days_from_earth * kDay;
  auto g = [&](double r) { return HyperbolaTimeToPeriapsis(r, rp_e, vinf, c::kGmEarth) - t_out; };
  // A bracket for any t_out > 0: g(rp_e) = -t_out < 0 and, the speed falling outward from its
  // periapsis value v_p, r(t_out) <= rp_e + v_p t_out. The ends used since the seed's 5 days (just
  // above the periapsis, 10 V_inf t_out) are kept wherever they bracket the root: days_from_earth
  // down to seconds after departure are then solved as well, the default's iterates unchanged.
  const double v_p = std::sqrt(vinf * vinf + 2.0 * c::kGmEarth / rp_e);
  const double lo = g(rp_e * (1 + 1e-9)) < 0.0 ? rp_e * (1 + 1e-9) : rp_e;
  const double hi = std::max(vinf * t_out * 10.0, rp_e + v_p * t_out);
  std::uintmax_t it = 200;
  const auto br = boost::math::tools::toms748_solve(
      g, lo, hi, [](double a, double b) { return std::abs(b - a) <= 1e-12 * b; }, it);
  return 0.5 * (br.first + br.second);
}

}  // namespace

RangeDetermination MakeRangeDetermination(const MarsApproachConfig& cfg,
                                          const MarsApproachNominal& nom) {
  RangeDetermination rd;
  rd.r_e_km = EscapeRangeKm(cfg, nom);
  const Vector3d r_e_vec = rd.r_e_km * nom.v_inf_departure_hat;  // along the asymptote
  const double t5 = nom.t_departure + cfg.days_from_earth * kDay;
  const Vector3d moon = models::MoonStateErfa(t5).r;
  const Vector3d sun = models::SunStateErfa(t5).r;
  const double sa = cfg.sigma_a_arcsec * c::kArcsecToRad;
  const double sbc = cfg.sigma_bc_arcsec * c::kArcsecToRad;
  rd.r_em_km = moon.norm();
  const double b_moon =
      std::acos(std::clamp(r_e_vec.normalized().dot(moon.normalized()), -1.0, 1.0));
  const models::RangeTriangle tm = models::SolveRangeTriangle(rd.r_e_km, rd.r_em_km, b_moon);
  rd.b_moon_deg = b_moon * c::kRadToDeg;
  rd.a_moon_deg = tm.a * c::kRadToDeg;
  rd.c_moon_deg = tm.c * c::kRadToDeg;
  rd.sigma_b_moon_km = models::RangeSigmaMeasuringB(tm.a, b_moon, tm.r_b, rd.r_em_km, sa, sbc);
  rd.sigma_c_moon_km = models::RangeSigmaMeasuringC(tm.a, tm.c, rd.r_e_km, sa, sbc);
  const double b_sun = std::acos(std::clamp(r_e_vec.normalized().dot(sun.normalized()), -1.0, 1.0));
  const models::RangeTriangle ts = models::SolveRangeTriangle(rd.r_e_km, sun.norm(), b_sun);
  rd.a_sun_deg = ts.a * c::kRadToDeg;
  rd.b_sun_deg = b_sun * c::kRadToDeg;
  rd.c_sun_deg = ts.c * c::kRadToDeg;
  rd.sigma_b_sun_km = models::RangeSigmaMeasuringB(ts.a, b_sun, ts.r_b, sun.norm(), sa, sbc);
  rd.sigma_c_sun_km = models::RangeSigmaMeasuringC(ts.a, ts.c, rd.r_e_km, sa, sbc);
  for (double b = kFig3FirstDeg; b <= kFig3LastDeg + 1e-9; b += kFig3StepDeg) {
    const models::RangeTriangle t =
        models::SolveRangeTriangle(rd.r_e_km, rd.r_em_km, b * c::kDegToRad);
    rd.curve_b_deg.push_back(b);
    rd.curve_sigma_eq1_km.push_back(
        models::RangeSigmaMeasuringB(t.a, b * c::kDegToRad, t.r_b, rd.r_em_km, sa, sbc));
    rd.curve_sigma_eq2_km.push_back(models::RangeSigmaMeasuringC(t.a, t.c, rd.r_e_km, sa, sbc));
  }
  return rd;
}

}  // namespace lincov
