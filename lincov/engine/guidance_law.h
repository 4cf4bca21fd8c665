#pragma once
// Guidance laws as the engine sees them: a gain G(t) (3x6, v_d = G x, km/s per [km; km/s]) at
// each correction time, and for laws that adjust arrival parameters the generalized inverse
// psi*(t) (4x6) of seed 001 App. E. The lunar return's two laws (models/guidance.h) read the
// reference's STMs from one shared StmTable.
#include <optional>
#include <string>

#include "models/guidance.h"
#include "models/types.h"
#include "transition/stm_table.h"

namespace lincov {

class GuidanceLaw {
 public:
  virtual ~GuidanceLaw() = default;
  /// "fta" or "fls": the results key.
  virtual std::string id() const = 0;
  /// G at correction time t (a node of the STM table). Throws models::GuidanceSingularity.
  virtual Matrix36d Gain(double t) const = 0;
  /// psi*(t) if the law adjusts arrival parameters (FLS), else nullopt.
  virtual std::optional<Matrix46d> ArrivalInverse(double /*t*/) const { return std::nullopt; }
};

/// Fixed time of arrival: G = [-Phi2^-1 Phi1, -I] with Phi = Phi(t_p, t) (seed 001 (C6)).
class FixedTimeOfArrival final : public GuidanceLaw {
 public:
  FixedTimeOfArrival(const transition::StmTable& table, double t_perigee)
      : table_(table), t_p_(t_perigee) {}
  std::string id() const override { return "fta"; }
  Matrix36d Gain(double t) const override { return models::FtaGain(table_.Phi(t_p_, t)); }

 private:
  const transition::StmTable& table_;
  double t_p_;
};

/// Fixed landing site: G = (I - u u^T)[M -I] from psi = Phi(t, t_p) psi_p (seed 001 (3), App. A).
class FixedLandingSite final : public GuidanceLaw {
 public:
  FixedLandingSite(const transition::StmTable& table, double t_perigee, const Matrix64d& psi_p)
      : table_(table), t_p_(t_perigee), psi_p_(psi_p) {}
  std::string id() const override { return "fls"; }
  Matrix36d Gain(double t) const override { return At(t).G; }
  std::optional<Matrix46d> ArrivalInverse(double t) const override { return At(t).psi_star; }
  models::FlsGuidance At(double t) const {
    return models::ComputeFlsGuidance(table_.Phi(t, t_p_), psi_p_);
  }
  const Matrix64d& psi_p() const { return psi_p_; }

 private:
  const transition::StmTable& table_;
  double t_p_;
  Matrix64d psi_p_;
};

}  // namespace lincov
