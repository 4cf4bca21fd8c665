#pragma once
// Whole-flight Monte Carlo of the circumlunar procedures (seed 000 sec. 8: the seed ran five
// samples per procedure; we run many), with the nonlinear laws g(t, x_hat) themselves:
//   * sample i draws, from its own stream (seed, i): dx0 ~ N(0, W0), e0 ~ N(0, P0) at TLI; per
//     sighting a sextant error ~ N(0, sigma^2); per correction the execution error
//     eps = s_m n dv + s_a (theta x dv) (n ~ N(0,1), theta ~ N(0, I3)) and the measurement error
//     nu of the same form with the measurement fractions. The draws come in the same order for
//     every procedure, so sample i of each procedure sees the same errors (the seed: "the
//     random numbers used for each set of runs are the same").
//   * the actual state and the estimate are propagated with the full dynamics; the onboard
//     filter is an extended Kalman filter: residual z - theta(x_hat) and H at x_hat, P carried
//     by the STM along the estimate itself (not the nominal's: a sample's flyby differs from the
//     nominal by tens of km at perilune, and a P carried by the nominal's STM through it was
//     measured to leave the filter 10x overconfident and diverging on the return leg); the
//     estimate is advanced by the measured correction dv + eps + nu, P grows by its covariance.
//   * terminal conditions at indicated perigee: the estimate's first r.v = 0 after the last
//     sighting; the actual state then (TerminalConditions).
// A sample that fails (no perilune or perigee found, the law's conic undefined, a trajectory
// through a body) is counted and left out of the statistics, with the first failure's message;
// a failed sample's actual trajectory is then scanned for an impact on the Moon or the Earth,
// counted separately.
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "lincov/circumlunar/circumlunar_analysis.h"
#include "lincov/scenario/scenario.h"

namespace lincov {

struct CircumlunarSample {
  bool ok{true};
  std::string failure;
  /// On failure, if the actual trajectory hits the Moon or the Earth's surface (in vacuum)
  /// within a day: what and when (e.g. "impacts the Moon at 64.12 h after TLI"); else empty.
  std::string impact;
  std::array<double, kCircumlunarPoints> dv_mph{};      ///< commanded |dv| at each point
  std::array<bool, kCircumlunarPoints> position_law{};  ///< the law used was position guidance
  TerminalVector terminal{TerminalVector::Zero()};
  /// [x - x_nom; x_hat - x] (12x1, km, km/s, GCRS) at the last sighting: a sample of the
  /// linear analysis' z there, to check its Sigma against.
  Eigen::Matrix<double, 12, 1> z_last{Eigen::Matrix<double, 12, 1>::Zero()};
};

/// Sample i of procedure id (see the file comment).
CircumlunarSample FlyCircumlunarSample(const CircumlunarScenario& s, const std::string& id,
                                       const InitialCovariances& ic,
                                       const std::vector<Sighting>& plan,
                                       const CircumlunarLinear& nominal, std::uint64_t seed,
                                       std::uint64_t i);

/// RMS with its 95 % interval (RmsStatistics of lincov/sampling/statistics.h) and the mean.
struct SampleStatistic {
  double rms{0.0}, lo{0.0}, hi{0.0}, mean{0.0};
};

struct CircumlunarMonteCarlo {
  std::string id;
  int samples{0};
  int failed{0};
  int impacts{0};  ///< failed samples whose actual trajectory hit a body (see impact)
  std::string first_failure;
  std::array<SampleStatistic, kCircumlunarPoints> dv_mph{};
  SampleStatistic total_mph;   ///< of the per-sample total sum_k |dv_k|
  double sum_of_rms_mph{0.0};  ///< sum_k RMS_k: comparable with the linear total
  std::array<SampleStatistic, kTerminalQuantities> terminal{};
  int point3_position{0};  ///< samples whose point-3 law was position guidance
};

/// `samples` samples (>= 2) on context.threads workers (<= 0: all); the result does not depend
/// on threads. Each sample first checks context.cancel (a set flag skips the rest; then
/// @throws Interrupted); context.progress is called after each sample from the worker thread
/// (stage "circumlunar Monte Carlo, procedure ID"), and context.progress_bar draws a bar on
/// stderr when it is a terminal.
CircumlunarMonteCarlo RunCircumlunarMonteCarlo(const CircumlunarScenario& s, const std::string& id,
                                               const InitialCovariances& ic,
                                               const std::vector<Sighting>& plan,
                                               const CircumlunarLinear& nominal, int samples,
                                               std::uint64_t seed, const RunContext& context);

}  // namespace lincov
