// Tests of the Mars approach schema (lincov/mars_approach/mars_approach_config.h), written with
// the config toolkit: the same error dialect as the lunar return (duplicate keys refused, a bad
// `--set` named as such, "did you mean"), and the shipped file's values.
#include "lincov/mars_approach/mars_approach_config.h"

#include <gtest/gtest.h>

#include <string>
#include <vector>

namespace lincov {
namespace {

constexpr char kConfig[] = "configs/hamer1972.yaml";

std::string Message(const std::string& text, const std::vector<std::string>& overrides = {}) {
  try {
    (void)LoadMarsApproachConfigFromString(text, "m.yaml", overrides);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "no error";
}

TEST(MarsApproachConfigSchema, LoadsTheShippedFile) {
  const MarsApproachConfig cfg = LoadMarsApproachConfig(kConfig);
  EXPECT_EQ(cfg.source_path, kConfig);
  EXPECT_EQ(cfg.mars_radius_km, 3388.0);
  EXPECT_EQ(cfg.t_p_days, (std::vector<double>{2.2, 0.5}));
  EXPECT_EQ(cfg.orientation_source, "transfer");
  EXPECT_EQ(cfg.samples, 2000);
  EXPECT_EQ(cfg.seed, 1972u);
  EXPECT_FALSE(cfg.sun_third_body);
}

TEST(MarsApproachConfigSchema, DuplicateKeyIsRefused) {
  EXPECT_EQ(Message("scenario: mars_approach\nmidcourse:\n  dv_sigma_mps: 2\n"
                    "  dv_sigma_mps: 3\n"),
            "m.yaml:4:3: midcourse.dv_sigma_mps: expected each key once, found duplicate key "
            "'dv_sigma_mps' (first at line 3)");
  EXPECT_EQ(Message("scenario: mars_approach\nscenario: mars_approach\n"),
            "m.yaml:2:1: scenario: expected each key once, found duplicate key 'scenario' (first "
            "at line 1)");
}

TEST(MarsApproachConfigSchema, BadOverrideNamesTheOverride) {
  EXPECT_EQ(Message("scenario: mars_approach\n", {"guidance.lambda_deg=abc"}),
            "--set guidance.lambda_deg: expected a number in [-180, 180] deg, found 'abc'");
  EXPECT_EQ(Message("scenario: mars_approach\n", {"monte_carlo.samples=5"}),
            "--set monte_carlo.samples: expected an integer in [10, 1000000], found 5");
  // A cross-field rule broken by an override is blamed on it, not on the file.
  EXPECT_EQ(Message("scenario: mars_approach\n", {"sweep.t_p_days=12"}),
            "--set sweep.t_p_days: expected a time before periapsis < "
            "midcourse.days_before_periapsis (10 days), found 12 days");
}

TEST(MarsApproachConfigSchema, UnknownKeyGetsDidYouMean) {
  EXPECT_EQ(Message("scenario: mars_approach\nguidance:\n  theta_deg: 90\n"),
            "m.yaml:3:3: guidance.theta_deg: unknown key 'theta_deg' (did you mean "
            "'theta_n_deg'?)");
  EXPECT_EQ(Message("scenario: mars_approach\n", {"dynamics.sun_third_bdy=true"}),
            "--set dynamics.sun_third_bdy: unknown key 'sun_third_bdy' (did you mean "
            "'sun_third_body'?)");
}

TEST(MarsApproachConfigSchema, EpochsAndOrder) {
  EXPECT_EQ(
      Message("scenario: mars_approach\norientation:\n  arrival_utc: \"1971-05-01T00:00:00\"\n"),
      "m.yaml:3:16: orientation.arrival_utc: expected a date after "
      "orientation.departure_utc ('1971-05-30T22:23:00'), found '1971-05-01T00:00:00'");
  EXPECT_NE(Message("scenario: mars_approach\norientation:\n  departure_utc: 1971-13-40\n")
                .find("m.yaml:3:18: orientation.departure_utc: expected"),
            std::string::npos);
  // The explicit orientation does not use the dates.
  EXPECT_EQ(Message("scenario: mars_approach\norientation:\n  source: explicit\n"
                    "  arrival_utc: \"1971-05-01T00:00:00\"\n"),
            "no error");
}

}  // namespace
}  // namespace lincov
