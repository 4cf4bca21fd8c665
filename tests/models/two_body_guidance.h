#pragma once
// Two-body guidance dynamics for the conic-law tests: Kepler propagation about one body at the
// origin (the Moon's state is zero when mu is the Moon's) and an event finder by sampling
// (600 s) and bisection (80 halvings: 5e-22 s, i.e. to rounding) — independent of the numerical
// propagator the flight uses.
#include <functional>
#include <optional>

#include "models/circumlunar_guidance.h"
#include "models/kepler.h"
#include "transition/lambert.h"

namespace lincov::models::testing {

inline GuidanceDynamics TwoBody(double mu) {
  GuidanceDynamics d;
  d.propagate = [mu](double t0, const Vector6d& x0, double t1) {
    return PropagateKepler(x0, t1 - t0, mu);
  };
  d.find_event =
      [mu](double t0, const Vector6d& x0, double t_max,
           const std::function<double(double, const Vector6d&)>& g) -> std::optional<TimedState> {
    constexpr double kSampleS = 600.0;
    double a = t0, ga = g(t0, x0);
    for (double b = t0 + kSampleS; b <= t_max; b += kSampleS) {
      const double gb = g(b, PropagateKepler(x0, b - t0, mu));
      if ((ga <= 0.0) != (gb <= 0.0)) {
        double lo = a, hi = b;
        for (int i = 0; i < 80; ++i) {
          const double m = 0.5 * (lo + hi);
          const double gm = g(m, PropagateKepler(x0, m - t0, mu));
          if ((ga <= 0.0) != (gm <= 0.0))
            hi = m;
          else
            lo = m;
        }
        const double t = 0.5 * (lo + hi);
        return TimedState{t, PropagateKepler(x0, t - t0, mu)};
      }
      a = b;
      ga = gb;
    }
    return std::nullopt;
  };
  d.moon = [](double) { return BodyState{Vector3d::Zero(), Vector3d::Zero()}; };
  d.lambert_v1 = [](const Vector3d& r1, const Vector3d& r2, double tof, double m,
                    const Vector3d& n) { return transition::SolveLambert(r1, r2, tof, m, n).v1; };
  return d;
}

}  // namespace lincov::models::testing
