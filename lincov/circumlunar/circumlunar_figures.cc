#include "lincov/circumlunar/circumlunar_figures.h"

#include <fmt/format.h>

#include "lincov/circumlunar/circumlunar_report.h"
#include "lincov/circumlunar/circumlunar_units.h"
#include "models/constants.h"

namespace lincov {

std::vector<reports::Figure> CircumlunarFigures(const CircumlunarScenario& s,
                                                const CircumlunarResults& r) {
  namespace c = lincov::constants;
  const CircumlunarUnits u = CircumlunarUnitsOf(s.config.report_units);
  std::vector<reports::Figure> figs;
  {
    reports::Figure f;
    f.name = "rms_corrections";
    f.title = "RMS velocity corrections by point (lines: linear; points: Monte Carlo)";
    f.x = {"Correction point", ""};
    f.y = {"RMS correction", u.speed_unit, true};
    for (const auto& p : r.procedures) {
      std::vector<double> x, y, ymc;
      for (int k = 0; k < kCircumlunarPoints; ++k) {
        x.push_back(k + 1);
        y.push_back(p.linear.rms_mph[k] * u.speed);
        if (p.mc) ymc.push_back(p.mc->dv_mph[k].rms * u.speed);
      }
      f.series.push_back({"linear, " + p.linear.id, x, y, reports::SeriesStyle::kLines});
      if (p.mc) f.series.push_back({"MC, " + p.linear.id, x, ymc, reports::SeriesStyle::kPoints});
    }
    figs.push_back(f);
  }
  if (!r.procedures.empty()) {
    const CircumlunarLinear& lin = r.procedures.front().linear;
    reports::Figure f;
    f.name = "navigation_sigma";
    f.title =
        "RSS position sigma: dispersions (W) and the onboard estimate (P), procedure " + lin.id;
    f.x = {"Time after TLI", "h"};
    f.y = {"sigma", u.dist_unit, true};
    const double to_dist = u.dist / c::kKmPerStatuteMile;  // km -> report distance unit
    std::vector<double> w, p;
    for (std::size_t i = 0; i < lin.history_t_h.size(); ++i) {
      w.push_back(lin.history_sigma_w_km[i] * to_dist);
      p.push_back(lin.history_sigma_p_km[i] * to_dist);
    }
    f.series.push_back({"dispersions (W)", lin.history_t_h, w, reports::SeriesStyle::kLines});
    f.series.push_back({"estimate (P)", lin.history_t_h, p, reports::SeriesStyle::kLines});
    for (int k = 0; k < kCircumlunarPoints; ++k) {
      f.markers.push_back(
          {(s.point_times[k] - s.reference.tli_time) / c::kSecondsPerHour, std::to_string(k + 1)});
    }
    figs.push_back(f);
  }
  if (r.geometry) {
    const CircumlunarGeometryStudy& g = *r.geometry;
    reports::Figure f;
    f.name = "geometry";
    f.title =
        "Procedure 3's RMS corrections 4-6 against alpha0 (lines: linear; points: Monte Carlo)";
    f.x = {"Perigee-to-site angle alpha0", "deg"};
    f.y = {"RMS correction", u.speed_unit, true};
    for (int k = 0; k < 3; ++k) {
      std::vector<double> x, y, xm, ym;
      for (const CircumlunarGeometryPoint& p : g.points) {
        if (!p.ok) continue;
        x.push_back(p.alpha0_rad * c::kRadToDeg);
        y.push_back(p.linear_mph[k] * u.speed);
        if (p.mc_samples >= 2) {
          xm.push_back(x.back());
          ym.push_back(p.mc[k].rms * u.speed);
        }
      }
      if (x.empty()) continue;
      f.series.push_back(
          {fmt::format("linear, point {}", 4 + k), x, y, reports::SeriesStyle::kLinesPoints});
      if (!xm.empty()) {
        f.series.push_back(
            {fmt::format("MC, point {}", 4 + k), xm, ym, reports::SeriesStyle::kPoints});
      }
    }
    f.markers.push_back({s.perigee_target.alpha0 * c::kRadToDeg > 180.0
                             ? s.perigee_target.alpha0 * c::kRadToDeg - 360.0
                             : s.perigee_target.alpha0 * c::kRadToDeg,
                         "this reference"});
    if (!f.series.empty()) figs.push_back(f);
  }
  return figs;
}

}  // namespace lincov
