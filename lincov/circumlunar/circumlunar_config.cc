#include "lincov/circumlunar/circumlunar_config.h"

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <stdexcept>

#include "models/constants.h"

namespace lincov {
namespace {

namespace c = lincov::constants;
constexpr double kKmPerFoot = 0.0003048;  // exact (international foot)

std::string Where(const std::string& src, const YAML::Node& n) {
  const YAML::Mark m = n.Mark();
  if (m.line < 0) return src;
  return fmt::format("{}:{}:{}", src, m.line + 1, m.column + 1);
}

std::string Describe(const YAML::Node& n) {
  if (!n.IsDefined() || n.IsNull()) return "null";
  if (n.IsMap()) return "a mapping";
  if (n.IsSequence()) return "a list";
  return "'" + n.Scalar() + "'";
}

struct Reader {
  std::string src;
  void Keys(const YAML::Node& map, const std::string& path, const std::set<std::string>& known) {
    if (!map.IsMap())
      throw ConfigError(Where(src, map), path, "expected a mapping, found " + Describe(map));
    for (const auto& kv : map) {
      const std::string k = kv.first.as<std::string>();
      if (!known.count(k)) {
        std::string list;
        for (const auto& s : known) list += (list.empty() ? "" : ", ") + s;
        throw ConfigError(Where(src, kv.first), path.empty() ? k : path + "." + k,
                          "expected one of " + list + ", found unknown key '" + k + "'");
      }
    }
  }
  double Number(const YAML::Node& n, const std::string& path, double lo, double hi,
                const std::string& what) {
    double x = 0.0;
    const bool quoted = n.Tag() == "!";
    if (!n.IsScalar() || quoted || !YAML::convert<double>::decode(n, x)) {
      throw ConfigError(Where(src, n), path, "expected " + what + ", found " + Describe(n));
    }
    if (!(x >= lo && x <= hi)) {
      throw ConfigError(Where(src, n), path, "expected " + what + ", found " + n.Scalar());
    }
    return x;
  }
  void Read(const YAML::Node& m, const std::string& sec, const char* key, double* out, double lo,
            double hi, const std::string& what) {
    if (m[key]) *out = Number(m[key], sec + "." + key, lo, hi, what);
  }
  // A number read by Read() that must be whole.
  double Integer(const YAML::Node& m, const std::string& path, double v) {
    if (v != std::floor(v)) {
      const std::string key = path.substr(path.rfind('.') + 1);
      throw ConfigError(Where(src, m[key]), path, "expected an integer, found " + Describe(m[key]));
    }
    return v;
  }
  // A list of three non-negative numbers (altitude, range, track).
  void Triple(const YAML::Node& m, const std::string& sec, const char* key, double* out, double hi,
              const std::string& what) {
    const YAML::Node n = m[key];
    if (!n) return;
    const std::string path = sec + "." + key;
    if (!n.IsSequence() || n.size() != 3) {
      throw ConfigError(Where(src, n), path,
                        "expected a list of 3 (altitude, range, track), found " + Describe(n));
    }
    for (std::size_t i = 0; i < 3; ++i)
      out[i] = Number(n[i], fmt::format("{}[{}]", path, i), 0.0, hi, what);
  }
  std::string Text(const YAML::Node& n, const std::string& path) {
    if (!n.IsScalar())
      throw ConfigError(Where(src, n), path, "expected a string, found " + Describe(n));
    return n.Scalar();
  }
};

// Applies "a.b=value" to the tree (mapping keys only).
void ApplyOverride(YAML::Node root, const std::string& text) {
  const auto [key, value] = SplitOverride(text);
  const std::vector<ConfigPathElement> path = ParseConfigPath(key);
  YAML::Node node = root;
  for (std::size_t i = 0; i + 1 < path.size(); ++i) {
    if (!path[i].indices.empty())
      throw ConfigError("--set " + key, "", "expected a path of mapping keys, found an index");
    if (!node[path[i].key] || !node[path[i].key].IsMap()) {
      throw ConfigError("--set " + key, path[i].key, "expected an existing section, found none");
    }
    YAML::Node child = node[path[i].key];
    node.reset(child);  // not "node = ...": that assigns through the reference into root
  }
  try {
    node[path.back().key] = YAML::Load(value);
  } catch (const YAML::Exception& e) {
    throw ConfigError("--set " + key, "", std::string("expected a YAML value, found ") + e.what());
  }
}

CircumlunarConfig Validate(const YAML::Node& root, const std::string& src) {
  Reader r{src};
  r.Keys(root, "",
         {"scenario", "name", "reference", "points", "guidance", "initial_errors", "navigation",
          "monte_carlo", "report", "dynamics"});
  CircumlunarConfig cfg;
  cfg.source_path = src;
  if (!root["scenario"] || r.Text(root["scenario"], "scenario") != "circumlunar") {
    throw ConfigError(Where(src, root["scenario"] ? root["scenario"] : root), "scenario",
                      "expected 'circumlunar', found " + Describe(root["scenario"]));
  }
  if (root["name"]) cfg.name = r.Text(root["name"], "name");
  if (const YAML::Node m = root["reference"]) {
    r.Keys(m, "reference",
           {"epoch_utc", "parking_orbit_altitude_km", "perilune_altitude_km",
            "vacuum_perigee_altitude_km", "landing_latitude_deg", "landing_longitude_deg",
            "tli_speed_guess_kms", "entry_range_angle_guess_rad"});
    auto& x = cfg.reference;
    if (m["epoch_utc"]) x.epoch_utc = r.Text(m["epoch_utc"], "reference.epoch_utc");
    r.Read(m, "reference", "parking_orbit_altitude_km", &x.parking_orbit_altitude_km, 100.0, 2000.0,
           "km in [100, 2000]");
    r.Read(m, "reference", "perilune_altitude_km", &x.perilune_altitude_km, 10.0, 20000.0,
           "km in [10, 20000]");
    r.Read(m, "reference", "vacuum_perigee_altitude_km", &x.vacuum_perigee_altitude_km, 0.0,
           c::kEntryRadius - c::kRadiusEarth, "km in [0, 121.863] (below entry)");
    r.Read(m, "reference", "landing_latitude_deg", &x.landing_latitude_deg, -90.0, 90.0,
           "deg in [-90, 90]");
    r.Read(m, "reference", "landing_longitude_deg", &x.landing_longitude_deg, -180.0, 360.0,
           "deg in [-180, 360]");
    r.Read(m, "reference", "tli_speed_guess_kms", &x.tli_speed_guess_kms, 10.5, 11.2,
           "km/s in [10.5, 11.2]");
    r.Read(m, "reference", "entry_range_angle_guess_rad", &x.entry_range_angle_guess_rad, 0.0, 3.0,
           "rad in [0, 3]");
  }
  if (const YAML::Node m = root["points"]) {
    r.Keys(m, "points",
           {"point1_after_tli_h", "point3_before_perilune_h", "point5_after_soi_exit_h",
            "point6_before_entry_h"});
    auto& x = cfg.points;
    r.Read(m, "points", "point1_after_tli_h", &x.point1_after_tli_h, 0.1, 40.0, "h in [0.1, 40]");
    r.Read(m, "points", "point3_before_perilune_h", &x.point3_before_perilune_h, 0.1, 2.0,
           "h in [0.1, 2] (the seed: within 2 h)");
    r.Read(m, "points", "point5_after_soi_exit_h", &x.point5_after_soi_exit_h, 0.1, 40.0,
           "h in [0.1, 40]");
    r.Read(m, "points", "point6_before_entry_h", &x.point6_before_entry_h, 1.0, 40.0,
           "h in [1, 40]");
  }
  if (const YAML::Node m = root["guidance"]) {
    r.Keys(m, "guidance",
           {"procedures", "rule_threshold_mph", "time_coefficient", "time_coefficient_units",
            "reentry_speed_ratio"});
    auto& x = cfg.guidance;
    if (const YAML::Node p = m["procedures"]) {
      if (!p.IsSequence() || p.size() == 0) {
        throw ConfigError(Where(src, p), "guidance.procedures",
                          "expected a non-empty list, found " + Describe(p));
      }
      x.procedures.clear();
      for (std::size_t i = 0; i < p.size(); ++i) {
        const std::string id = r.Text(p[i], fmt::format("guidance.procedures[{}]", i));
        if (id != "1" && id != "2" && id != "3" && id != "4" && id != "rule") {
          throw ConfigError(Where(src, p[i]), fmt::format("guidance.procedures[{}]", i),
                            "expected one of 1, 2, 3, 4, rule, found '" + id + "'");
        }
        x.procedures.push_back(id);
      }
    }
    r.Read(m, "guidance", "rule_threshold_mph", &x.rule_threshold_mph, 0.0, 1e4, "mph in [0, 1e4]");
    r.Read(m, "guidance", "time_coefficient", &x.time_coefficient, 0.0, 1.0, "a number in [0, 1]");
    r.Read(m, "guidance", "reentry_speed_ratio", &x.reentry_speed_ratio, 1.0, 100.0,
           "a ratio in [1, 100]");
    if (m["time_coefficient_units"]) {
      const YAML::Node u = m["time_coefficient_units"];
      x.time_coefficient_units = r.Text(u, "guidance.time_coefficient_units");
      const std::set<std::string> ok = {"s/ft^2", "h/mi^2", "s/km^2", "h/km^2"};
      if (!ok.count(x.time_coefficient_units)) {
        throw ConfigError(Where(src, u), "guidance.time_coefficient_units",
                          "expected one of h/km^2, h/mi^2, s/ft^2, s/km^2, found '" +
                              x.time_coefficient_units + "'");
      }
    }
  }
  if (const YAML::Node m = root["initial_errors"]) {
    r.Keys(m, "initial_errors",
           {"deviation_position_mi", "uncertainty_position_mi", "deviation_velocity_mph",
            "uncertainty_velocity_mph", "scale"});
    auto& x = cfg.initial_errors;
    r.Triple(m, "initial_errors", "deviation_position_mi", x.deviation_position_mi, 1e4,
             "miles in [0, 1e4]");
    r.Triple(m, "initial_errors", "uncertainty_position_mi", x.uncertainty_position_mi, 1e4,
             "miles in [0, 1e4]");
    r.Triple(m, "initial_errors", "deviation_velocity_mph", x.deviation_velocity_mph, 1e4,
             "mph in [0, 1e4]");
    r.Triple(m, "initial_errors", "uncertainty_velocity_mph", x.uncertainty_velocity_mph, 1e4,
             "mph in [0, 1e4]");
    r.Read(m, "initial_errors", "scale", &x.scale, 0.0, 1e3, "a factor in [0, 1000]");
  }
  if (const YAML::Node m = root["navigation"]) {
    r.Keys(m, "navigation",
           {"sextant_arcsec", "earth_horizon_mi", "moon_horizon_mi", "sighting_interval_h",
            "first_sighting_h", "quiet_after_correction_h", "last_sighting_before_perigee_h",
            "min_star_horizon_deg", "max_star_horizon_deg", "min_sun_angle_deg",
            "correction_magnitude", "correction_angle_rad", "measurement_magnitude",
            "measurement_angle_rad"});
    auto& x = cfg.navigation;
    r.Read(m, "navigation", "sextant_arcsec", &x.sextant_arcsec, 1e-3, 3600.0,
           "arcsec in [0.001, 3600]");
    r.Read(m, "navigation", "earth_horizon_mi", &x.earth_horizon_mi, 0.0, 100.0,
           "miles in [0, 100]");
    r.Read(m, "navigation", "moon_horizon_mi", &x.moon_horizon_mi, 0.0, 100.0, "miles in [0, 100]");
    r.Read(m, "navigation", "sighting_interval_h", &x.sighting_interval_h, 0.05, 24.0,
           "h in [0.05, 24]");
    r.Read(m, "navigation", "first_sighting_h", &x.first_sighting_h, 0.0, 100.0, "h in [0, 100]");
    r.Read(m, "navigation", "quiet_after_correction_h", &x.quiet_after_correction_h, 0.0, 24.0,
           "h in [0, 24]");
    r.Read(m, "navigation", "last_sighting_before_perigee_h", &x.last_sighting_before_perigee_h,
           0.0, 48.0, "h in [0, 48]");
    r.Read(m, "navigation", "min_star_horizon_deg", &x.min_star_horizon_deg, 0.0, 180.0,
           "deg in [0, 180]");
    r.Read(m, "navigation", "max_star_horizon_deg", &x.max_star_horizon_deg, 0.0, 180.0,
           "deg in [0, 180]");
    if (x.max_star_horizon_deg <= x.min_star_horizon_deg) {
      throw ConfigError(Where(src, m), "navigation.max_star_horizon_deg",
                        fmt::format("expected more than min_star_horizon_deg ({}), found {}",
                                    x.min_star_horizon_deg, x.max_star_horizon_deg));
    }
    r.Read(m, "navigation", "min_sun_angle_deg", &x.min_sun_angle_deg, 0.0, 90.0, "deg in [0, 90]");
    r.Read(m, "navigation", "correction_magnitude", &x.correction_magnitude, 0.0, 0.5,
           "a fraction in [0, 0.5]");
    r.Read(m, "navigation", "correction_angle_rad", &x.correction_angle_rad, 0.0, 0.5,
           "rad in [0, 0.5]");
    r.Read(m, "navigation", "measurement_magnitude", &x.measurement_magnitude, 0.0, 0.5,
           "a fraction in [0, 0.5]");
    r.Read(m, "navigation", "measurement_angle_rad", &x.measurement_angle_rad, 0.0, 0.5,
           "rad in [0, 0.5]");
  }
  if (const YAML::Node m = root["monte_carlo"]) {
    r.Keys(m, "monte_carlo", {"samples", "seed", "threads"});
    auto& x = cfg.monte_carlo;
    double v = x.samples;
    r.Read(m, "monte_carlo", "samples", &v, 0.0, 1e6, "an integer in [0, 1e6]");
    x.samples = static_cast<int>(r.Integer(m, "monte_carlo.samples", v));
    v = static_cast<double>(x.seed);
    r.Read(m, "monte_carlo", "seed", &v, 0.0, 4294967295.0, "an integer in [0, 2^32)");
    x.seed = static_cast<std::uint64_t>(r.Integer(m, "monte_carlo.seed", v));
    v = x.threads;
    r.Read(m, "monte_carlo", "threads", &v, 0.0, 256.0, "an integer in [0, 256]");
    x.threads = static_cast<int>(r.Integer(m, "monte_carlo.threads", v));
  }
  if (const YAML::Node m = root["report"]) {
    r.Keys(m, "report", {"units"});
    if (m["units"]) {
      cfg.report_units = r.Text(m["units"], "report.units");
      if (cfg.report_units != "imperial" && cfg.report_units != "si") {
        throw ConfigError(Where(src, m["units"]), "report.units",
                          "expected imperial or si, found '" + cfg.report_units + "'");
      }
    }
  }
  if (const YAML::Node m = root["dynamics"]) {
    r.Keys(m, "dynamics", {"rel_tol", "abs_tol"});
    r.Read(m, "dynamics", "rel_tol", &cfg.rel_tol, 1e-15, 1e-3, "a tolerance in [1e-15, 1e-3]");
    r.Read(m, "dynamics", "abs_tol", &cfg.abs_tol, 1e-15, 1e-3, "a tolerance in [1e-15, 1e-3]");
  }
  return cfg;
}

}  // namespace

double TimeCoefficientSiPerKm2(const CircumlunarGuidanceConfig& g) {
  const double k = g.time_coefficient;
  const double mi = c::kKmPerStatuteMile;
  if (g.time_coefficient_units == "s/ft^2") return k / (kKmPerFoot * kKmPerFoot);
  if (g.time_coefficient_units == "h/mi^2") return k * c::kSecondsPerHour / (mi * mi);
  if (g.time_coefficient_units == "s/km^2") return k;
  if (g.time_coefficient_units == "h/km^2") return k * c::kSecondsPerHour;
  throw std::invalid_argument("unknown time coefficient units " + g.time_coefficient_units);
}

CircumlunarConfig LoadCircumlunarConfigFromString(const std::string& text,
                                                  const std::string& source_name,
                                                  const std::vector<std::string>& overrides) {
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::ParserException& e) {
    throw ConfigError(fmt::format("{}:{}:{}", source_name, e.mark.line + 1, e.mark.column + 1), "",
                      "expected valid YAML, found " + e.msg);
  }
  for (const std::string& o : overrides) ApplyOverride(root, o);
  return Validate(root, source_name);
}

CircumlunarConfig LoadCircumlunarConfig(const std::string& path,
                                        const std::vector<std::string>& overrides) {
  std::ifstream in(path);
  if (!in) throw ConfigError(path, "", "expected a readable file, found none");
  std::stringstream ss;
  ss << in.rdbuf();
  return LoadCircumlunarConfigFromString(ss.str(), path, overrides);
}

}  // namespace lincov
