#include "lincov/lunar_return/oem_export.h"

#include <gtest/gtest-spi.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "lincov/lunar_return/lunar_return_run.h"
#include "models/reference_frames.h"
#include "models/time_scales.h"
#include "reports/oem.h"
#include "reports/oem_reader.h"
#include "tests/lincov/lunar_return/scenario_fixture.h"
#include "tests/test_util.h"

namespace lincov {
namespace {

using lincov::testing::CompareMatrices;
using lincov::testing::ShippedScenario;
using lincov::testing::Tolerance;

// Oracle: an independent propagation of the reference to each epoch read back from the file
// (issue 5: "the OEM file parses back to the same states"). Epochs carry microseconds, so
// states agree to |v| * 1e-6 s ~ 1e-5 km plus the integration noise of restarting the
// integrator at other nodes (measured 1.5e-5 km): 1e-4 km (10 cm); velocities to 1e-8 km/s.
TEST(OemExport, ParsesBackToTheReference) {
  const LunarReturnScenario& s = ShippedScenario();
  OemOptions opt;
  opt.step_s = 3600.0;
  opt.creation_date = "2026-12-12T00:00:00";
  const std::string text = reports::WriteOemKvn(ReferenceOem(s, opt));
  const reports::Oem oem = reports::ParseOemKvn(text);
  ASSERT_EQ(oem.segments.size(), 1u);
  const auto& seg = oem.segments[0];
  EXPECT_EQ(seg.time_system, "TDB");
  EXPECT_EQ(seg.center_name, "EARTH");
  EXPECT_GT(seg.states.size(), 58u);  // hourly over 57.6 h plus events
  for (const Event& e : s.events) {
    const std::string epoch = OemEpoch(e.t);
    const auto it =
        std::find_if(seg.states.begin(), seg.states.end(),
                     [&](const reports::OemEpochState& st) { return st.epoch == epoch; });
    ASSERT_NE(it, seg.states.end()) << epoch;
    const Vector6d x_file(it->x, it->y, it->z, it->vx, it->vy, it->vz);
    // Our GCRS state rotated to EME2000 by the frame bias (models/reference_frames).
    const Vector6d x_ref =
        models::RotateState(models::FrameBiasGcrsToEme2000(), s.table->State(e.t));
    EXPECT_LT((x_file.head<3>() - x_ref.head<3>()).norm(), 1e-4) << epoch;
    EXPECT_LT((x_file.tail<3>() - x_ref.tail<3>()).norm(), 1e-8) << epoch;
  }
  EXPECT_EQ(seg.start_time, OemEpoch(s.t_tei()));
}

// W and P go to separate messages (issue 19), matrices after each correction in order. The
// round trip is within half a unit of the 16th digit (502.0's limit; oem.h): 5e-16 relative of
// the largest element, which a 15-digit writer would exceed tenfold.
TEST(OemExport, CovarianceBlocksRoundTrip) {
  const LunarReturnScenario& s = ShippedScenario();
  const FixedLandingSite fls(*s.table, s.t_perigee(), s.psi_p);
  const EngineResult run =
      RunLinearCovariance(MakeEngineSetup(s, s.config.cases[3], WUpdate::kC5), fls);
  OemOptions opt;
  opt.covariances = &run;
  opt.covariance_label = "case 1b FLS";
  opt.creation_date = "2026-12-12T00:00:00";
  for (const OemCovarianceKind kind :
       {OemCovarianceKind::kDispersions, OemCovarianceKind::kEstimation}) {
    opt.covariance_kind = kind;
    const bool w = kind == OemCovarianceKind::kDispersions;
    const reports::Oem oem = reports::ParseOemKvn(reports::WriteOemKvn(ReferenceOem(s, opt)));
    const auto& covs = oem.segments[0].covariances;
    ASSERT_EQ(covs.size(), run.corrections.size());
    for (std::size_t n = 0; n < covs.size(); ++n) {
      const StateCovariance& expected =
          w ? run.corrections[n].W_c4_after : run.corrections[n].P_after;
      const Matrix6d back = reports::UnpackLowerTriangle(covs[n].lower);
      const double scale = expected.matrix.cwiseAbs().maxCoeff();
      // Written in EME2000: B W B^T with the frame bias B on both halves (a ~23 mas rotation,
      // changing elements by ~1e-7 relative: a missing rotation fails by 1e8 times the bound).
      Matrix6d b = Matrix6d::Zero();
      b.topLeftCorner<3, 3>() = b.bottomRightCorner<3, 3>() = models::FrameBiasGcrsToEme2000();
      const Matrix6d rotated = b * expected.matrix * b.transpose();
      EXPECT_LE((back - rotated).cwiseAbs().maxCoeff(), 5e-16 * scale) << n;
      EXPECT_EQ(covs[n].epoch, OemEpoch(run.corrections[n].t));
      EXPECT_EQ(covs[n].ref_frame, "EME2000");
    }
    EXPECT_NE(covs[0].comment.find(w ? "W (dispersions" : "P (estimation errors"),
              std::string::npos);
  }
  EXPECT_EQ(EstimationOemPath("out/ref.oem"), "out/ref_P.oem");
  EXPECT_EQ(EstimationOemPath("ref"), "ref_P");
}

// ---------------------------------------------------------------------------------------
// Conformance of the exported files with four rules of CCSDS 502.0 (issue 19), checked on the
// text itself (not through our parser), each written from the standard's wording:
//  (1) B-2 6.5.5(b) / B-3 7.5.7(b): "the mantissa ... shall not exceed 16 significant digits";
//  (2) B-2 6.7.8 / B-3 7.8.9: in the covariance section, comments "shall only appear ...
//      immediately after the COVARIANCE_START keyword";
//  (3) B-2 5.2.5 / B-3 5.2.5: covariance matrices "shall be ordered by increasing epoch";
//  (4) table 5-2: CREATION_DATE is the "file creation date/time in UTC".
// Which one-line bug fails which check: printing shortest round-trip digits again (1), writing
// per-matrix comments (2), W and P in one section (3), CREATION_DATE = the TDB start time (4).

// Significant digits of a number token: the mantissa's digits without sign, point and leading
// zeros ("-1.5292786302547687e+05" -> 17, "0.0e+00" -> 1).
int SignificantDigits(const std::string& token) {
  const std::string mantissa = token.substr(0, token.find_first_of("eE"));
  int digits = 0;
  bool leading = true;
  for (char ch : mantissa) {
    if (ch < '0' || ch > '9') continue;
    if (leading && ch == '0') continue;
    leading = false;
    ++digits;
  }
  return std::max(digits, 1);
}

std::vector<std::string> Lines(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

std::vector<std::string> Tokens(const std::string& line) {
  std::istringstream in(line);
  std::vector<std::string> tokens;
  for (std::string t; in >> t;) tokens.push_back(t);
  return tokens;
}

// Checks rules (1)-(3) on `text`; returns the number of covariance matrices seen.
int CheckConformance(const std::string& text) {
  bool in_data = false;
  bool in_cov = false;
  bool cov_body_started = false;
  std::string last_epoch;
  int matrices = 0;
  int line_no = 0;
  for (const std::string& line : Lines(text)) {
    ++line_no;
    const std::vector<std::string> tok = Tokens(line);
    if (tok.empty()) continue;
    if (tok[0] == "META_STOP") in_data = true;
    if (tok[0] == "META_START") in_data = false;
    if (tok[0] == "COVARIANCE_START") {
      in_data = false;
      in_cov = true;
      cov_body_started = false;
      last_epoch.clear();
      continue;
    }
    if (tok[0] == "COVARIANCE_STOP") {
      in_cov = false;
      continue;
    }
    if (tok[0] == "COMMENT") {
      EXPECT_FALSE(in_cov && cov_body_started) << "line " << line_no << ": comment after a matrix";
      continue;
    }
    if (in_cov) {
      cov_body_started = true;
      if (tok[0] == "EPOCH") {
        ++matrices;
        if (!last_epoch.empty()) {
          EXPECT_EQ(tok[2].size(), last_epoch.size()) << "line " << line_no;  // same form
          EXPECT_GT(tok[2], last_epoch) << "line " << line_no << ": epochs must increase";
        }
        last_epoch = tok[2];
        continue;
      }
      if (tok[0] == "COV_REF_FRAME") continue;
    }
    if (in_data || in_cov) {
      for (std::size_t i = in_cov ? 0 : 1; i < tok.size(); ++i) {
        EXPECT_LE(SignificantDigits(tok[i]), 16) << "line " << line_no << ": " << tok[i];
      }
    }
  }
  return matrices;
}

class ScopedSourceDateEpoch {
 public:
  explicit ScopedSourceDateEpoch(const char* value) { setenv("SOURCE_DATE_EPOCH", value, 1); }
  ~ScopedSourceDateEpoch() { unsetenv("SOURCE_DATE_EPOCH"); }
};

TEST(OemConformance, ExportedFilesFollowTheFourRules) {
  const LunarReturnScenario& s = ShippedScenario();
  const FixedLandingSite fls(*s.table, s.t_perigee(), s.psi_p);
  const EngineResult run =
      RunLinearCovariance(MakeEngineSetup(s, s.config.cases[3], WUpdate::kC5), fls);
  // 1700000000 s after 1970-01-01T00:00:00 UTC = 19675 days + 80000 s: 2023-11-14T22:13:20
  // (worked out by hand; POSIX time has no leap seconds).
  const ScopedSourceDateEpoch sde("1700000000");
  OemOptions opt;
  opt.step_s = 600.0;
  const std::string plain = reports::WriteOemKvn(ReferenceOem(s, opt));
  opt.covariances = &run;
  opt.covariance_label = "case 1b fls";
  const std::string w = reports::WriteOemKvn(ReferenceOem(s, opt));
  opt.covariance_kind = OemCovarianceKind::kEstimation;
  const std::string p = reports::WriteOemKvn(ReferenceOem(s, opt));
  EXPECT_EQ(CheckConformance(plain), 0);
  EXPECT_EQ(CheckConformance(w), static_cast<int>(run.corrections.size()));
  EXPECT_EQ(CheckConformance(p), static_cast<int>(run.corrections.size()));
  for (const std::string* text : {&plain, &w, &p}) {
    EXPECT_NE(text->find("\nCREATION_DATE = 2023-11-14T22:13:20\n"), std::string::npos);
    EXPECT_NE(text->find("\nREF_FRAME = EME2000\n"), std::string::npos);  // 502.0 annex A
    EXPECT_NE(text->find("\nTIME_SYSTEM = TDB\n"), std::string::npos);
  }
}

// The checker itself can fail: the pre-issue-19 layout (17 digits, a comment between matrices,
// two matrices at one epoch) trips rules (1)-(3).
TEST(OemConformance, CheckerRejectsTheOldLayout) {
  const std::string old_layout =
      "CCSDS_OEM_VERS = 2.0\nCREATION_DATE = 1969-07-22T06:57:58.463614\nORIGINATOR = X\n"
      "META_START\nOBJECT_NAME = A\nMETA_STOP\n"
      "1969-07-22T06:57:58.463614 -3.389363981308562e+05 -1.5292786302547687e+05 0.0 0.0 0.0 0.0\n"
      "COVARIANCE_START\nCOMMENT W\nEPOCH = 1969-07-22T12:27:58.463614\n1.0e+00\n"
      "COMMENT P\nEPOCH = 1969-07-22T12:27:58.463614\n1.0e+00\nCOVARIANCE_STOP\n";
  // Count the violations with a fake reporter.
  ::testing::TestPartResultArray results;
  {
    ::testing::ScopedFakeTestPartResultReporter reporter(
        ::testing::ScopedFakeTestPartResultReporter::INTERCEPT_ONLY_CURRENT_THREAD, &results);
    CheckConformance(old_layout);
  }
  EXPECT_EQ(results.size(), 3);  // the 17-digit number, the second COMMENT, the repeated epoch
}

TEST(OemConformance, BadSourceDateEpochIsRefusedByName) {
  const ScopedSourceDateEpoch sde("yesterday");
  try {
    (void)reports::OemCreationDate();
    FAIL() << "accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("SOURCE_DATE_EPOCH"), std::string::npos);
  }
}

}  // namespace
}  // namespace lincov
