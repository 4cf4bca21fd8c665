#pragma once
// The `scenario: circumlunar` configuration (configs/levine1963.yaml, seed 000): plain structs
// with in-class defaults (the seed's values or ours, as commented in the YAML), one strict loader.
// Errors are lincov::ConfigError with the one-line message of config_loader.h:
//   FILE:LINE:COLUMN: KEY.PATH: expected WHAT, found WHAT
// Overrides "KEY.PATH=VALUE" are applied to the YAML tree before validation.
#include <string>
#include <vector>

#include "lincov/config_loader.h"  // ConfigError, SplitOverride, ParseConfigPath

namespace lincov {

struct CircumlunarReferenceConfig {
  std::string epoch_utc{"1968-12-21T15:41:00"};  ///< TLI epoch guess (UTC)
  double parking_orbit_altitude_km{185.0};
  double perilune_altitude_km{150.0};
  double vacuum_perigee_altitude_km{38.0};
  double landing_latitude_deg{13.3};
  double landing_longitude_deg{-169.15};
  double tli_speed_guess_kms{10.95};
  double entry_range_angle_guess_rad{0.4};
};

struct CircumlunarPointsConfig {
  double point1_after_tli_h{5.0};        ///< correction 1: TLI + this
  double point3_before_perilune_h{1.5};  ///< correction 3: perilune - this (within 2 h)
  double point5_after_soi_exit_h{24.0};  ///< correction 5: SOI exit + this
  double point6_before_entry_h{12.0};    ///< correction 6: entry - this
};

struct CircumlunarGuidanceConfig {
  /// Procedures to run: "1" original, "2" adjust time, "3" improved perigee, "4" at 3 aim for 4,
  /// "rule" (sec. 8: at 3 position guidance to 4 if below rule_threshold_mph, else perilune).
  std::vector<std::string> procedures{"1", "2", "3", "4", "rule"};
  double rule_threshold_mph{20.0};
  /// Sec. 7's Delta t_p = k r_o (r_p - r'_p): k = 16e-10 in the units below.
  double time_coefficient{16e-10};
  std::string time_coefficient_units{"h/mi^2"};  ///< one of s/ft^2, h/mi^2, s/km^2, h/km^2
  double reentry_speed_ratio{16.0};
};

struct CircumlunarConfig {
  std::string source_path;
  std::string name;
  CircumlunarReferenceConfig reference;
  CircumlunarPointsConfig points;
  CircumlunarGuidanceConfig guidance;
  double rel_tol{1e-12};
  double abs_tol{1e-12};
};

/// k of sec. 7 in s/km^2 from the configured value and units.
/// @throws std::invalid_argument on unknown units (the loader rejects them first).
double TimeCoefficientSiPerKm2(const CircumlunarGuidanceConfig& g);

CircumlunarConfig LoadCircumlunarConfig(const std::string& path,
                                        const std::vector<std::string>& overrides = {});
CircumlunarConfig LoadCircumlunarConfigFromString(const std::string& text,
                                                  const std::string& source_name,
                                                  const std::vector<std::string>& overrides = {});

}  // namespace lincov
