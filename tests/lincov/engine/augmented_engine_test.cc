#include "lincov/engine/augmented_engine.h"

#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <boost/math/distributions/chi_squared.hpp>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include "lincov/engine/error_budget.h"
#include "lincov/engine/process_noise.h"
#include "lincov/engine/stm_table_transition.h"
#include "lincov/lunar_return/lunar_return_run.h"
#include "lincov/sampling/psd_check.h"
#include "lincov/sampling/sample_stream.h"
#include "models/constants.h"
#include "tests/lincov/lunar_return/scenario_fixture.h"
#include "tests/test_random.h"
#include "tests/test_util.h"

namespace lincov {
namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;
using lincov::testing::CompareMatrices;
using lincov::testing::ShippedScenario;
using lincov::testing::Tolerance;

const CaseConfig& FindCase(const LunarReturnScenario& s, const std::string& id) {
  for (const CaseConfig& c : s.config.cases) {
    if (c.id == id) return c;
  }
  throw std::invalid_argument("no case " + id);
}

// ---------------------------------------------------------------------------------------------
// (a) No error states, design = truth: the 6-state engine with CorrectionMeasurement::kCorrelated.
// ---------------------------------------------------------------------------------------------

// Oracle: RunLinearCovariance (engine.cc, its own code: fixed-size 12x12 joint, the Joseph P of
// ObserveJoseph), every field of every correction, the history and the terminal covariances, for
// every shipped case, both laws and both W updates. Tolerance 1e-8 relative per 3x3 block: the
// two differ by the rounding of engine.cc's P, whose Gram-factor Joseph update (square roots from
// eigen-decompositions) is off by up to 2.9e-9 of its largest entry in case 1c against an
// extended-precision replay, while this engine is within 1e-14 of it (ExtendedPrecisionReplay
// below); measured worst here 4.1e-9 (E_before, 1c FLS (C5)). Fails for: the S_M cross term
// -B S_M B^T dropped or doubled (relative 1e-4 of the velocity block), (C5) keeping A x_hat, the
// coupling term of propagation with a sign error, C_d from the (C4) recursion in a (C5) run.
TEST(AugmentedEngine, EqualsTheSixStateEngineWithCorrelatedCorrections) {
  const LunarReturnScenario& s = ShippedScenario();
  const FixedTimeOfArrival fta(*s.table, s.t_perigee());
  const FixedLandingSite fls(*s.table, s.t_perigee(), s.psi_p);
  const StmTableTransition tr(*s.table);
  constexpr double kTol = 1e-8;
  const auto per_block = Tolerance::kRelativePerBlock;
  for (const CaseConfig& cs : s.config.cases) {
    for (WUpdate wu : {WUpdate::kC4, WUpdate::kC5}) {
      for (const GuidanceLaw* law :
           {static_cast<const GuidanceLaw*>(&fta), static_cast<const GuidanceLaw*>(&fls)}) {
        EngineSetup setup = MakeEngineSetup(s, cs, wu);
        setup.correction_measurement = CorrectionMeasurement::kCorrelated;
        const EngineResult a = RunLinearCovariance(setup, *law);
        const AugmentedResult aug = RunAugmentedCovariance(FromEngineSetup(setup, tr), *law);
        const EngineResult& b = aug.engine;
        const std::string what = cs.id + " " + law->id() + (wu == WUpdate::kC4 ? " C4" : " C5");
        ASSERT_EQ(a.corrections.size(), b.corrections.size()) << what;
        for (std::size_t n = 0; n < a.corrections.size(); ++n) {
          const CorrectionRecord& x = a.corrections[n];
          const CorrectionRecord& y = b.corrections[n];
          const std::string c = what + " correction " + std::to_string(n + 1);
          EXPECT_EQ(x.number, y.number) << c;
          EXPECT_EQ(x.t, y.t) << c;
          EXPECT_EQ(x.t_h, y.t_h) << c;
          EXPECT_EQ(x.G, y.G) << c;  // the same law at the same time: the same bits
          EXPECT_TRUE(CompareMatrices(x.commanded, y.commanded, kTol, Tolerance::kRelative)) << c;
          EXPECT_TRUE(CompareMatrices(x.S, y.S, kTol, Tolerance::kRelative)) << c;
          EXPECT_TRUE(CompareMatrices(x.C, y.C, kTol, Tolerance::kRelative)) << c;
          EXPECT_NEAR(x.rms_kms, y.rms_kms, kTol * x.rms_kms) << c;
          ASSERT_EQ(x.previous_term.has_value(), y.previous_term.has_value()) << c;
          if (x.previous_term) {
            EXPECT_TRUE(
                CompareMatrices(*x.previous_term, *y.previous_term, kTol, Tolerance::kRelative))
                << c;
          }
          for (const auto& [p, q, name] : {std::tuple{&x.W_before, &y.W_before, "W_before"},
                                           {&x.P_before, &y.P_before, "P_before"},
                                           {&x.W_c4_before, &y.W_c4_before, "W_c4_before"},
                                           {&x.W_after, &y.W_after, "W_after"},
                                           {&x.W_c4_after, &y.W_c4_after, "W_c4_after"},
                                           {&x.P_after, &y.P_after, "P_after"},
                                           {&x.E_before, &y.E_before, "E_before"},
                                           {&x.E_c4_before, &y.E_c4_before, "E_c4_before"},
                                           {&x.W1_c4_after, &y.W1_c4_after, "W1_c4_after"}}) {
            EXPECT_EQ(p->epoch_tdb_s, q->epoch_tdb_s) << c << " " << name;
            EXPECT_EQ(p->frame, q->frame) << c << " " << name;
            EXPECT_TRUE(CompareMatrices(p->matrix, q->matrix, kTol, per_block)) << c << " " << name;
          }
          ASSERT_EQ(x.psi_star.has_value(), y.psi_star.has_value()) << c;
          if (x.psi_star) {
            EXPECT_EQ(*x.psi_star, *y.psi_star) << c;
            EXPECT_TRUE(CompareMatrices(*x.zeta_cov, *y.zeta_cov, kTol, Tolerance::kRelative)) << c;
          }
        }
        ASSERT_EQ(a.history.size(), b.history.size()) << what;
        for (std::size_t k = 0; k < a.history.size(); ++k) {
          EXPECT_EQ(a.history[k].event, b.history[k].event) << what << " " << k;
          EXPECT_EQ(a.history[k].obs_index, b.history[k].obs_index) << what << " " << k;
          EXPECT_EQ(a.history[k].t, b.history[k].t) << what << " " << k;
          EXPECT_NEAR(a.history[k].t_h, b.history[k].t_h, 1e-12) << what << " " << k;
          EXPECT_TRUE(CompareMatrices(a.history[k].W, b.history[k].W, kTol, per_block))
              << what << " history " << k;
          EXPECT_TRUE(CompareMatrices(a.history[k].P, b.history[k].P, kTol, per_block))
              << what << " history " << k;
        }
        ASSERT_EQ(a.kalman_gains.size(), b.kalman_gains.size()) << what;
        for (std::size_t k = 0; k < a.kalman_gains.size(); ++k) {
          EXPECT_TRUE(CompareMatrices(a.kalman_gains[k], b.kalman_gains[k], kTol,
                                      Tolerance::kRelativePerBlock))
              << what << " gain " << k + 1;
        }
        EXPECT_TRUE(CompareMatrices(a.W_end.matrix, b.W_end.matrix, kTol, per_block)) << what;
        EXPECT_TRUE(CompareMatrices(a.W_c4_end.matrix, b.W_c4_end.matrix, kTol, per_block)) << what;
        EXPECT_TRUE(CompareMatrices(a.P_end.matrix, b.P_end.matrix, kTol, per_block)) << what;
        EXPECT_EQ(a.W_end.epoch_tdb_s, b.W_end.epoch_tdb_s) << what;
        EXPECT_TRUE(CompareMatrices(a.zeta_total, b.zeta_total, kTol, Tolerance::kRelative))
            << what;
        EXPECT_EQ(a.psd_warnings, b.psd_warnings) << what;
        // Design = truth: the filter's claim is the true error.
        for (const FilterClaim& claim : aug.claims) {
          EXPECT_TRUE(CompareMatrices(claim.P_claimed, claim.P_true, 1e-12, per_block)) << what;
        }
      }
    }
  }
}

// Oracle: the same joint recursion replayed by the test in 80-bit long double (64-bit mantissa,
// 2^11 times finer than double), the gains from its own long-double Joseph P: rounding in the
// engine's double arithmetic is then the whole difference. Tolerance 1e-12 relative per 3x3
// block (measured worst 1.6e-14): ~40 events of a few 12x12 products each, relative rounding
// ~1e-16 per operation. Fails for any algebraic change
// (the one-line bugs above) and for a loss of precision such as the explicit inverse of the
// innovation covariance in an ill-conditioned case (1c: 1e-9, as engine.cc's P shows).
TEST(AugmentedEngine, ExtendedPrecisionReplay) {
  using ML = Eigen::Matrix<long double, Eigen::Dynamic, Eigen::Dynamic>;
  const LunarReturnScenario& s = ShippedScenario();
  const FixedTimeOfArrival fta(*s.table, s.t_perigee());
  const StmTableTransition tr(*s.table);
  for (const char* id : {"1b", "1c", "3c"}) {
    const EngineSetup setup = MakeEngineSetup(s, FindCase(s, id), WUpdate::kC4);
    const AugmentedResult b = RunAugmentedCovariance(FromEngineSetup(setup, tr), fta);
    ML J = ML::Zero(12, 12);
    J.bottomRightCorner(6, 6) = setup.W0.cast<long double>();
    ML P = setup.W0.cast<long double>();
    double t = setup.t_start;
    std::size_t corr = 0;
    auto same = [](const ML& x, const Matrix6d& y) {
      return CompareMatrices(Matrix6d(x.cast<double>()), y, 1e-12, Tolerance::kRelativePerBlock);
    };
    for (const Event& e : setup.events) {
      const ML phi = s.table->Phi(e.t, t).cast<long double>();
      ML F = ML::Zero(12, 12);
      F.topLeftCorner(6, 6) = phi;
      F.bottomRightCorner(6, 6) = phi;
      J = F * J * F.transpose();
      P = phi * P * phi.transpose();
      t = e.t;
      if (e.kind == EventKind::kObservation) {
        const models::AngleMeasurement& m = setup.measurements[e.number - 1];
        const ML H = m.H.cast<long double>(), R = m.Q.cast<long double>();
        const ML K = P * H.transpose() * (H * P * H.transpose() + R).inverse();
        const ML ikh = ML::Identity(6, 6) - K * H;
        P = ikh * P * ikh.transpose() + K * R * K.transpose();
        ML T = ML::Identity(12, 12);
        T.topRightCorner(6, 6) = K * H;
        T.bottomRightCorner(6, 6) = ikh;
        ML M(12, 3);
        M << K, -K;
        J = T * J * T.transpose() + M * R * M.transpose();
        continue;
      }
      const CorrectionRecord& rec = b.engine.corrections.at(corr++);
      const std::string c = std::string(id) + " correction " + std::to_string(rec.number);
      EXPECT_TRUE(same(J.bottomRightCorner(6, 6), rec.P_before.matrix)) << c;
      EXPECT_TRUE(same(J.topLeftCorner(6, 6), rec.E_before.matrix)) << c;
      const ML G = rec.G.cast<long double>();
      const ML cd = G * J.topLeftCorner(6, 6) * G.transpose();
      EXPECT_TRUE(
          CompareMatrices(Matrix3d(cd.cast<double>()), rec.commanded, 1e-12, Tolerance::kRelative))
          << c;
      ML A = ML::Identity(12, 12);
      A.block(3, 0, 3, 6) += G;
      J = A * J * A.transpose();
      const ML S = rec.S.cast<long double>(), SM = setup.S_M.cast<long double>();
      J.block(3, 3, 3, 3) += S + SM;
      J.block(3, 9, 3, 3) -= SM;
      J.block(9, 3, 3, 3) -= SM;
      J.block(9, 9, 3, 3) += SM;
      P.block(3, 3, 3, 3) += SM;  // the filter's own P (C3)
    }
    const ML phi = s.table->Phi(setup.t_end, t).cast<long double>();
    const ML pe = phi * J.bottomRightCorner(6, 6) * phi.transpose();
    EXPECT_TRUE(same(pe, b.engine.P_end.matrix)) << id;
  }
}

// ---------------------------------------------------------------------------------------------
// A synthetic linear system with every kind of error state, for the oracles below.
// ---------------------------------------------------------------------------------------------
// Truth X = [r (3, km); v (3, km/s); b (3, km: a bias of each position-fix axis); a (1, km/s^2:
// an unmodeled constant acceleration along the fixed unit vector u)], n = 10:
//   dr/dt = v,  dv/dt = -w^2 r + u a + w_a,  db/dt = -b / tau + w_b,  da/dt = 0,
// w the frequency of a 24 h oscillator (a linearised orbit about a centre), w_a white (PSD q_a
// per axis, source "unmodeled acceleration"), w_b white (PSD 2 sigma_b^2 / tau, source "fix
// bias"; none when tau is infinite). Phi and Q_s by Van Loan's exponential (process_noise.h),
// checked against closed forms in process_noise_test.cc. Observations every hour: a position fix
// y = R_k r + b + nu (R_k a rotation by 0.4 k rad about an inclined axis), nu ~ (0, sigma^2 I).
constexpr int kN = 10;
constexpr double kHour = constants::kSecondsPerHour;
constexpr double kOmega = 2.0 * 3.14159265358979323846 / (24.0 * kHour);  // rad/s

struct SystemOptions {
  FilterTreatment bias{FilterTreatment::kEstimated};
  FilterTreatment accel{FilterTreatment::kEstimated};
  double bias_tau_s{std::numeric_limits<double>::infinity()};
  double accel_psd{0.0};         ///< q_a, km^2/s^3
  double psd_truth_scale{1.0};   ///< scales the truth's q_a and the bias's driving noise
  double psd_design_scale{1.0};  ///< the filter's q / the truth's
  double r_design_scale{1.0};    ///< R_design / R_true
  double p0_design_scale{1.0};   ///< P0_design / the truth's
  std::vector<double> corrections_h{8.5, 16.5};
  WUpdate w_update{WUpdate::kC4};
  bool mechanization_errors{true};
  bool two_sensors{false};  ///< odd observations' noise named "sensor B"
};

class OscillatorTransition final : public AugmentedTransition {
 public:
  OscillatorTransition(const SystemOptions& o) : o_(o) {
    a_ = MatrixXd::Zero(kN, kN);
    a_.block(0, 3, 3, 3).setIdentity();
    a_.block(3, 0, 3, 3) = -kOmega * kOmega * Matrix3d::Identity();
    a_.block(3, 9, 3, 1) = Vector3d(1.0, 2.0, 2.0) / 3.0;  // u
    if (std::isfinite(o.bias_tau_s)) a_.block(6, 6, 3, 3) = -Matrix3d::Identity() / o.bias_tau_s;
  }
  int size() const override { return kN; }
  MatrixXd Phi(double t2, double t1) const override {
    return VanLoanProcessNoise(a_, MatrixXd::Zero(kN, kN), t2 - t1).phi;
  }
  std::vector<std::string> ProcessNoiseSources() const override {
    std::vector<std::string> s;
    if (o_.accel_psd > 0.0) s.push_back("unmodeled acceleration");
    if (std::isfinite(o_.bias_tau_s)) s.push_back("fix bias");
    return s;
  }
  MatrixXd ProcessNoise(int s, double t2, double t1, ModelValues values) const override {
    const double scale = values == ModelValues::kDesign ? o_.psd_design_scale : o_.psd_truth_scale;
    MatrixXd qc = MatrixXd::Zero(kN, kN);
    if (ProcessNoiseSources()[s] == "unmodeled acceleration") {
      qc.block(3, 3, 3, 3) = scale * o_.accel_psd * Matrix3d::Identity();
    } else {
      qc.block(6, 6, 3, 3) =
          scale * 2.0 * kBiasSigma * kBiasSigma / o_.bias_tau_s * Matrix3d::Identity();
    }
    return VanLoanProcessNoise(a_, qc, t2 - t1).q;
  }
  static constexpr double kBiasSigma = 0.5;  // km

 private:
  SystemOptions o_;
  MatrixXd a_;
};

/// Targets r(t_f) = 0 with the trajectory states' Phi (seed 001 (C6) on this system).
class TargetPosition final : public GuidanceLaw {
 public:
  TargetPosition(const AugmentedTransition& tr, double t_f) : tr_(tr), t_f_(t_f) {}
  std::string id() const override { return "fta"; }
  Matrix36d Gain(double t) const override {
    return models::FtaGain(tr_.Phi(t_f_, t).topLeftCorner<6, 6>());
  }

 private:
  const AugmentedTransition& tr_;
  double t_f_;
};

constexpr double kEndH = 24.0;
constexpr double kFixSigma = 0.3;  // km, each axis

AugmentedSetup MakeSystem(const SystemOptions& o, const OscillatorTransition& tr) {
  AugmentedSetup s;
  s.transition = &tr;
  s.model.error_states = {
      {"fix bias x", "fix bias", "km", o.bias},
      {"fix bias y", "fix bias", "km", o.bias},
      {"fix bias z", "fix bias", "km", o.bias},
      {"acceleration", "acceleration parameter", "km/s^2", o.accel},
  };
  MatrixXd w0 = MatrixXd::Zero(kN, kN), b0 = w0, a0 = w0;
  w0.diagonal().head<6>() << 10.0, 10.0, 10.0, 1e-3, 1e-3, 1e-3;
  w0.topLeftCorner(6, 6) = w0.topLeftCorner(6, 6).cwiseProduct(w0.topLeftCorner(6, 6));
  w0(0, 3) = w0(3, 0) = 0.5 * 10.0 * 1e-3;  // some correlation
  b0.block(6, 6, 3, 3) = std::pow(OscillatorTransition::kBiasSigma, 2) * Matrix3d::Identity();
  a0(9, 9) = std::pow(2e-9, 2);
  s.model.initial = {{"injection", w0}, {"fix bias", b0}, {"acceleration parameter", a0}};
  const std::vector<int> f = s.model.FilterStates();
  const MatrixXd x0 = s.model.InitialCovariance();
  s.model.P0_design.resize(f.size(), f.size());
  for (std::size_t i = 0; i < f.size(); ++i)
    for (std::size_t j = 0; j < f.size(); ++j)
      s.model.P0_design(i, j) = o.p0_design_scale * x0(f[i], f[j]);
  const Vector3d axis = Vector3d(1.0, 1.0, 3.0).normalized();
  constexpr int kObservations = 20;
  for (int k = 1; k <= kObservations; ++k) {
    AugmentedObservation obs;
    obs.H = MatrixXd::Zero(3, kN);
    obs.H.leftCols(3) = Eigen::AngleAxisd(0.4 * k, axis).toRotationMatrix();
    obs.H.block(0, 6, 3, 3).setIdentity();
    obs.R_true = kFixSigma * kFixSigma * MatrixXd::Identity(3, 3);
    obs.R_design = o.r_design_scale * obs.R_true;
    if (o.two_sensors && k % 2 == 1) obs.noise_source = "sensor B";
    s.observations.push_back(obs);
    s.events.push_back({k * kHour, static_cast<double>(k), EventKind::kObservation, k});
  }
  int n = 0;
  for (double th : o.corrections_h)
    s.events.push_back({th * kHour, th, EventKind::kCorrection, ++n});
  std::stable_sort(s.events.begin(), s.events.end(),
                   [](const Event& a, const Event& b) { return a.t < b.t; });
  s.t_start = 0.0;
  s.t_end = kEndH * kHour;
  s.mechanization_errors = o.mechanization_errors;
  s.S_M = std::pow(1e-6, 2) * Matrix3d::Identity();  // 1 mm/s
  s.w_update = o.w_update;
  s.label = "oscillator";
  return s;
}

double MinEigenvalue(const MatrixXd& m) {
  return Eigen::SelfAdjointEigenSolver<MatrixXd>(0.5 * (m + m.transpose())).eigenvalues()(0);
}

// ---------------------------------------------------------------------------------------------
// (b) Batch information form.
// ---------------------------------------------------------------------------------------------

// Oracle: with no process noise and every state estimated, the sequential filter is the batch
// least-squares estimate: its information at t_0 is Lambda = P0^-1 + sum_k Phi_k^T H_k^T R_k^-1
// H_k Phi_k (Phi_k = Phi(t_k, t_0), augmented), so P(t_f) = Phi(t_f, t_0) Lambda^-1 Phi(t_f,
// t_0)^T: no gain, no Joseph step, no recursion. Here for the lunar return's real table and
// angles (case 1b) with a constant bias on each angle (H's bias columns I, 5 arcsec a priori),
// the full 9x9 true error covariance and the filter's claim. Tolerance 1e-9 relative per 3x3
// block, the bound (measured 7e-15). Fails for: the bias columns of H dropped from H_f
// (P_f would ignore the bias), the gain rows of estimated states zeroed as if considered, Phi_f
// taken as the 6x6 block alone.
TEST(AugmentedEngine, BatchInformationFormEqualsTheFilter) {
  const LunarReturnScenario& s = ShippedScenario();
  const EngineSetup six = MakeEngineSetup(s, FindCase(s, "1b"), WUpdate::kC4);
  class BiasedTable final : public AugmentedTransition {
   public:
    explicit BiasedTable(const transition::StmTable& t) : t_(t) {}
    int size() const override { return 9; }
    MatrixXd Phi(double t2, double t1) const override {
      MatrixXd p = MatrixXd::Identity(9, 9);
      p.topLeftCorner(6, 6) = t_.Phi(t2, t1);
      return p;
    }

   private:
    const transition::StmTable& t_;
  } tr(*s.table);
  AugmentedSetup a;
  a.transition = &tr;
  const double sigma_b = 5.0 * constants::kArcsecToRad;
  for (const char* q : {"subtense", "right ascension", "declination"}) {
    a.model.error_states.push_back(
        {std::string("angle bias (") + q + ")", "angle bias", "rad", FilterTreatment::kEstimated});
  }
  MatrixXd x0 = MatrixXd::Zero(9, 9);
  x0.topLeftCorner(6, 6) = six.W0;
  MatrixXd b0 = MatrixXd::Zero(9, 9);
  b0.bottomRightCorner(3, 3) = sigma_b * sigma_b * Matrix3d::Identity();
  a.model.initial = {{"injection", x0}, {"angle bias", b0}};
  a.model.P0_design = x0 + b0;
  for (const models::AngleMeasurement& m : six.measurements) {
    AugmentedObservation o = FromAngleMeasurement(m);
    o.H.conservativeResize(3, 9);
    o.H.rightCols(3).setIdentity();
    a.observations.push_back(o);
  }
  for (const Event& e : six.events) {
    if (e.kind == EventKind::kObservation) a.events.push_back(e);
  }
  a.t_start = six.t_start;
  a.t_end = six.t_end;
  a.label = "biased angles";
  const AugmentedResult r = RunAugmentedCovariance(a, FixedTimeOfArrival(*s.table, s.t_perigee()));

  MatrixXd lambda = (x0 + b0).inverse();
  for (const Event& e : a.events) {
    const MatrixXd phi = tr.Phi(e.t, a.t_start);
    const AugmentedObservation& o = a.observations[e.number - 1];
    const MatrixXd hp = o.H * phi;
    lambda += hp.transpose() * o.R_true.llt().solve(hp);
  }
  const MatrixXd phi_f = tr.Phi(a.t_end, a.t_start);
  const MatrixXd batch = phi_f * lambda.ldlt().solve(MatrixXd::Identity(9, 9)) * phi_f.transpose();
  EXPECT_TRUE(CompareMatrices(MatrixXd(r.joint_end.bottomRightCorner(9, 9)), batch, 1e-9,
                              Tolerance::kRelativePerBlock));
  EXPECT_TRUE(CompareMatrices(r.claim_end.P_claimed, Matrix6d(batch.topLeftCorner(6, 6)), 1e-9,
                              Tolerance::kRelativePerBlock));
}

// ---------------------------------------------------------------------------------------------
// (c) A linear Monte Carlo of the same linear system, the filter's own gains.
// ---------------------------------------------------------------------------------------------

/// A square root L (L L^T = c) of a PSD matrix, from its eigen-decomposition (singular c allowed).
MatrixXd Root(const MatrixXd& c) {
  const Eigen::SelfAdjointEigenSolver<MatrixXd> eig(0.5 * (c + c.transpose()));
  return eig.eigenvectors() * eig.eigenvalues().cwiseMax(0.0).cwiseSqrt().asDiagonal();
}

VectorXd Draw(const MatrixXd& root, SampleStream* rng) {
  VectorXd u(root.cols());
  for (Eigen::Index i = 0; i < u.size(); ++i) u(i) = rng->Normal();
  return root * u;
}

/// Mean squares of each component over the samples, by figure.
struct MonteCarloMoments {
  std::vector<VectorXd> eps_before, x_before, dv;  // by correction (6, 6, 3)
  VectorXd eps_end, x_end;                         // (6, 6)
  int samples{0};
};

/// Samples the truth X0 ~ (0, cov(X(t_0))) with X_hat = 0, w ~ (0, Q_s) per segment and source,
/// nu ~ (0, R_true), eta ~ (0, S_n), mu ~ (0, S_M); runs the filter with the engine's gains K and
/// the law's G; the correction moves x by B (G x_hat + eta) and the estimate by
/// B (G x_hat + eta + mu) ((C4)). Sample i from its own stream (seed, i).
MonteCarloMoments RunMonteCarlo(const AugmentedSetup& s, const AugmentedResult& r, int samples,
                                std::uint64_t seed) {
  const AugmentedTransition& tr = *s.transition;
  const std::vector<int> f = s.model.FilterStates();
  const int n = tr.size(), nf = static_cast<int>(f.size());
  MatrixXd Sf = MatrixXd::Zero(nf, n);
  for (int i = 0; i < nf; ++i) Sf(i, f[i]) = 1.0;
  // The segments' maps, once.
  std::vector<MatrixXd> phi, phi_f, q_root;
  double t = s.t_start;
  auto segment = [&](double t2) {
    phi.push_back(tr.Phi(t2, t));
    phi_f.push_back(Sf * phi.back() * Sf.transpose());
    MatrixXd q = MatrixXd::Zero(n, n);
    for (std::size_t k = 0; k < tr.ProcessNoiseSources().size(); ++k) {
      q += tr.ProcessNoise(static_cast<int>(k), t2, t, ModelValues::kTruth);
    }
    q_root.push_back(Root(q));
    t = t2;
  };
  for (const Event& e : s.events) segment(e.t);
  segment(s.t_end);
  const MatrixXd x0_root = Root(s.model.InitialCovariance());
  std::vector<MatrixXd> s_root;
  for (const CorrectionRecord& rec : r.engine.corrections) s_root.push_back(Root(rec.S));
  const MatrixXd sm_root = Root(s.S_M);
  std::vector<MatrixXd> r_root, h_f;
  for (const AugmentedObservation& o : s.observations) {
    r_root.push_back(Root(o.R_true));
    h_f.push_back(o.H * Sf.transpose());
  }

  MonteCarloMoments m;
  const std::size_t nc = r.engine.corrections.size();
  m.eps_before.assign(nc, VectorXd::Zero(6));
  m.x_before.assign(nc, VectorXd::Zero(6));
  m.dv.assign(nc, VectorXd::Zero(3));
  m.eps_end = VectorXd::Zero(6);
  m.x_end = VectorXd::Zero(6);
  m.samples = samples;
  for (int i = 0; i < samples; ++i) {
    SampleStream rng(seed, static_cast<std::uint64_t>(i), lincov::testing::kTestStreamTag);
    VectorXd x = Draw(x0_root, &rng);
    VectorXd xh = VectorXd::Zero(nf);
    std::size_t corr = 0;
    for (std::size_t k = 0; k < s.events.size(); ++k) {
      const Event& e = s.events[k];
      x = phi[k] * x + Draw(q_root[k], &rng);
      xh = phi_f[k] * xh;
      if (e.kind == EventKind::kObservation) {
        const AugmentedObservation& o = s.observations[e.number - 1];
        const VectorXd y = o.H * x + Draw(r_root[e.number - 1], &rng);
        xh += r.gains[e.number - 1] * (y - h_f[e.number - 1] * xh);
        continue;
      }
      const CorrectionRecord& rec = r.engine.corrections[corr];
      const VectorXd eps = x.head<6>() - xh.head<6>();
      m.eps_before[corr] += eps.cwiseAbs2();
      m.x_before[corr] += x.head<6>().cwiseAbs2();
      const Vector3d dv = rec.G * xh.head<6>() + Draw(s_root[corr], &rng);
      const Vector3d mu = Draw(sm_root, &rng);
      m.dv[corr] += dv.cwiseAbs2();
      x.segment<3>(3) += dv;
      xh.segment<3>(3) += dv + mu;
      ++corr;
    }
    x = phi.back() * x + Draw(q_root.back(), &rng);
    xh = phi_f.back() * xh;
    m.eps_end += (x.head<6>() - xh.head<6>()).cwiseAbs2();
    m.x_end += x.head<6>().cwiseAbs2();
  }
  const double inv = 1.0 / samples;
  for (std::size_t c = 0; c < nc; ++c) {
    m.eps_before[c] *= inv;
    m.x_before[c] *= inv;
    m.dv[c] *= inv;
  }
  m.eps_end *= inv;
  m.x_end *= inv;
  return m;
}

/// The chi-square interval of a zero-mean Gaussian variance sigma^2 from N samples' mean square
/// ms: N ms / sigma^2 ~ chi^2(N), so sigma^2 is inside [N ms / q_hi, N ms / q_lo] with
/// probability 1 - alpha (q the alpha/2 and 1 - alpha/2 quantiles).
struct VarianceCheck {
  int samples;
  double alpha;  ///< per figure (Bonferroni: the family's alpha / the number of figures)
  ::testing::AssertionResult operator()(double ms, double variance) const {
    const boost::math::chi_squared chi(samples);
    const double lo = samples * ms / boost::math::quantile(chi, 1.0 - alpha / 2.0);
    const double hi = samples * ms / boost::math::quantile(chi, alpha / 2.0);
    if (variance >= lo && variance <= hi) return ::testing::AssertionSuccess();
    return ::testing::AssertionFailure() << "variance " << variance << " outside [" << lo << ", "
                                         << hi << "] (Monte Carlo mean square " << ms << ")";
  }
  bool Below(double ms, double variance) const {  // variance below the interval
    const boost::math::chi_squared chi(samples);
    return variance < samples * ms / boost::math::quantile(chi, 1.0 - alpha / 2.0);
  }
};

// The figures of one system: each diagonal of P and W just before each correction and at t_end,
// and of C_n: (6 + 6 + 3) per correction + 12, 42 figures for two corrections. Every figure is a
// zero-mean Gaussian variance (a linear function of Gaussian inputs), so N ms / sigma^2 ~ chi^2(N)
// exactly; the family's false-alarm probability is held at 1e-3 by Bonferroni (alpha = 1e-3 / 42
// per figure, about +-9 % at N = 4000). The seeds are fixed, so the test is deterministic; a
// different seed fails with probability < 1e-3.
constexpr int kSamples = 4000;
constexpr double kFamilyAlpha = 1e-3;

void ExpectMonteCarloAgrees(const AugmentedSetup& s, const AugmentedResult& r,
                            const MonteCarloMoments& m, const std::string& what) {
  const int figures = 15 * static_cast<int>(r.engine.corrections.size()) + 12;
  const VarianceCheck check{m.samples, kFamilyAlpha / figures};
  for (std::size_t c = 0; c < r.engine.corrections.size(); ++c) {
    const CorrectionRecord& rec = r.engine.corrections[c];
    for (int i = 0; i < 6; ++i) {
      EXPECT_TRUE(check(m.eps_before[c](i), rec.P_before.matrix(i, i)))
          << what << " P before correction " << c + 1 << " (" << i << ")";
      EXPECT_TRUE(check(m.x_before[c](i), rec.W_c4_before.matrix(i, i)))
          << what << " W before correction " << c + 1 << " (" << i << ")";
    }
    for (int i = 0; i < 3; ++i) {
      EXPECT_TRUE(check(m.dv[c](i), rec.C(i, i))) << what << " C_" << c + 1 << " (" << i << ")";
    }
  }
  for (int i = 0; i < 6; ++i) {
    EXPECT_TRUE(check(m.eps_end(i), r.engine.P_end.matrix(i, i))) << what << " P_end " << i;
    EXPECT_TRUE(check(m.x_end(i), r.engine.W_c4_end.matrix(i, i))) << what << " W_end " << i;
  }
  (void)s;
}

// (i) Considered bias and considered acceleration parameter (Phi_xp != 0: a drives v and r), a
// white unmodeled acceleration, design = truth. Also shows that the Monte Carlo sees the bias: P at
// t_end without the bias's budget share falls below the interval. Fails for: the considered
// states' gain rows left nonzero (the filter would estimate them: P too small; checked), the
// acceleration's column of Phi left out (its effect on r and v).
TEST(AugmentedEngine, LinearMonteCarloConsideredBiasAndParameter) {
  SystemOptions o;
  o.bias = FilterTreatment::kConsidered;
  o.accel = FilterTreatment::kConsidered;
  o.accel_psd = std::pow(1e-10, 2) * kHour;  // ~ (1e-10 km/s^2)^2 over an hour's correlation
  const OscillatorTransition tr(o);
  const AugmentedSetup s = MakeSystem(o, tr);
  const AugmentedResult r = RunAugmentedCovariance(s, TargetPosition(tr, kEndH * kHour));
  const MonteCarloMoments m = RunMonteCarlo(s, r, kSamples, 20261224);
  ExpectMonteCarloAgrees(s, r, m, "considered");
  const int figures = 15 * static_cast<int>(r.engine.corrections.size()) + 12;
  const VarianceCheck check{m.samples, kFamilyAlpha / figures};
  Matrix6d without_bias = r.engine.P_end.matrix;
  for (const AugmentedBudgetSource& b : r.budget) {
    if (b.name == "fix bias") without_bias -= b.P_end;
  }
  EXPECT_TRUE(check.Below(m.eps_end(0), without_bias(0, 0)));
}

// (ii) A mistuned filter: R_design = R_true / 4, design process noise half the truth's, biases
// estimated, the acceleration considered. The filter is over-confident: its claimed P at t_end is
// below the Monte Carlo's interval in some diagonal, while the engine's true P is inside every
// one. Fails for: the truth's process noise left out (checked), the truth's
// covariance propagated with R_design (the true P would be the claim), the gains taken from the
// truth's values.
TEST(AugmentedEngine, LinearMonteCarloMistunedFilter) {
  SystemOptions o;
  o.r_design_scale = 0.25;
  o.psd_design_scale = 0.5;
  o.accel = FilterTreatment::kConsidered;
  o.accel_psd = std::pow(1e-10, 2) * kHour;
  o.bias_tau_s = 6.0 * kHour;
  const OscillatorTransition tr(o);
  const AugmentedSetup s = MakeSystem(o, tr);
  const AugmentedResult r = RunAugmentedCovariance(s, TargetPosition(tr, kEndH * kHour));
  const MonteCarloMoments m = RunMonteCarlo(s, r, kSamples, 1965);
  ExpectMonteCarloAgrees(s, r, m, "mistuned");
  const int figures = 15 * static_cast<int>(r.engine.corrections.size()) + 12;
  const VarianceCheck check{m.samples, kFamilyAlpha / figures};
  int over_confident = 0;
  for (int i = 0; i < 6; ++i)
    over_confident += check.Below(m.eps_end(i), r.claim_end.P_claimed(i, i));
  EXPECT_GT(over_confident, 0);
}

// Oracle: the filter's claim is the truth of the world its design describes. The mistuned run's
// P_f (the filter's own recursion, design values) equals the TRUE P of a second run whose truth is
// set to those design values (R_true = R_design, q = the design q, cov(X0) = P0_design): two
// different recursions of the engine (P_f's Joseph update; the joint cov(z)) with the same gains.
// Tolerance 1e-12 relative per 3x3 block, rounding (the same gains, ~30 events). Fails for: P_f
// updated with R_true instead of R_design (checked), P_f propagated with the truth's process
// noise, the filter's P0 taken from the truth.
TEST(AugmentedEngine, ClaimIsTheTruthOfTheDesignWorld) {
  SystemOptions o;
  o.r_design_scale = 0.25;
  o.psd_design_scale = 0.5;
  o.p0_design_scale = 0.7;
  o.accel = FilterTreatment::kConsidered;
  o.accel_psd = std::pow(1e-10, 2) * kHour;
  o.bias_tau_s = 6.0 * kHour;
  const OscillatorTransition tr(o);
  const AugmentedSetup s = MakeSystem(o, tr);
  const AugmentedResult mistuned = RunAugmentedCovariance(s, TargetPosition(tr, kEndH * kHour));
  SystemOptions od = o;
  od.psd_truth_scale = o.psd_design_scale;
  od.r_design_scale = 1.0;
  const OscillatorTransition trd(od);
  AugmentedSetup d = MakeSystem(od, trd);
  for (AugmentedObservation& obs : d.observations) {
    obs.R_true = o.r_design_scale * obs.R_true;
    obs.R_design = obs.R_true;
  }
  d.model.initial = {{"design", s.model.P0_design}};  // no ignored states: n_f = n
  d.model.P0_design = s.model.P0_design;
  const AugmentedResult design = RunAugmentedCovariance(d, TargetPosition(trd, kEndH * kHour));
  ASSERT_EQ(mistuned.claims.size(), design.claims.size());
  for (std::size_t k = 0; k < mistuned.claims.size(); ++k) {
    EXPECT_TRUE(CompareMatrices(mistuned.claims[k].P_claimed, design.claims[k].P_true, 1e-12,
                                Tolerance::kRelativePerBlock))
        << "correction " << k + 1;
  }
  EXPECT_TRUE(CompareMatrices(mistuned.claim_end.P_claimed, design.claim_end.P_true, 1e-12,
                              Tolerance::kRelativePerBlock));
  // And the claim is not the truth of the real world: the filter is over-confident.
  const double claimed_km2 = mistuned.claim_end.P_claimed.topLeftCorner<3, 3>().trace();
  const double true_km2 = mistuned.claim_end.P_true.topLeftCorner<3, 3>().trace();
  EXPECT_LT(claimed_km2, 0.8 * true_km2);
}

// ---------------------------------------------------------------------------------------------
// (d) Schmidt consider: claimed = true when the consider state is modelled; ignored: true > claim;
// estimated <= considered <= ignored.
// ---------------------------------------------------------------------------------------------

// Oracle: two theorems of linear estimation. (1) A Schmidt filter whose design equals the truth
// claims the true covariance of its errors (its recursion is the truth's restricted to its
// states): claimed = true to rounding, 1e-12 relative per 3x3 block (measured 1e-15). (2) An
// ignored independent error adds to the true error a part the filter does not know of, independent
// of the rest: P_true - P_claimed is PSD, and here the bias makes it more than 10 % of the
// claimed position variance. (3) The Kalman filter estimating every state is the minimum-variance
// estimator from the same data, so P_considered - P_estimated is PSD (the corrections do not
// change the errors' statistics: the filter is told of them). PSD is judged on the difference
// scaled by the larger covariance's diagonal (units km^2 beside km^2/s^2), smallest eigenvalue
// >= -1e-10: the rounding of a difference of two covariances carried through ~30 events, each with
// relative rounding ~1e-15. (There is no such order between the ignored and the considered case:
// the Schmidt gain is optimal one observation at a time, not over the sequence.) Fails for: the
// considered rows of K left nonzero (claimed != true), the ignored state's truth dropped
// (excess zero), the bias columns of H left out of H_f for an estimated state (P_est > P_cons).
TEST(AugmentedEngine, SchmidtConsiderClaimsTheTruthAndOrdersTheFilters) {
  auto run = [](FilterTreatment bias) {
    SystemOptions o;
    o.bias = bias;
    o.accel = FilterTreatment::kEstimated;
    const OscillatorTransition tr(o);
    const AugmentedSetup s = MakeSystem(o, tr);
    return RunAugmentedCovariance(s, TargetPosition(tr, kEndH * kHour));
  };
  const AugmentedResult est = run(FilterTreatment::kEstimated);
  const AugmentedResult con = run(FilterTreatment::kConsidered);
  const AugmentedResult ign = run(FilterTreatment::kIgnored);
  // m PSD in the scale of the covariance `ref` it is a difference of.
  auto psd = [](const Matrix6d& m, const Matrix6d& ref) {
    const Vector6d s = ref.diagonal().cwiseSqrt().cwiseInverse();
    return MinEigenvalue(s.asDiagonal() * m * s.asDiagonal()) >= -1e-10;
  };
  for (const AugmentedResult* r : {&est, &con}) {
    std::vector<FilterClaim> claims = r->claims;
    claims.push_back(r->claim_end);
    for (const FilterClaim& c : claims) {
      EXPECT_TRUE(CompareMatrices(c.P_claimed, c.P_true, 1e-12, Tolerance::kRelativePerBlock))
          << "correction " << c.number;
    }
  }
  std::vector<FilterClaim> ign_claims = ign.claims;
  ign_claims.push_back(ign.claim_end);
  for (const FilterClaim& c : ign_claims) {
    const Matrix6d excess = c.P_true - c.P_claimed;
    EXPECT_TRUE(psd(excess, c.P_true)) << "correction " << c.number;
    const double excess_km2 = excess.topLeftCorner<3, 3>().trace();
    const double claimed_km2 = c.P_claimed.topLeftCorner<3, 3>().trace();
    EXPECT_GT(excess_km2, 0.1 * claimed_km2) << "correction " << c.number;
  }
  ASSERT_EQ(est.claims.size(), con.claims.size());
  for (std::size_t k = 0; k <= est.claims.size(); ++k) {
    const Matrix6d& pe = k < est.claims.size() ? est.claims[k].P_true : est.claim_end.P_true;
    const Matrix6d& pc = k < con.claims.size() ? con.claims[k].P_true : con.claim_end.P_true;
    EXPECT_TRUE(psd(pc - pe, pc)) << "claim " << k << ": " << MinEigenvalue(pc - pe);
    EXPECT_GT((pc - pe).trace(), 0.0) << k;
  }
}

// ---------------------------------------------------------------------------------------------
// Item 2: the error budget by source.
// ---------------------------------------------------------------------------------------------

/// Checks that the rows sum to the run's totals: each C_n trace, the diagonals of W_end, W_c4_end,
/// P_end and of W just after the last correction (all sums of PSD shares: no cancellation).
void ExpectBudgetSums(const AugmentedResult& r, double tol, const std::string& what) {
  const EngineResult& e = r.engine;
  for (std::size_t n = 0; n < e.corrections.size(); ++n) {
    double sum = 0.0;
    for (const AugmentedBudgetSource& b : r.budget) sum += b.C.at(n).trace();
    EXPECT_NEAR(sum, e.corrections[n].C.trace(), tol * e.corrections[n].C.trace())
        << what << " C_" << n + 1;
  }
  Matrix6d w = Matrix6d::Zero(), w4 = w, p = w, wl = w;
  for (const AugmentedBudgetSource& b : r.budget) {
    w += b.W_end;
    w4 += b.W_c4_end;
    p += b.P_end;
    wl += b.W_after_last;
  }
  const Matrix6d& wl_run = e.corrections.back().W_after.matrix;
  for (int i = 0; i < 6; ++i) {
    EXPECT_NEAR(w(i, i), e.W_end.matrix(i, i), tol * e.W_end.matrix(i, i)) << what << " W " << i;
    EXPECT_NEAR(w4(i, i), e.W_c4_end.matrix(i, i), tol * e.W_c4_end.matrix(i, i))
        << what << " W (C4) " << i;
    EXPECT_NEAR(p(i, i), e.P_end.matrix(i, i), tol * e.P_end.matrix(i, i)) << what << " P " << i;
    EXPECT_NEAR(wl(i, i), wl_run(i, i), tol * wl_run(i, i)) << what << " W after last " << i;
  }
}

// Oracle: linearity (superposition with the run's K, G, S_n fixed). Tolerance 1e-12 relative (the
// issue's bound): every share is PSD so the sums have no cancellation, and each share carries
// ~100 events' rounding of 1e-16 relative. Every kind of row: initial sources, two observation
// noise sources, two process-noise sources (the fix bias's initial variance and its Gauss-Markov
// driving noise in one row), S_1, S_2, S_M; estimated, considered and ignored states; both W
// updates. Fails for: a source left out of the rows (e.g. the second sensor's), S_n left out of
// its own row's C, the (C4) share of a (C5) run taken from the law's recursion.
TEST(AugmentedEngine, BudgetRowsSumToTheTotals) {
  for (WUpdate wu : {WUpdate::kC4, WUpdate::kC5}) {
    for (FilterTreatment bias :
         {FilterTreatment::kEstimated, FilterTreatment::kConsidered, FilterTreatment::kIgnored}) {
      SystemOptions o;
      o.bias = bias;
      o.accel = FilterTreatment::kConsidered;
      o.accel_psd = std::pow(1e-10, 2) * kHour;
      o.bias_tau_s = 6.0 * kHour;
      o.two_sensors = true;
      o.w_update = wu;
      o.r_design_scale = 0.5;
      const OscillatorTransition tr(o);
      const AugmentedSetup s = MakeSystem(o, tr);
      const AugmentedResult r = RunAugmentedCovariance(s, TargetPosition(tr, kEndH * kHour));
      std::vector<std::string> names;
      for (const AugmentedBudgetSource& b : r.budget) names.push_back(b.name);
      const std::vector<std::string> expected = {"injection",
                                                 "fix bias",
                                                 "acceleration parameter",
                                                 "sensor B",
                                                 "observation noise",
                                                 "unmodeled acceleration",
                                                 "S_1",
                                                 "S_2",
                                                 "S_M"};
      EXPECT_EQ(names, expected);
      EXPECT_EQ(r.engine.psd_warnings, 0);
      ExpectBudgetSums(
          r, 1e-12,
          std::string(wu == WUpdate::kC4 ? "C4 " : "C5 ") + std::to_string(static_cast<int>(bias)));
    }
  }
}

/// |a - b| <= tol x the largest entry of `scale`, in each 3x3 block (the shares of one total are
/// compared on the total's scale: a row whose share is 1e-20 of the total has no digits to
/// compare).
::testing::AssertionResult SameOnScale(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b,
                                       const Eigen::MatrixXd& scale, double tol) {
  for (Eigen::Index i = 0; i < a.rows(); i += 3) {
    for (Eigen::Index j = 0; j < a.cols(); j += 3) {
      const double allowed = tol * scale.block(i, j, 3, 3).cwiseAbs().maxCoeff();
      const double worst = (a - b).block(i, j, 3, 3).cwiseAbs().maxCoeff();
      if (!(worst <= allowed)) {
        return ::testing::AssertionFailure() << "block (" << i / 3 << "," << j / 3 << "): |a - b| "
                                             << worst << " > " << allowed << "\na =\n"
                                             << a << "\nb =\n"
                                             << b;
      }
    }
  }
  return ::testing::AssertionSuccess();
}

// The lunar return without error states: the rows sum to the totals (1e-12, as above), and each
// row equals the 6-state budget's (error_budget.cc: its own 12x12 joint replay with the 6-state
// engine's gains) to 1e-8 of the total's scale in each 3x3 block, the rounding of the two engines'
// gains (see EqualsTheSixStateEngineWithCorrelatedCorrections; measured 1.1e-8 of the row's own
// scale for the injection row of case 3c, whose W_end share is 2 % of the total). Fails for: a
// row's noise switched on in the wrong events (e.g. S_n at every correction), the observation
// noise left in the injection row.
TEST(AugmentedEngine, LunarBudgetEqualsTheSixStateBudget) {
  const LunarReturnScenario& s = ShippedScenario();
  const FixedTimeOfArrival fta(*s.table, s.t_perigee());
  const StmTableTransition tr(*s.table);
  for (const char* id : {"1b", "3c"}) {
    EngineSetup setup = MakeEngineSetup(s, FindCase(s, id), WUpdate::kC4);
    setup.correction_measurement = CorrectionMeasurement::kCorrelated;
    const AugmentedResult r = RunAugmentedCovariance(FromEngineSetup(setup, tr), fta);
    ExpectBudgetSums(r, 1e-12, id);
    const ErrorBudget six = ComputeErrorBudget(setup, RunLinearCovariance(setup, fta));
    ASSERT_EQ(six.sources.size(), r.budget.size()) << id;
    for (std::size_t k = 0; k < r.budget.size(); ++k) {
      const std::string name =
          six.sources[k].name == "observations" ? "observation noise" : six.sources[k].name;
      EXPECT_EQ(r.budget[k].name, name);
      for (std::size_t n = 0; n < r.budget[k].C.size(); ++n) {
        EXPECT_TRUE(
            SameOnScale(r.budget[k].C[n], six.sources[k].C[n], r.engine.corrections[n].C, 1e-8))
            << id << " " << name << " C_" << n + 1;
      }
      EXPECT_TRUE(
          SameOnScale(r.budget[k].W_end, six.sources[k].W_end.matrix, r.engine.W_end.matrix, 1e-8))
          << id << " " << name;
      EXPECT_TRUE(
          SameOnScale(r.budget[k].P_end, six.sources[k].P_end.matrix, r.engine.P_end.matrix, 1e-8))
          << id << " " << name;
    }
  }
}

// ---------------------------------------------------------------------------------------------
// Bad input and numerical failures.
// ---------------------------------------------------------------------------------------------

// Each size mismatch is refused before any work with the observation and the matrix named; a
// filter that cannot be updated (R_design = 0 and a singular P_f) names the event and the label.
TEST(AugmentedEngine, RefusesMismatchedSizesNamingTheMatrix) {
  SystemOptions o;
  const OscillatorTransition tr(o);
  const TargetPosition law(tr, kEndH * kHour);
  auto message = [&](const AugmentedSetup& s) {
    try {
      RunAugmentedCovariance(s, law);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("no exception");
  };
  AugmentedSetup s = MakeSystem(o, tr);
  s.observations[4].H.conservativeResize(3, 9);
  EXPECT_NE(message(s).find("observation 5: H is 3x9, expected 3x10"), std::string::npos)
      << message(s);
  s = MakeSystem(o, tr);
  s.observations[1].R_design = MatrixXd::Identity(2, 2);
  EXPECT_NE(message(s).find("observation 2: R_design is 2x2, expected 3x3"), std::string::npos)
      << message(s);
  s = MakeSystem(o, tr);
  s.model.P0_design = MatrixXd::Identity(6, 6);
  EXPECT_NE(message(s).find("P0_design is 6x6, expected 10x10"), std::string::npos) << message(s);
  s = MakeSystem(o, tr);
  s.model.error_states.pop_back();
  EXPECT_NE(message(s).find("the transition has 10 states"), std::string::npos) << message(s);
  s = MakeSystem(o, tr);
  s.observations.pop_back();
  EXPECT_NE(message(s).find("observation 20 has no model"), std::string::npos) << message(s);

  s = MakeSystem(o, tr);
  s.model.P0_design.setZero();
  for (AugmentedObservation& obs : s.observations) obs.R_design.setZero();
  try {
    RunAugmentedCovariance(s, law);
    ADD_FAILURE() << "no exception";
  } catch (const NumericalError& e) {
    EXPECT_NE(std::string(e.what()).find("after observation 1 (oscillator, fta)"),
              std::string::npos)
        << e.what();
  }
}

// Without the budget the run's figures are the same bits (the budget only replays them).
TEST(AugmentedEngine, BudgetSwitchLeavesTheRunAsItIs) {
  SystemOptions o;
  o.bias = FilterTreatment::kConsidered;
  const OscillatorTransition tr(o);
  AugmentedSetup s = MakeSystem(o, tr);
  const AugmentedResult with = RunAugmentedCovariance(s, TargetPosition(tr, kEndH * kHour));
  s.error_budget = false;
  const AugmentedResult without = RunAugmentedCovariance(s, TargetPosition(tr, kEndH * kHour));
  EXPECT_TRUE(without.budget.empty());
  EXPECT_FALSE(with.budget.empty());
  EXPECT_EQ(with.joint_end, without.joint_end);
  EXPECT_EQ(with.engine.corrections.back().C, without.engine.corrections.back().C);
}

}  // namespace
}  // namespace lincov
