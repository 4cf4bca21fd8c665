#pragma once
// Interpolation of a sampled trajectory (states at strictly increasing times), as a CCSDS OEM
// declares it (INTERPOLATION = LAGRANGE | HERMITE, INTERPOLATION_DEGREE = d; 502.0 table 5-3):
//   Lagrange, degree d: position and velocity each by the polynomial of degree d through the
//     d + 1 samples nearest t (the window centred on t, shifted inwards at the ends);
//   Hermite, degree d:  position by the polynomial of degree 2n - 1 matching positions and
//     velocities at the n = ceil((d + 1) / 2) samples nearest t, velocity its derivative
//     (the convention of Orekit's OEM reader: d + 1 conditions, two per sample).
// Both reproduce a polynomial of their degree exactly (the tests' oracle) and return the sample
// itself at a sample time. Times in s, states [r; v] in km, km/s.
#include <optional>
#include <string>
#include <vector>

#include "models/types.h"

namespace lincov::transition {

enum class InterpolationMethod { kLagrange, kHermite };

/// Samples needed by `method` at `degree`: d + 1 (Lagrange) or ceil((d + 1) / 2) (Hermite).
int SamplesNeeded(InterpolationMethod method, int degree);

class StateInterpolator {
 public:
  /// Throws std::invalid_argument if times are not strictly increasing, sizes differ, degree < 1,
  /// or there are fewer samples than SamplesNeeded(method, degree).
  StateInterpolator(std::vector<double> times, std::vector<Vector6d> states,
                    InterpolationMethod method, int degree);

  /// The interpolated state at t in [front, back] (std::out_of_range outside).
  Vector6d State(double t) const;

  const std::vector<double>& times() const { return times_; }
  const std::vector<Vector6d>& states() const { return states_; }
  double front() const { return times_.front(); }
  double back() const { return times_.back(); }

 private:
  std::vector<double> times_;
  std::vector<Vector6d> states_;
  InterpolationMethod method_;
  int degree_;
};

/// The first inbound crossing of |r| = entry_radius_km by the interpolated states: the first
/// sample within kEntryRadiusToleranceKm of it or below, refined between it and the sample before
/// by bisection to 1e-9 s. nullopt if no sample reaches it, the first sample does, or the crossing
/// is outbound (r . v >= 0 there).
std::optional<double> FindEntry(const StateInterpolator& states, double entry_radius_km);

/// A sample this close to the entry radius (km) is the entry itself (a file written with a state
/// at entry holds it to 16 digits: ~1e-12 km at 6500 km; 1e-6 km = 1 mm is far above that and far
/// below any length the analysis resolves).
inline constexpr double kEntryRadiusToleranceKm = 1e-6;

}  // namespace lincov::transition
