#include "lincov/mars_approach/mars_approach_monte_carlo.h"

#include <cmath>
#include <cstdint>

#include "lincov/sampling/parallel_for.h"
#include "lincov/sampling/sample_stream.h"

namespace lincov {
namespace c = constants;
using mars::kMpsPerKms;

Vector3d MidcourseErrorSample(const MarsApproachConfig& cfg, int p, int k, const Vector3d& along,
                              const Vector3d& across, const Vector3d& normal) {
  SampleStream stream(cfg.seed, static_cast<std::uint64_t>(k), static_cast<std::uint32_t>(p));
  const double e = stream.Normal() * cfg.dv_sigma_mps / kMpsPerKms;
  const double ei = stream.Normal() * cfg.pointing_in_plane_sigma_deg * c::kDegToRad;
  const double eo = stream.Normal() * cfg.pointing_out_of_plane_sigma_deg * c::kDegToRad;
  const Vector3d u =
      std::cos(eo) * (std::cos(ei) * along + std::sin(ei) * across) + std::sin(eo) * normal;
  return e * u;
}

namespace mars {

ApproachMonteCarlo RunApproachMonteCarlo(const ApproachSetup& s, const RunContext& context) {
  const int n = s.cfg.samples;
  ApproachMonteCarlo mc(2, std::vector<std::vector<Vector6d>>(n));
  // Error frame per pattern: along (d), across (p), normal (h_hat).
  Vector3d along[2], across[2];
  const Vector3d v_hat = s.x_frame.tail<3>().normalized();
  const Vector3d h_hat = s.x_frame.head<3>().cross(s.x_frame.tail<3>()).normalized();
  const Vector3d n_hat = v_hat.cross(h_hat);
  for (int pi = 0; pi < 2; ++pi) {
    along[pi] = kPatterns[pi] == MidcoursePattern::kAlongV ? v_hat : n_hat;
    across[pi] = kPatterns[pi] == MidcoursePattern::kAlongV ? n_hat : v_hat;
  }
  StageProgress progress(context, "Mars approach Monte Carlo", 2 * n);
  ParallelFor(2 * n, context.threads, [&](int i) {
    CheckCancel(context.cancel);
    const int pi = i / n, k = i % n;
    Vector6d x = s.x_mc;
    x.tail<3>() += MidcourseErrorSample(s.cfg, pi, k, along[pi], across[pi], h_hat);
    double t = s.t_mc;
    std::vector<Vector6d>& states = mc[pi][k];
    for (double tb : s.eval) {
      x = s.Flow(t, x, tb);
      t = tb;
      states.push_back(x);
    }
    progress.Tick();
  });
  return mc;
}

}  // namespace mars
}  // namespace lincov
