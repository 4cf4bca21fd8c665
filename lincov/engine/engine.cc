#include "lincov/engine/engine.h"

#include <fmt/format.h>
#include <cmath>

#include "lincov/engine/covariance_events.h"
#include "lincov/sampling/psd_check.h"
#include "models/constants.h"

namespace lincov {
namespace {

HistoryRecord Snapshot(double t, double t_h, const char* event, int obs, const Matrix6d& W,
                       const Matrix6d& P) {
  HistoryRecord h;
  h.t = t;
  h.t_h = t_h;
  h.event = event;
  h.obs_index = obs;
  h.est_pos_rms_km = std::sqrt(P.topLeftCorner<3, 3>().trace());
  h.est_vel_rms_kms = std::sqrt(P.bottomRightCorner<3, 3>().trace());
  h.disp_pos_rms_km = std::sqrt(W.topLeftCorner<3, 3>().trace());
  h.disp_vel_rms_kms = std::sqrt(W.bottomRightCorner<3, 3>().trace());
  h.W = W;
  h.P = P;
  return h;
}

// NaN/Inf always stops the run; loss of definiteness stops it in debug builds and is counted in
// release builds (issue 7, item 5).
void Check(const Matrix6d& m, const std::string& what, int* warnings) {
  const PsdReport r = CheckCovariance(m);
  if (!r.finite) RequirePsd(m, what);  // throws, naming the NaN/Inf
  if (r.min_eigenvalue < -kPsdRelativeTolerance * std::max(r.max_eigenvalue, 0.0)) {
#ifndef NDEBUG
    RequirePsd(m, what);
#endif
    ++*warnings;
  }
}

}  // namespace

EngineResult RunLinearCovariance(const EngineSetup& setup, const GuidanceLaw& law) {
  const transition::StmTable& table = *setup.table;
  EngineResult out;
  Matrix6d W = setup.W0, W4 = setup.W0, P = setup.P0;
  double t = setup.t_start;
  const double t_tei = setup.t_start;
  auto hours = [&](double tt) { return (tt - t_tei) / constants::kSecondsPerHour; };
  int obs = 0;
  out.history.push_back(Snapshot(t, 0.0, "injection", 0, W4, P));
  std::optional<Matrix3d> previous_S;
  double previous_t = t;
  auto where = [&](const Event& e, const char* q) {
    return fmt::format("{} after {} ({}, {}) at t = {:.2f} h", q, EventName(e), setup.label,
                       law.id(), e.t_h);
  };

  for (const Event& e : setup.events) {
    const Matrix6d phi = table.Phi(e.t, t);
    PropagateCovariance(phi, &W);
    PropagateCovariance(phi, &W4);
    PropagateCovariance(phi, &P);
    t = e.t;
    if (e.kind == EventKind::kObservation) {
      const models::AngleMeasurement& m = setup.measurements.at(e.number - 1);
      try {
        out.kalman_gains.push_back(ObserveJoseph(m.H, m.Q, &P));
      } catch (const NumericalError& err) {  // name the event (engine.h)
        throw NumericalError(where(e, "P") + ": " + err.what());
      }
      ++obs;
      Check(P, where(e, "P"), &out.psd_warnings);
      out.history.push_back(Snapshot(t, e.t_h, "observation", obs, W4, P));
      continue;
    }
    CorrectionRecord rec;
    rec.number = e.number;
    rec.t = e.t;
    rec.t_h = e.t_h;
    try {
      rec.G = law.Gain(e.t);
      rec.psi_star = law.ArrivalInverse(e.t);
    } catch (const models::GuidanceSingularity& err) {
      throw NumericalError(fmt::format("{} ({}, {}) at t = {:.4f} h: {}", EventName(e), setup.label,
                                       law.id(), e.t_h, err.what()));
    }
    rec.W_before = {e.t, setup.frame, W};
    rec.W_c4_before = {e.t, setup.frame, W4};
    rec.P_before = {e.t, setup.frame, P};
    try {
      rec.commanded = CorrectionCovariance(W, P, rec.G, Matrix3d::Zero());
      rec.S = setup.mechanization_errors
                  ? models::MechanizationCovariance(rec.commanded, setup.mechanization)
                  : Matrix3d::Zero();
    } catch (const std::exception& err) {  // e.g. a non-finite W or P: name the event (engine.h)
      throw NumericalError(where(e, "correction statistics") + ": " + err.what());
    }
    rec.C = rec.commanded + rec.S;
    rec.rms_kms = std::sqrt(rec.C.trace());
    if (previous_S) {
      rec.previous_term = PreviousCorrectionTerm(rec.G, table.Phi(e.t, previous_t), *previous_S);
    }
    if (rec.psi_star) {
      rec.zeta_cov = (*rec.psi_star) * W * rec.psi_star->transpose();
      out.zeta_total += *rec.zeta_cov;
    }
    const CorrectionInputs in{rec.G, rec.S, setup.S_M};
    Matrix6d P4 = P;
    ApplyCorrection(in, setup.w_update, &W, &P);
    ApplyCorrection(in, WUpdate::kC4, &W4, &P4);
    rec.W_after = {e.t, setup.frame, W};
    rec.W_c4_after = {e.t, setup.frame, W4};
    rec.P_after = {e.t, setup.frame, P};
    Check(W, where(e, "W"), &out.psd_warnings);
    Check(W4, where(e, "W (C4)"), &out.psd_warnings);
    Check(P, where(e, "P"), &out.psd_warnings);
    if (!std::isfinite(rec.rms_kms)) {
      throw NumericalError(where(e, "NaN in the RMS correction"));
    }
    previous_S = rec.S;
    previous_t = e.t;
    out.corrections.push_back(rec);
    out.history.push_back(Snapshot(t, e.t_h, "correction", obs, W4, P));
  }
  const Matrix6d phi = table.Phi(setup.t_end, t);
  PropagateCovariance(phi, &W);
  PropagateCovariance(phi, &W4);
  PropagateCovariance(phi, &P);
  out.W_end = {setup.t_end, setup.frame, W};
  out.W_c4_end = {setup.t_end, setup.frame, W4};
  out.P_end = {setup.t_end, setup.frame, P};
  out.history.push_back(Snapshot(setup.t_end, hours(setup.t_end), "end", obs, W4, P));
  return out;
}

}  // namespace lincov
