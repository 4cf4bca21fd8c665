#include "lincov/lunar_return/oem_export.h"

#include <algorithm>
#include <utility>

#include "models/time_scales.h"

namespace lincov {
namespace {
constexpr int kEpochDecimals = 6;  // microseconds
}

reports::OemCovariance OemCovarianceBlock(const StateCovariance& covariance, std::string comment) {
  return {OemEpoch(covariance.epoch_tdb_s), std::string(CcsdsRefFrame(covariance.frame)),
          reports::PackLowerTriangle(covariance.matrix), std::move(comment)};
}

std::string OemEpoch(double t_tdb) { return models::TdbSecondsToIso(t_tdb, "TDB", kEpochDecimals); }

reports::Oem ReferenceOem(const LunarReturnScenario& s, const OemOptions& options) {
  reports::Oem oem;
  oem.originator = "LINCOV";
  oem.creation_date = options.creation_date.empty() ? OemEpoch(s.t_tei()) : options.creation_date;
  reports::OemSegment seg;
  seg.object_name = "LUNAR RETURN REFERENCE";
  seg.object_id = "LINCOV-REF";
  seg.center_name = "EARTH";
  seg.ref_frame = "EME2000";
  seg.time_system = "TDB";
  seg.comments.push_back("Reference of " + s.config.name);
  seg.comments.push_back("Earth, Moon, Sun point masses (ERFA ephemerides); TEI to vacuum perigee");
  const double t0 = s.t_tei();
  const double t1 = s.t_perigee();
  std::vector<double> times;
  for (double t = t0; t < t1; t += options.step_s) times.push_back(t);
  for (const Event& e : s.events) times.push_back(e.t);
  times.push_back(s.reference.entry_time);
  times.push_back(t1);
  std::sort(times.begin(), times.end());
  times.erase(std::unique(times.begin(), times.end(),
                          [](double a, double b) { return std::abs(a - b) < 1e-3; }),
              times.end());
  Vector6d x = s.reference.tei_state;
  double t = t0;
  for (double tk : times) {
    x = s.dynamics.propagator->Propagate(t, x, tk);
    t = tk;
    seg.states.push_back({OemEpoch(tk), x(0), x(1), x(2), x(3), x(4), x(5)});
  }
  seg.start_time = seg.states.front().epoch;
  seg.stop_time = seg.states.back().epoch;
  if (options.covariances != nullptr) {
    for (const CorrectionRecord& c : options.covariances->corrections) {
      const std::string when = "correction " + std::to_string(c.number);
      seg.covariances.push_back(OemCovarianceBlock(
          c.W_c4_after, "W (dispersions, (C4)) after " + when + ", " + options.covariance_label));
      seg.covariances.push_back(OemCovarianceBlock(
          c.P_after, "P (estimation errors) after " + when + ", " + options.covariance_label));
    }
  }
  oem.segments.push_back(seg);
  return oem;
}

}  // namespace lincov
