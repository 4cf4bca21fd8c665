#include "lincov/circumlunar/circumlunar_report.h"
#include "tests/scenario_runner.h"

#include <gtest/gtest.h>

#include <unistd.h>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include <fmt/format.h>

#include "models/constants.h"

namespace lincov {
namespace {

namespace fs = std::filesystem;
namespace c = lincov::constants;

std::string Slurp(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

class CircumlunarReportTest : public ::testing::Test {
 protected:
  void SetUp() override {
    tmp_ = fs::temp_directory_path() / ("lincov_circumlunar_report_" + std::to_string(getpid()));
    fs::remove_all(tmp_);
    fs::create_directories(tmp_);
  }
  void TearDown() override { fs::remove_all(tmp_); }
  // Few samples and two procedures keep the test short; the statistics are tested elsewhere.
  // A 3-geometry study with 4 samples each: its thread independence is checked with the rest.
  std::vector<std::string> Small() const {
    return {"monte_carlo.samples=16", "guidance.procedures=[\"3\", \"rule\"]",
            "report.geometry_points=3", "report.geometry_mc_samples=4"};
  }
  fs::path tmp_;
};

TEST_F(CircumlunarReportTest, WritesTheIssueKeysAndIsThreadIndependent) {
  const fs::path a = tmp_ / "a", b = tmp_ / "b";
  ASSERT_EQ(testing::RunScenario("configs/levine1963.yaml", Small(), a.string(), 1), 0);
  ASSERT_EQ(testing::RunScenario("configs/levine1963.yaml", Small(), b.string(), 2), 0);
  for (const char* f : {"results.json", "tables.md", "tables.csv", "tables.tex"}) {
    ASSERT_TRUE(fs::exists(a / f)) << f;
    EXPECT_EQ(Slurp(a / f), Slurp(b / f)) << f << " differs between 1 and 2 threads";
  }
  const nlohmann::json j = nlohmann::json::parse(Slurp(a / "results.json"));
  ASSERT_EQ(j["procedures"].size(), 2u);
  EXPECT_EQ(j["procedures"][0]["id"], "3");
  EXPECT_EQ(j["procedures"][1]["id"], "rule");
  for (const auto& p : j["procedures"]) {
    for (const char* k :
         {"perfect_corrections_mph", "corrections_rms_mph", "corrections_rms_mc_mph"}) {
      ASSERT_TRUE(p.contains(k)) << k;
      EXPECT_EQ(p[k].size(), 6u) << k;
    }
    double sum = 0.0, sum_mc = 0.0;
    for (int k = 0; k < 6; ++k) {
      sum += p["corrections_rms_mph"][k].get<double>();
      sum_mc += p["corrections_rms_mc_mph"][k].get<double>();
    }
    // The totals are the sums of the per-point RMS (the report's stated definition).
    EXPECT_NEAR(p["total_rms_mph"].get<double>(), sum, 1e-9 * sum);
    EXPECT_NEAR(p["total_rms_mc_mph"].get<double>(), sum_mc, 1e-9 * sum_mc);
    for (const char* k :
         {"perigee_time_h", "perigee_radius_mi", "radial_velocity_mph", "heading_error_deg",
          "range_to_target_mi", "inclination_deg", "perigee_lat_deg", "perigee_lon_deg"}) {
      EXPECT_TRUE(p["terminal"].contains(k)) << k;
      EXPECT_TRUE(p["terminal"].contains(std::string(k) + "_mc")) << k;
    }
  }
  // The rule is reported on both sides of its threshold with a probability in [0, 1].
  ASSERT_TRUE(j.contains("rule"));
  const double p = j["rule"]["p_position_linear"].get<double>();
  EXPECT_GE(p, 0.0);
  EXPECT_LE(p, 1.0);
  // Issue 14: the geometry given, the conditioning of points 4-6 (the default is not flagged:
  // geometry test) and the study's rows, in increasing alpha0 inside the swept band.
  EXPECT_EQ(j["reference"]["geometry_input"], "perigee_to_site_angle");
  EXPECT_NEAR(j["reference"]["alpha0_deg"].get<double>(), 43.9, 1e-5);
  ASSERT_EQ(j["conditioning"]["points"].size(), 3u);
  EXPECT_FALSE(j["conditioning"]["any_flagged"].get<bool>());
  const auto& g = j["geometry_study"];
  ASSERT_EQ(g["points"].size(), 3u);
  double prev = g["band"]["lo_deg"].get<double>();
  for (const auto& q : g["points"]) {
    ASSERT_TRUE(q["ok"].get<bool>()) << q.dump();
    EXPECT_GT(q["alpha0_deg"].get<double>(), prev);
    prev = q["alpha0_deg"].get<double>();
    EXPECT_EQ(q["linear_rms_mph"].size(), 3u);
    EXPECT_EQ(q["mc_over_linear"].size(), 3u);
  }
  EXPECT_LT(prev, g["band"]["hi_deg"].get<double>());
  EXPECT_NE(Slurp(a / "index.html").find("Conditioning: the angle r0 -&gt; r_L"),
            std::string::npos);
}

TEST_F(CircumlunarReportTest, SiUnitsConvertTheTables) {
  const fs::path a = tmp_ / "imp", b = tmp_ / "si";
  std::vector<std::string> o = {"monte_carlo.samples=0", "guidance.procedures=[\"1\"]",
                                "report.geometry_points=0"};
  ASSERT_EQ(testing::RunScenario("configs/levine1963.yaml", o, a.string()), 0);
  o.push_back("report.units=si");
  ASSERT_EQ(testing::RunScenario("configs/levine1963.yaml", o, b.string()), 0);
  const nlohmann::json j = nlohmann::json::parse(Slurp(b / "results.json"));
  const double mph = j["procedures"][0]["corrections_rms_mph"][0].get<double>();
  // Table 2, point 1, linear RMS printed with 2 decimals: in m/s it is mph * 0.44704 (exact:
  // 1609.344 m / 3600 s).
  const std::string md = Slurp(b / "tables.md");
  const double mps = mph * c::kKmPerStatuteMile * c::kMetersPerKm / c::kSecondsPerHour;
  EXPECT_NE(md.find(fmt::format("| {:.2f} |", mps)), std::string::npos) << mps;
  EXPECT_NE(md.find("(m/s)"), std::string::npos);
  EXPECT_EQ(Slurp(a / "tables.md").find("(m/s)"), std::string::npos);
}

TEST_F(CircumlunarReportTest, BadInputExitsTwoAndWritesNothing) {
  const fs::path d = tmp_ / "bad";
  EXPECT_EQ(testing::RunScenario("configs/levine1963.yaml", {"report.units=furlongs"}, d.string()),
            2);
  EXPECT_FALSE(fs::exists(d));
}

}  // namespace
}  // namespace lincov
