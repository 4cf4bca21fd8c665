#include "lincov/lunar_return/oem_export.h"

#include <fmt/format.h>

#include <algorithm>
#include <filesystem>
#include <utility>

#include "lincov/engine/covariance_map.h"
#include "models/reference_frames.h"
#include "models/time_scales.h"

namespace lincov {
namespace {
constexpr int kEpochDecimals = 6;  // microseconds
}

reports::OemCovariance OemCovarianceBlock(const StateCovariance& covariance, std::string comment) {
  Matrix6d matrix = covariance.matrix;
  if (covariance.frame == CovarianceFrame::kGcrs) {  // written as EME2000
    Matrix6d b = Matrix6d::Zero();
    b.topLeftCorner<3, 3>() = b.bottomRightCorner<3, 3>() = models::FrameBiasGcrsToEme2000();
    matrix = RotateCovariance<6>(b, covariance.matrix);
  }
  return {OemEpoch(covariance.epoch_tdb_s), std::string(CcsdsRefFrame(covariance.frame)),
          reports::PackLowerTriangle(matrix), std::move(comment)};
}

std::string OemEpoch(double t_tdb) { return models::TdbSecondsToIso(t_tdb, "TDB", kEpochDecimals); }

namespace {

// The covariance section of one kind (W or P) after each correction, its description (kind,
// case, law, which correction each matrix follows) in the first matrix's comment, right after
// COVARIANCE_START (502.0 7.8.9).
void AddCovariances(const OemOptions& options, reports::OemSegment* seg) {
  const bool w = options.covariance_kind == OemCovarianceKind::kDispersions;
  std::string description =
      std::string(w ? "W (dispersions of the actual trajectory, (C4) recursion)"
                    : "P (estimation errors of the onboard filter)") +
      ", " + options.covariance_label + ", km**2 km**2/s km**2/s**2";
  for (const CorrectionRecord& c : options.covariances->corrections) {
    description += fmt::format("\nmatrix {}: just after correction {} ({:.4f} h after TEI)",
                               c.number, c.number, c.t_h);
  }
  for (const CorrectionRecord& c : options.covariances->corrections) {
    seg->covariances.push_back(OemCovarianceBlock(w ? c.W_c4_after : c.P_after,
                                                  seg->covariances.empty() ? description : ""));
  }
}

}  // namespace

reports::Oem ReferenceOem(const LunarReturnScenario& s, const OemOptions& options) {
  reports::Oem oem;
  oem.originator = "LINCOV";
  oem.creation_date =
      options.creation_date.empty() ? reports::OemCreationDate() : options.creation_date;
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
  const Matrix3d to_eme2000 = models::FrameBiasGcrsToEme2000();
  Vector6d x = s.reference.tei_state;
  double t = t0;
  for (double tk : times) {
    x = s.dynamics.propagator->Propagate(t, x, tk);
    t = tk;
    const Vector6d e = models::RotateState(to_eme2000, x);
    seg.states.push_back({OemEpoch(tk), e(0), e(1), e(2), e(3), e(4), e(5)});
  }
  seg.interpolation = options.interpolation;
  seg.interpolation_degree = options.interpolation_degree;
  seg.start_time = seg.states.front().epoch;
  seg.stop_time = seg.states.back().epoch;
  if (options.covariances != nullptr) AddCovariances(options, &seg);
  oem.segments.push_back(seg);
  return oem;
}

}  // namespace lincov

namespace lincov {

std::string EstimationOemPath(const std::string& path) {
  const std::filesystem::path p(path);
  std::filesystem::path sibling = p;
  sibling.replace_filename(p.stem().string() + "_P" + p.extension().string());
  return sibling.string();
}

}  // namespace lincov
