#include "lincov/lunar_return/conditioning.h"

#include <fmt/format.h>

#include <Eigen/SVD>
#include <algorithm>
#include <cmath>

#include "lincov/engine/schedule.h"
#include "models/constants.h"
#include "models/guidance.h"

namespace lincov {
namespace c = lincov::constants;

std::vector<CorrectionConditioning> ComputeConditioning(const LunarReturnScenario& s) {
  std::vector<CorrectionConditioning> rows;
  const Vector3d anti_site = -s.reference.landing_site_unit_gcrs.normalized();
  int number = 0;
  for (const Event& e : s.events) {
    if (e.kind != EventKind::kCorrection) continue;
    CorrectionConditioning row;
    row.number = ++number;
    row.t_h = s.HoursAfterTei(e.t);
    const Vector3d r = s.table->State(e.t).head<3>().normalized();
    // atan2 of |cross| and dot: accurate near 0 and 180 deg, where acos is not.
    row.anti_site_angle_deg =
        std::atan2(r.cross(anti_site).norm(), r.dot(anti_site)) * c::kRadToDeg;
    const Matrix64d psi = s.table->Phi(e.t, s.t_perigee()) * s.psi_p;  // (A20)
    Matrix3d psi1 = psi.topLeftCorner<3, 3>();                         // (A21)
    psi1.col(2) /= c::kEarthRotationRate;                              // km/s -> km/rad
    // Dynamic-size SVD: the fixed 3x3 one trips GCC's -Wmaybe-uninitialized inside Eigen.
    const Eigen::JacobiSVD<Eigen::MatrixXd> svd{Eigen::MatrixXd(psi1)};
    row.psi1_singular_values_km_per_rad = svd.singularValues();
    row.psi1_condition_number = svd.singularValues()(0) / svd.singularValues()(2);
    row.flagged = row.anti_site_angle_deg < kAntiSiteFlagDeg;
    rows.push_back(row);
  }
  return rows;
}

std::string ConditioningNote(const std::vector<CorrectionConditioning>& rows) {
  std::string flagged;
  for (const CorrectionConditioning& r : rows) {
    if (!r.flagged) continue;
    flagged +=
        fmt::format("{}{} ({:.2f}°)", flagged.empty() ? "" : ", ", r.number, r.anti_site_angle_deg);
  }
  const std::string meaning = fmt::format(
      "A flagged correction (vehicle within {:g}° of the anti-site axis −u_L) is one where "
      "rotating the return plane about the site cannot move the vehicle, so the fixed-landing-"
      "site family has lost its azimuth freedom there: its correction approaches the fixed-time-"
      "of-arrival one and the FLS savings, and the landing-time adjustment, of the seed do not "
      "apply to this reference geometry.",
      kAntiSiteFlagDeg);
  if (flagged.empty()) return meaning + " No correction of this reference is flagged.";
  return meaning + " Flagged here: correction " + flagged + ".";
}

}  // namespace lincov
