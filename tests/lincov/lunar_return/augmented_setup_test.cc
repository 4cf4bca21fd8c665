#include "lincov/lunar_return/augmented_setup.h"

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <string>

#include "lincov/lunar_return/lunar_return_run.h"
#include "models/constants.h"
#include "tests/lincov/lunar_return/scenario_fixture.h"
#include "tests/test_util.h"

namespace lincov {
namespace {

using lincov::testing::CompareMatrices;
using lincov::testing::ShippedScenario;
using lincov::testing::Tolerance;
namespace c = lincov::constants;

const CaseConfig& Case1b() {
  for (const CaseConfig& cs : ShippedScenario().config.cases) {
    if (cs.id == "1b") return cs;
  }
  throw std::runtime_error("no case 1b");
}

ErrorStateConfig Bias(const std::string& name, std::vector<std::string> quantities,
                      bool per_instrument, double sigma_arcsec, FilterTreatment treatment) {
  ErrorStateConfig e;
  e.name = name;
  e.type = ErrorStateType::kMeasurementBias;
  e.measurements = std::move(quantities);
  e.per_instrument = per_instrument;
  e.sigma = sigma_arcsec * c::kArcsecToRad;
  e.sigma_design = e.sigma;
  e.treatment = treatment;
  e.unit = "arcsec";
  return e;
}

ErrorStateConfig Parameter(const std::string& name, ConsiderParameter p, double sigma) {
  ErrorStateConfig e;
  e.name = name;
  e.type = ErrorStateType::kConsiderParameter;
  e.parameter = p;
  e.sigma = sigma;
  e.sigma_design = sigma;
  e.treatment = FilterTreatment::kConsidered;
  return e;
}

// Ten error states and a white acceleration, every kind the lunar return takes:
//   p0, p1  angle bias (subtense), (declination): Gauss-Markov 5", tau 2 h, estimated
//   p2      sextant bias on right ascension and declination: constant 3", ignored
//   p3      GM of the Earth (1 km^3/s^2), p4 GM of the Moon (0.1 km^3/s^2)
//   p5-p7   Moon position (2 km per axis)
//   p8-p10  Gauss-Markov acceleration 1e-12 km/s^2, tau 6 h, estimated, filter sigma 2e-12
//   (none)  white acceleration PSD 1e-14 km^2/s^3, the filter's 4e-14
AugmentationConfig TenStates() {
  AugmentationConfig a;
  ErrorStateConfig angle =
      Bias("angle bias", {"subtense", "declination"}, false, 5.0, FilterTreatment::kEstimated);
  angle.process = ErrorProcess::kGaussMarkov;
  angle.tau_s = 2.0 * c::kSecondsPerHour;
  a.error_states.push_back(angle);
  a.error_states.push_back(Bias("sextant bias", {"right_ascension", "declination"}, true, 3.0,
                                FilterTreatment::kIgnored));
  a.error_states.push_back(Parameter("GM of the Earth", ConsiderParameter::kGmEarth, 1.0));
  a.error_states.push_back(Parameter("GM of the Moon", ConsiderParameter::kGmMoon, 0.1));
  a.error_states.push_back(Parameter("Moon position", ConsiderParameter::kMoonPosition, 2.0));
  ErrorStateConfig gm_acc;
  gm_acc.name = "outgassing";
  gm_acc.type = ErrorStateType::kAcceleration;
  gm_acc.process = ErrorProcess::kGaussMarkov;
  gm_acc.sigma = 1e-12;
  gm_acc.sigma_design = 2e-12;
  gm_acc.tau_s = 6.0 * c::kSecondsPerHour;
  gm_acc.treatment = FilterTreatment::kEstimated;
  a.error_states.push_back(gm_acc);
  ErrorStateConfig white;
  white.name = "unmodeled acceleration";
  white.type = ErrorStateType::kAcceleration;
  white.process = ErrorProcess::kWhite;
  white.psd = 1e-14;
  white.psd_design = 4e-14;
  white.treatment = FilterTreatment::kConsidered;
  a.error_states.push_back(white);
  a.filter.observation_sigma_scale = 0.5;
  a.filter.initial_sigma_scale = 2.0;
  return a;
}

const LunarAugmentedTransition& TenStateTransition() {
  static const std::unique_ptr<const LunarAugmentedTransition> t =
      BuildLunarAugmentedTransition(ShippedScenario(), TenStates());
  return *t;
}

// With no error states and the truth's design, the setup is the 6-state engine's
// (MakeEngineSetup): the same events, times, H, Q, W0 = P0, mechanization, S_M, label, and the
// transition's Phi between adjacent nodes is the StmTable's segment bit for bit (the same matrix
// copied; 6-state results must not move). A setup that drops an event, scales R or P0 when the
// scales are 1, or uses another W0 fails.
TEST(AugmentedSetup, WithoutErrorStatesIsTheEngineSetup) {
  const LunarReturnScenario& sc = ShippedScenario();
  const AugmentationConfig none;
  const auto tr = BuildLunarAugmentedTransition(sc, none);
  ASSERT_EQ(tr->size(), 6);
  EXPECT_TRUE(tr->ProcessNoiseSources().empty());
  EXPECT_EQ(tr->dynamics().steps(), 0);  // nothing integrated: the table's segments
  const AugmentedSetup a = BuildAugmentedSetup(sc, Case1b(), WUpdate::kC5, none, *tr);
  const EngineSetup e = MakeEngineSetup(sc, Case1b(), WUpdate::kC5);
  EXPECT_EQ(a.model.size(), 6);
  EXPECT_TRUE(a.model.error_states.empty());
  EXPECT_EQ(a.transition, tr.get());
  ASSERT_EQ(a.events.size(), e.events.size());
  for (std::size_t k = 0; k < a.events.size(); ++k) {
    EXPECT_EQ(a.events[k].t, e.events[k].t);
    EXPECT_EQ(a.events[k].kind, e.events[k].kind);
  }
  EXPECT_EQ(a.t_start, e.t_start);
  EXPECT_EQ(a.t_end, e.t_end);
  EXPECT_EQ(a.mechanization_errors, e.mechanization_errors);
  EXPECT_EQ(a.S_M, e.S_M);
  EXPECT_EQ(a.w_update, e.w_update);
  EXPECT_EQ(a.label, e.label);
  EXPECT_EQ(a.frame, e.frame);
  ASSERT_EQ(a.observations.size(), e.measurements.size());
  for (std::size_t k = 0; k < a.observations.size(); ++k) {
    EXPECT_TRUE(a.observations[k].H == Eigen::MatrixXd(e.measurements[k].H)) << k;
    EXPECT_TRUE(a.observations[k].R_true == Eigen::MatrixXd(e.measurements[k].Q)) << k;
    EXPECT_TRUE(a.observations[k].R_design == Eigen::MatrixXd(e.measurements[k].Q)) << k;
  }
  ASSERT_EQ(a.model.initial.size(), 1u);
  EXPECT_EQ(a.model.initial[0].name, "injection");
  EXPECT_TRUE(a.model.InitialCovariance() == Eigen::MatrixXd(e.W0));
  EXPECT_TRUE(a.model.P0_design == Eigen::MatrixXd(e.P0));
  const std::vector<double>& t = sc.table->times();
  for (std::size_t k = 0; k + 1 < t.size(); ++k) {
    EXPECT_TRUE(tr->Phi(t[k + 1], t[k]) == Eigen::MatrixXd(sc.table->Segment(k))) << k;
  }
}

// The ten-state layout: names, units, budget sources, the filter's states, P0's, H's columns
// (1 on the biased angle's row; dz/dr_M = -H_r only when the Moon is observed), R's scaling and
// the process noise's truth and design intensities. Each expectation is exact (a layout or a
// copy) but the Moon columns' (-H_r exactly) and the Q scaling (a product: 1 ulp).
TEST(AugmentedSetup, TenStatesLayout) {
  const LunarReturnScenario& sc = ShippedScenario();
  const AugmentationConfig aug = TenStates();
  const LunarAugmentedTransition& tr = TenStateTransition();
  ASSERT_EQ(tr.size(), 17);
  const AugmentedSetup s = BuildAugmentedSetup(sc, Case1b(), WUpdate::kC4, aug, tr);
  const AugmentedModel& m = s.model;
  ASSERT_EQ(m.size(), 17);
  const std::vector<std::string> names = {"angle bias (subtense)", "angle bias (declination)",
                                          "sextant bias",          "GM of the Earth",
                                          "GM of the Moon",        "Moon position x",
                                          "Moon position y",       "Moon position z",
                                          "outgassing x",          "outgassing y",
                                          "outgassing z"};
  const std::vector<std::string> units = {"rad", "rad", "rad",    "km^3/s^2", "km^3/s^2", "km",
                                          "km",  "km",  "km/s^2", "km/s^2",   "km/s^2"};
  for (std::size_t i = 0; i < names.size(); ++i) {
    EXPECT_EQ(m.error_states[i].name, names[i]);
    EXPECT_EQ(m.error_states[i].unit, units[i]);
  }
  EXPECT_EQ(m.error_states[0].source, "angle bias");
  EXPECT_EQ(m.error_states[7].source, "Moon position");
  EXPECT_EQ(m.error_states[2].treatment, FilterTreatment::kIgnored);
  // The filter: everything but the ignored sextant bias (state 8 of X).
  const std::vector<int> f = m.FilterStates();
  ASSERT_EQ(f.size(), 16u);
  EXPECT_EQ(std::count(f.begin(), f.end(), 8), 0);
  ASSERT_EQ(m.P0_design.rows(), 16);
  const Matrix6d w0 = sc.InjectionCovariance(Case1b());
  EXPECT_TRUE(m.P0_design.topLeftCorner(6, 6) == Eigen::MatrixXd(4.0 * w0));
  EXPECT_EQ(m.P0_design(6, 6), (5.0 * c::kArcsecToRad) * (5.0 * c::kArcsecToRad));
  EXPECT_EQ(m.P0_design(8, 8), 1.0);              // GM of the Earth (X index 9)
  EXPECT_EQ(m.P0_design(15, 15), 2e-12 * 2e-12);  // outgassing z, the filter's sigma
  // Truth initial covariance by source: injection, then one per entry with states.
  std::vector<std::string> sources;
  for (const InitialCovarianceSource& i : m.initial) sources.push_back(i.name);
  EXPECT_EQ(sources,
            (std::vector<std::string>{"injection", "angle bias", "sextant bias", "GM of the Earth",
                                      "GM of the Moon", "Moon position", "outgassing"}));
  const Eigen::MatrixXd p0 = m.InitialCovariance();
  EXPECT_EQ(p0(8, 8), (3.0 * c::kArcsecToRad) * (3.0 * c::kArcsecToRad));
  EXPECT_EQ(p0(10, 10), 0.1 * 0.1);
  EXPECT_EQ(p0(16, 16), 1e-12 * 1e-12);
  EXPECT_TRUE(p0.topLeftCorner(6, 6) == Eigen::MatrixXd(w0));
  EXPECT_TRUE(
      Eigen::MatrixXd(p0 - Eigen::MatrixXd(p0.diagonal().asDiagonal())).bottomRows(11).isZero(0.0));
  // Observations.
  int moon = 0, earth = 0;
  for (std::size_t k = 0; k < s.observations.size(); ++k) {
    const AugmentedObservation& o = s.observations[k];
    ASSERT_EQ(o.H.rows(), 3);
    ASSERT_EQ(o.H.cols(), 17);
    EXPECT_TRUE(o.H.leftCols(6) == Eigen::MatrixXd(sc.measurements[k].H));
    EXPECT_EQ(o.H.col(6), Eigen::Vector3d(1, 0, 0));
    EXPECT_EQ(o.H.col(7), Eigen::Vector3d(0, 0, 1));
    EXPECT_EQ(o.H.col(8), Eigen::Vector3d(0, 1, 1));
    EXPECT_TRUE(o.H.middleCols(9, 2).isZero(0.0));  // GM: through the dynamics only
    EXPECT_TRUE(o.H.rightCols(3).isZero(0.0));      // accelerations: the dynamics only
    if (sc.observed_bodies[k] == models::BodyChoice::kMoon) {
      ++moon;
      EXPECT_TRUE(o.H.middleCols(11, 3) == Eigen::MatrixXd(-sc.measurements[k].H.leftCols(3)));
    } else {
      ++earth;
      EXPECT_TRUE(o.H.middleCols(11, 3).isZero(0.0));
    }
    EXPECT_TRUE(o.R_true == Eigen::MatrixXd(sc.measurements[k].Q));
    EXPECT_TRUE(o.R_design == Eigen::MatrixXd(0.25 * sc.measurements[k].Q));
  }
  EXPECT_GT(moon, 0);  // the default schedule sees both bodies ("larger")
  EXPECT_GT(earth, 0);
  // Process noise: the Gauss-Markov bias, the Gauss-Markov acceleration, the white acceleration.
  EXPECT_EQ(tr.ProcessNoiseSources(),
            (std::vector<std::string>{"angle bias", "outgassing", "unmodeled acceleration"}));
  const double t1 = s.events[0].t, t2 = s.events[1].t;
  const double bias = 5.0 * c::kArcsecToRad;
  const double truth[] = {bias * bias, 1e-12 * 1e-12, 1e-14};
  const double design[] = {bias * bias, 2e-12 * 2e-12, 4e-14};
  for (int src = 0; src < 3; ++src) {
    const Eigen::MatrixXd unit = tr.dynamics().UnitProcessNoise(src, t2, t1);
    EXPECT_TRUE(
        CompareMatrices(tr.ProcessNoise(src, t2, t1, ModelValues::kTruth), truth[src] * unit, 0.0));
    EXPECT_TRUE(CompareMatrices(tr.ProcessNoise(src, t2, t1, ModelValues::kDesign),
                                design[src] * unit, 0.0));
  }
  // The Gauss-Markov bias's noise reaches only its own states; the accelerations' reach x.
  const Eigen::MatrixXd qb = tr.ProcessNoise(0, t2, t1, ModelValues::kTruth);
  EXPECT_GT(qb(6, 6), 0.0);
  EXPECT_EQ(qb.cwiseAbs().sum(), qb(6, 6) + qb(7, 7));
  EXPECT_GT(tr.ProcessNoise(1, t2, t1, ModelValues::kTruth)(0, 0), 0.0);
  // The trajectory block of every segment is the table's, bit for bit, with ten error states too.
  const std::vector<double>& nodes = sc.table->times();
  for (std::size_t k = 0; k + 1 < nodes.size(); ++k) {
    EXPECT_TRUE(tr.Phi(nodes[k + 1], nodes[k]).topLeftCorner(6, 6) ==
                Eigen::MatrixXd(sc.table->Segment(k)))
        << k;
  }
  // A transition of another size is refused.
  const auto six = BuildLunarAugmentedTransition(sc, AugmentationConfig{});
  EXPECT_THROW(BuildAugmentedSetup(sc, Case1b(), WUpdate::kC4, aug, *six), std::invalid_argument);
  // So is one of the same size from other error states (the accelerations' tau changed).
  AugmentationConfig other = aug;
  other.error_states[5].tau_s *= 2.0;
  const auto wrong = BuildLunarAugmentedTransition(sc, other);
  ASSERT_EQ(wrong->size(), tr.size());
  EXPECT_THROW(BuildAugmentedSetup(sc, Case1b(), WUpdate::kC4, aug, *wrong), std::invalid_argument);
}

// On the shipped reference, TEI to entry (57 h, 38 products of segments, the lunar departure
// included): the GM columns of Phi(t_entry, t_TEI) against central differences of the scenario's
// own propagation with the Earth's or the Moon's GM moved by +-h. The Moon's GM: the departure
// makes the response curved (the central difference's h^2 error at h = 0.1 km^3/s^2 is 6e-6 of
// the position column and 2e-5 of the velocity one, measured), so Richardson's (4 D(h/2) - D(h))/3
// at h = 0.2 removes it; what stays is the adaptive integrator's jitter (~1e-6 relative at these
// steps; measured agreement 1.5e-6, D(0.02) scatters 7e-6 about it). 1e-5 relative per block
// (position, velocity rows) covers that; a dropped segment, a wrong product order or a sign
// error in da/dmu is O(1).
TEST(AugmentedSetup, LunarGmSensitivitiesMatchRePropagation) {
  const LunarReturnScenario& sc = ShippedScenario();
  const LunarAugmentedTransition& tr = TenStateTransition();
  const double t0 = sc.t_tei(), t1 = sc.reference.entry_time;
  const Vector6d x0 = sc.table->State(t0);
  const transition::Propagator& prop = *sc.dynamics.propagator;
  const models::PointMassGravity& g = prop.gravity();
  const auto propagate = [&](double d_earth, double d_moon) -> Vector6d {
    std::vector<models::ThirdBody> bodies = g.third_bodies();
    for (models::ThirdBody& b : bodies) {
      if (b.body == models::Body::kMoon) b.gm += d_moon;
    }
    const transition::Propagator p(
        models::PointMassGravity(g.gm_central() + d_earth, bodies, sc.dynamics.ephemeris),
        prop.options());
    return p.Propagate(t0, x0, t1);
  };
  const Eigen::MatrixXd phi = tr.Phi(t1, t0);
  const double h_earth = 2.0, h_moon = 0.2;  // km^3/s^2: 5e-6 and 4e-5 of each GM
  const Vector6d fd_earth = (propagate(h_earth, 0) - propagate(-h_earth, 0)) / (2 * h_earth);
  const auto central_moon = [&](double h) -> Vector6d {
    return (propagate(0, h) - propagate(0, -h)) / (2 * h);
  };
  const Vector6d fd_moon = (4.0 * central_moon(0.5 * h_moon) - central_moon(h_moon)) / 3.0;
  const Vector6d col_earth = phi.block(0, 9, 6, 1), col_moon = phi.block(0, 10, 6, 1);
  std::printf("d x(entry)/d GM_E: %s\nfinite differences: %s\n",
              fmt::format("{}", fmt::join(col_earth, " ")).c_str(),
              fmt::format("{}", fmt::join(fd_earth, " ")).c_str());
  std::printf("d x(entry)/d GM_M: %s\nfinite differences: %s\n",
              fmt::format("{}", fmt::join(col_moon, " ")).c_str(),
              fmt::format("{}", fmt::join(fd_moon, " ")).c_str());
  for (int rows = 0; rows < 6; rows += 3) {
    EXPECT_TRUE(CompareMatrices(col_earth.segment<3>(rows), fd_earth.segment<3>(rows), 1e-5,
                                Tolerance::kRelative))
        << rows;
    EXPECT_TRUE(CompareMatrices(col_moon.segment<3>(rows), fd_moon.segment<3>(rows), 1e-5,
                                Tolerance::kRelative))
        << rows;
  }
}

// Bad input names its key: each refusal carries "error_states[i].KEY" or "filter.KEY".
TEST(AugmentedSetup, RefusesWhatTheLunarReturnCannotModel) {
  const LunarReturnScenario& sc = ShippedScenario();
  const auto expect_refusal = [&](const AugmentationConfig& a, const std::string& key) {
    try {
      CheckLunarAugmentation(sc, a);
      ADD_FAILURE() << "accepted; expected a refusal naming " << key;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(key), std::string::npos) << e.what();
    }
  };
  const ErrorStateConfig ok =
      Bias("angle bias", {"subtense"}, false, 5.0, FilterTreatment::kConsidered);
  AugmentationConfig a;
  a.error_states = {ok, Bias("range bias", {"range"}, false, 5.0, FilterTreatment::kConsidered)};
  expect_refusal(a, "error_states[1].measurements");
  a.error_states = {Bias("b", {}, false, 5.0, FilterTreatment::kConsidered)};
  expect_refusal(a, "error_states[0].measurements");
  a.error_states = {
      Bias("b", {"declination", "declination"}, true, 5.0, FilterTreatment::kConsidered)};
  expect_refusal(a, "error_states[0].measurements");
  a.error_states = {ok, ok};
  expect_refusal(a, "error_states[1].name");
  a.error_states = {Bias("injection", {"subtense"}, false, 5.0, FilterTreatment::kConsidered)};
  expect_refusal(a, "error_states[0].name");
  ErrorStateConfig e = ok;
  e.process = ErrorProcess::kWhite;
  a.error_states = {e};
  expect_refusal(a, "error_states[0].process");
  e = ok;
  e.process = ErrorProcess::kGaussMarkov;
  e.tau_s = 0.0;
  a.error_states = {e};
  expect_refusal(a, "error_states[0].tau_h");
  e = ok;
  e.sigma = -1.0;
  a.error_states = {e};
  expect_refusal(a, "error_states[0].sigma");
  e = ok;
  e.unit = "km";
  a.error_states = {e};
  expect_refusal(a, "error_states[0].sigma unit");
  a.error_states = {Parameter("GM", ConsiderParameter::kGmMoon, 0.1),
                    Parameter("GM again", ConsiderParameter::kGmMoon, 0.1)};
  expect_refusal(a, "error_states[1].parameter");
  a.error_states = {Parameter("nothing", ConsiderParameter::kNone, 0.1)};
  expect_refusal(a, "error_states[0].parameter");
  e = Parameter("GM", ConsiderParameter::kGmEarth, 0.1);
  e.process = ErrorProcess::kGaussMarkov;
  e.tau_s = 3600.0;
  a.error_states = {e};
  expect_refusal(a, "error_states[0].process");
  a.error_states = {};
  a.filter.observation_sigma_scale = 0.0;
  expect_refusal(a, "filter.observation_sigma_scale");
  a.filter.observation_sigma_scale = 1.0;
  a.filter.initial_sigma_scale = std::nan("");
  expect_refusal(a, "filter.initial_sigma_scale");
  // Without the Moon in the dynamics, its GM and position cannot be considered.
  LunarReturnScenario no_moon_config;
  no_moon_config.config.dynamics.third_bodies = {"sun"};
  AugmentationConfig m;
  m.error_states = {Parameter("Moon position", ConsiderParameter::kMoonPosition, 1.0)};
  try {
    CheckLunarAugmentation(no_moon_config, m);
    ADD_FAILURE() << "accepted the Moon's position without the Moon";
  } catch (const std::invalid_argument& ex) {
    EXPECT_NE(std::string(ex.what()).find("error_states[0].parameter"), std::string::npos);
  }
}

}  // namespace
}  // namespace lincov
