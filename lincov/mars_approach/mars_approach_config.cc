#include "lincov/mars_approach/mars_approach_config.h"

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <functional>
#include <limits>
#include <map>
#include <sstream>

#include "models/time_scales.h"

namespace lincov {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
/// Most Monte Carlo samples accepted: guards memory against a typo (1e9).
constexpr long long kMaxSamples = 1000000;
/// A quoted scalar in a message is cut to this many characters.
constexpr std::size_t kMaxQuoted = 60;

enum class Kind { kNumber, kInteger, kUnsigned, kString, kNumberList, kUtc };

struct Field {
  Kind kind;
  double lo{-kInf}, hi{kInf};
  bool lo_open{false}, hi_open{false};
  std::string unit;
  std::function<void(MarsApproachConfig&, const YAML::Node&)> set;  // set from a checked node
  std::vector<std::string> choices{};                               // kString only
};

std::string Quote(const std::string& t) {
  std::string s = t.size() > kMaxQuoted ? t.substr(0, kMaxQuoted - 3) + "..." : t;
  for (char& c : s) {
    if (static_cast<unsigned char>(c) < 0x20) c = '?';
  }
  return "'" + s + "'";
}

bool IsQuoted(const YAML::Node& n) { return n.Tag() == "!" || n.Tag() == "tag:yaml.org,2002:str"; }

std::string Describe(const YAML::Node& n) {
  if (!n.IsDefined() || n.IsNull()) return "nothing (null)";
  if (n.IsScalar()) return (IsQuoted(n) ? "string " : "") + Quote(n.Scalar());
  if (n.IsSequence()) return fmt::format("a list of {} entries", n.size());
  return "a mapping";
}

bool ParseDouble(const YAML::Node& n, double* out) {
  if (!n.IsScalar() || IsQuoted(n)) return false;
  const std::string& s = n.Scalar();
  if (s.empty() || s.find_first_not_of("0123456789+-.eE") != std::string::npos) return false;
  char* end = nullptr;
  const double v = std::strtod(s.c_str(), &end);
  if (end != s.c_str() + s.size() || !std::isfinite(v)) return false;
  *out = v;
  return true;
}

std::string RangeText(const Field& f, const char* what) {
  const std::string u = f.unit.empty() ? "" : " " + f.unit;
  if (std::isfinite(f.lo) && std::isfinite(f.hi)) {
    return fmt::format("{} in {}{:g}, {:g}{}{}", what, f.lo_open ? "(" : "[", f.lo, f.hi,
                       f.hi_open ? ")" : "]", u);
  }
  if (std::isfinite(f.lo))
    return fmt::format("{} {} {:g}{}", what, f.lo_open ? ">" : ">=", f.lo, u);
  return std::string(what) + u;
}

bool InRange(const Field& f, double x) {
  return (f.lo_open ? x > f.lo : x >= f.lo) && (f.hi_open ? x < f.hi : x <= f.hi);
}

std::size_t EditDistance(const std::string& a, const std::string& b) {
  std::vector<std::vector<std::size_t>> d(a.size() + 1, std::vector<std::size_t>(b.size() + 1));
  for (std::size_t i = 0; i <= a.size(); ++i) d[i][0] = i;
  for (std::size_t j = 0; j <= b.size(); ++j) d[0][j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    for (std::size_t j = 1; j <= b.size(); ++j) {
      d[i][j] = std::min(
          {d[i - 1][j] + 1, d[i][j - 1] + 1, d[i - 1][j - 1] + (a[i - 1] == b[j - 1] ? 0 : 1)});
    }
  }
  return d[a.size()][b.size()];
}

template <typename M>
Field Num(M MarsApproachConfig::*member, double lo, bool lo_open, double hi, bool hi_open,
          std::string unit) {
  Field f{Kind::kNumber, lo, hi, lo_open, hi_open, std::move(unit), nullptr};
  f.set = [member](MarsApproachConfig& c, const YAML::Node& n) {
    double v = 0.0;
    ParseDouble(n, &v);
    c.*member = v;
  };
  return f;
}

/// The schema: section -> key -> field. "" is the top level.
const std::map<std::string, std::map<std::string, Field>>& Schema() {
  using C = MarsApproachConfig;
  static const std::map<std::string, std::map<std::string, Field>> schema = [] {
    std::map<std::string, std::map<std::string, Field>> s;
    Field scen{Kind::kString, -kInf, kInf, false, false, "", nullptr, {"mars_approach"}};
    scen.set = [](C&, const YAML::Node&) {};
    s[""]["scenario"] = scen;
    Field name{Kind::kString, -kInf, kInf, false, false, "", nullptr, {}};
    name.set = [](C& c, const YAML::Node& n) { c.name = n.Scalar(); };
    s[""]["name"] = name;
    for (const char* sec : {"mars", "approach", "orientation", "midcourse", "guidance", "sweep",
                            "monte_carlo", "range_determination", "dynamics"}) {
      s[""][sec] = Field{Kind::kString, 0, 0, false, false, "", nullptr, {}};  // a section
    }
    s["mars"]["radius_km"] = Num(&C::mars_radius_km, 0, true, kInf, false, "km");
    s["approach"]["periapsis_altitude_km"] =
        Num(&C::periapsis_altitude_km, 0, true, kInf, false, "km");
    s["approach"]["sphere_of_influence_km"] = Num(&C::soi_radius_km, 0, true, kInf, false, "km");
    s["approach"]["t_soi_days"] = Num(&C::t_soi_days, 0, true, kInf, false, "days");
    Field src{Kind::kString, -kInf, kInf, false, false, "", nullptr, {"transfer", "explicit"}};
    src.set = [](C& c, const YAML::Node& n) { c.orientation_source = n.Scalar(); };
    s["orientation"]["source"] = src;
    Field dep{Kind::kUtc, -kInf, kInf, false, false, "", nullptr, {}};
    dep.set = [](C& c, const YAML::Node& n) { c.departure_utc = n.Scalar(); };
    s["orientation"]["departure_utc"] = dep;
    Field arr = dep;
    arr.set = [](C& c, const YAML::Node& n) { c.arrival_utc = n.Scalar(); };
    s["orientation"]["arrival_utc"] = arr;
    s["orientation"]["sun_out_of_plane_deg"] =
        Num(&C::sun_out_of_plane_deg, -90, false, 90, false, "deg");
    s["orientation"]["asymptote_ra_deg"] =
        Num(&C::asymptote_ra_deg, -360, false, 360, false, "deg");
    s["orientation"]["asymptote_dec_deg"] =
        Num(&C::asymptote_dec_deg, -90, false, 90, false, "deg");
    s["orientation"]["sun_ra_deg"] = Num(&C::sun_ra_deg, -360, false, 360, false, "deg");
    s["orientation"]["sun_dec_deg"] = Num(&C::sun_dec_deg, -90, false, 90, false, "deg");
    s["orientation"]["parking_altitude_km"] =
        Num(&C::parking_altitude_km, 0, true, kInf, false, "km");
    s["midcourse"]["days_before_periapsis"] =
        Num(&C::midcourse_days_before_periapsis, 0, true, kInf, false, "days");
    s["midcourse"]["dv_sigma_mps"] = Num(&C::dv_sigma_mps, 0, false, kInf, false, "m/s");
    s["midcourse"]["pointing_in_plane_sigma_deg"] =
        Num(&C::pointing_in_plane_sigma_deg, 0, false, 90, true, "deg");
    s["midcourse"]["pointing_out_of_plane_sigma_deg"] =
        Num(&C::pointing_out_of_plane_sigma_deg, 0, false, 90, true, "deg");
    Field tp{Kind::kNumberList, 0, kInf, true, false, "days", nullptr, {}};
    tp.set = [](C& c, const YAML::Node& n) {
      c.t_p_days.clear();
      for (const auto& e : n) {
        double v = 0;
        ParseDouble(e, &v);
        c.t_p_days.push_back(v);
      }
    };
    s["guidance"]["t_p_days"] = tp;
    s["guidance"]["theta_n_deg"] = Num(&C::theta_n_deg, 0, true, 180, true, "deg");
    s["guidance"]["delta_n_deg"] = Num(&C::delta_n_deg, -90, false, 90, false, "deg");
    s["guidance"]["lambda_deg"] = Num(&C::lambda_deg, -180, false, 180, false, "deg");
    s["guidance"]["sigma_theta_arcsec"] =
        Num(&C::sigma_theta_arcsec, 0, false, kInf, false, "arcsec");
    s["guidance"]["sigma_radius_km"] = Num(&C::sigma_radius_km, 0, false, kInf, false, "km");
    s["guidance"]["sigma_alpha_arcsec"] =
        Num(&C::sigma_alpha_arcsec, 0, false, kInf, false, "arcsec");
    s["guidance"]["cutoff_sigma_mps"] = Num(&C::cutoff_sigma_mps, 0, false, kInf, false, "m/s");
    s["sweep"]["t_p_days"] = Num(&C::sweep_t_p_days, 0, true, kInf, false, "days");
    s["sweep"]["theta_half_width_deg"] =
        Num(&C::theta_sweep_half_width_deg, 0, true, 89, false, "deg");
    s["sweep"]["theta_step_deg"] = Num(&C::theta_sweep_step_deg, 0, true, 10, false, "deg");
    s["sweep"]["delta_step_deg"] = Num(&C::delta_sweep_step_deg, 0, true, 30, false, "deg");
    s["sweep"]["allowable_factor"] = Num(&C::allowable_factor, 1, true, kInf, false, "");
    Field samples{Kind::kInteger, 10, static_cast<double>(kMaxSamples), false, false, "",
                  nullptr,        {}};
    samples.set = [](C& c, const YAML::Node& n) { c.samples = std::stoi(n.Scalar()); };
    s["monte_carlo"]["samples"] = samples;
    Field seed{Kind::kUnsigned, 0, kInf, false, false, "", nullptr, {}};
    seed.set = [](C& c, const YAML::Node& n) { c.seed = std::stoull(n.Scalar()); };
    s["monte_carlo"]["seed"] = seed;
    s["range_determination"]["days_from_earth"] =
        Num(&C::days_from_earth, 0, true, kInf, false, "days");
    s["range_determination"]["sigma_a_arcsec"] =
        Num(&C::sigma_a_arcsec, 0, false, kInf, false, "arcsec");
    s["range_determination"]["sigma_bc_arcsec"] =
        Num(&C::sigma_bc_arcsec, 0, false, kInf, false, "arcsec");
    s["dynamics"]["rel_tol"] = Num(&C::rel_tol, 0, true, 1e-3, false, "");
    s["dynamics"]["abs_tol"] = Num(&C::abs_tol, 0, true, 1e-3, false, "");
    Field sun{Kind::kString, -kInf, kInf, false, false, "", nullptr, {"true", "false"}};
    sun.set = [](C& c, const YAML::Node& n) { c.sun_third_body = n.Scalar() == "true"; };
    s["dynamics"]["sun_third_body"] = sun;
    return s;
  }();
  return schema;
}

class Loader {
 public:
  explicit Loader(std::string source) : source_(std::move(source)) {}
  std::vector<std::pair<std::string, std::string>> overrides;  // canonical path, raw key

  [[noreturn]] void Fail(const std::string& path, const YAML::Mark& mark,
                         const std::string& detail) const {
    for (auto it = overrides.rbegin(); it != overrides.rend(); ++it) {
      if (path == it->first || path.rfind(it->first + ".", 0) == 0) {
        throw ConfigError("--set " + it->second, path == it->first ? "" : path, detail);
      }
    }
    if (mark.is_null()) throw ConfigError(source_ + ":1:1", path, detail);
    throw ConfigError(fmt::format("{}:{}:{}", source_, mark.line + 1, mark.column + 1), path,
                      detail);
  }

  void CheckKeys(const YAML::Node& map, const std::string& section, const std::string& path) {
    const auto& known = Schema().at(section);
    for (const auto& kv : map) {
      const std::string key = kv.first.Scalar();
      if (known.count(key) == 0) {
        std::string best;
        std::size_t best_d = 1000;
        std::vector<std::string> names;
        for (const auto& [k, f] : known) {
          names.push_back(k);
          const std::size_t d = EditDistance(key, k);
          if (d < best_d) best_d = d, best = k;
        }
        const std::string p = path.empty() ? key : path + "." + key;
        if (best_d <= std::max<std::size_t>(2, key.size() / 3)) {
          Fail(p, kv.first.Mark(),
               fmt::format("expected a known key, found unknown key {} (did "
                           "you mean '{}'?)",
                           Quote(key), best));
        }
        std::string all;
        for (const auto& nm : names) all += (all.empty() ? "" : ", ") + nm;
        Fail(p, kv.first.Mark(),
             fmt::format("expected one of {}, found unknown key {}", all, Quote(key)));
      }
    }
  }

  void Apply(const Field& f, const YAML::Node& n, const std::string& path,
             MarsApproachConfig* cfg) {
    switch (f.kind) {
      case Kind::kNumber: {
        double v = 0;
        if (!ParseDouble(n, &v))
          Fail(path, n.Mark(), RangeText(f, "expected a number") + ", found " + Describe(n));
        if (!InRange(f, v))
          Fail(path, n.Mark(), RangeText(f, "expected a number") + ", found " + Describe(n));
        break;
      }
      case Kind::kInteger:
      case Kind::kUnsigned: {
        const bool ok = n.IsScalar() && !IsQuoted(n) && !n.Scalar().empty() &&
                        n.Scalar().find_first_not_of("0123456789") == std::string::npos &&
                        n.Scalar().size() < 19;
        const char* what =
            f.kind == Kind::kInteger ? "expected an integer" : "expected an unsigned integer";
        if (!ok) Fail(path, n.Mark(), RangeText(f, what) + ", found " + Describe(n));
        const double v = std::strtod(n.Scalar().c_str(), nullptr);
        if (!InRange(f, v)) Fail(path, n.Mark(), RangeText(f, what) + ", found " + Describe(n));
        break;
      }
      case Kind::kString: {
        if (!n.IsScalar() || n.IsNull())
          Fail(path, n.Mark(), "expected a string, found " + Describe(n));
        if (!f.choices.empty() &&
            std::find(f.choices.begin(), f.choices.end(), n.Scalar()) == f.choices.end()) {
          std::string all;
          for (const auto& c : f.choices) all += (all.empty() ? "'" : ", '") + c + "'";
          Fail(path, n.Mark(), fmt::format("expected one of {}, found {}", all, Describe(n)));
        }
        break;
      }
      case Kind::kUtc: {
        if (!n.IsScalar())
          Fail(path, n.Mark(), "expected a UTC date YYYY-MM-DDTHH:MM:SS, found " + Describe(n));
        try {
          (void)models::UtcIsoToTdbSeconds(n.Scalar());
        } catch (const std::exception& e) {
          Fail(path, n.Mark(),
               fmt::format("expected a UTC date YYYY-MM-DDTHH:MM:SS, found {} ({})", Describe(n),
                           e.what()));
        }
        break;
      }
      case Kind::kNumberList: {
        if (!n.IsSequence() || n.size() == 0) {
          Fail(path, n.Mark(),
               RangeText(f, "expected a non-empty list of numbers") + ", found " + Describe(n));
        }
        for (std::size_t i = 0; i < n.size(); ++i) {
          double v = 0;
          const std::string p = fmt::format("{}[{}]", path, i);
          if (!ParseDouble(n[i], &v) || !InRange(f, v)) {
            Fail(p, n[i].Mark(), RangeText(f, "expected a number") + ", found " + Describe(n[i]));
          }
        }
        break;
      }
    }
    f.set(*cfg, n);
  }

  MarsApproachConfig Load(YAML::Node root) {
    MarsApproachConfig cfg;
    if (!root.IsMap())
      Fail("", root.Mark(), "expected a mapping of sections, found " + Describe(root));
    CheckKeys(root, "", "");
    if (!root["scenario"])
      Fail("scenario", root.Mark(), "expected 'mars_approach', found nothing (missing key)");
    for (const auto& kv : root) {
      const std::string key = kv.first.Scalar();
      const Field& f = Schema().at("").at(key);
      if (Schema().count(key)) {  // a section
        const YAML::Node sec = kv.second;
        if (!sec.IsMap()) Fail(key, sec.Mark(), "expected a mapping, found " + Describe(sec));
        CheckKeys(sec, key, key);
        for (const auto& e : sec) {
          const std::string k = e.first.Scalar();
          Apply(Schema().at(key).at(k), e.second, key + "." + k, &cfg);
        }
      } else {
        Apply(f, kv.second, key, &cfg);
      }
    }
    // Cross-field rules.
    for (std::size_t i = 0; i < cfg.t_p_days.size(); ++i) {
      if (!(cfg.t_p_days[i] < cfg.midcourse_days_before_periapsis)) {
        Fail(fmt::format("guidance.t_p_days[{}]", i), root["guidance"]["t_p_days"][i].Mark(),
             fmt::format("expected a time before periapsis < midcourse.days_before_periapsis "
                         "({:g} days), found {:g}",
                         cfg.midcourse_days_before_periapsis, cfg.t_p_days[i]));
      }
    }
    if (!(cfg.sweep_t_p_days < cfg.midcourse_days_before_periapsis)) {
      Fail("sweep.t_p_days", root["sweep"]["t_p_days"].Mark(),
           fmt::format("expected a number < midcourse.days_before_periapsis ({:g}), found {:g}",
                       cfg.midcourse_days_before_periapsis, cfg.sweep_t_p_days));
    }
    if (cfg.orientation_source == "transfer" && !(models::UtcIsoToTdbSeconds(cfg.arrival_utc) >
                                                  models::UtcIsoToTdbSeconds(cfg.departure_utc))) {
      Fail("orientation.arrival_utc", root["orientation"]["arrival_utc"].Mark(),
           fmt::format("expected a date after departure_utc ({}), found '{}'", cfg.departure_utc,
                       cfg.arrival_utc));
    }
    return cfg;
  }

 private:
  std::string source_;
};

YAML::Node ParseYaml(const std::string& text, const std::string& source) {
  try {
    return YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw ConfigError(fmt::format("{}:{}:{}", source, e.mark.line + 1, e.mark.column + 1), "",
                      "expected valid YAML, found a syntax error (" + e.msg + ")");
  }
}

}  // namespace

MarsApproachConfig LoadMarsApproachConfigFromString(const std::string& yaml_text,
                                                    const std::string& source_name,
                                                    const std::vector<std::string>& overrides) {
  Loader loader(source_name);
  YAML::Node root = ParseYaml(yaml_text, source_name);
  for (const std::string& o : overrides) {
    const auto [key, value] = SplitOverride(o);
    const std::vector<ConfigPathElement> path = ParseConfigPath(key);
    if (path.size() > 2 || !path.back().indices.empty() || !path.front().indices.empty()) {
      throw ConfigError("--set " + key, "", "expected KEY or SECTION.KEY, found " + Quote(key));
    }
    const std::string section = path.size() == 2 ? path[0].key : "";
    const std::string leaf = path.back().key;
    const auto& schema = Schema();
    if (schema.count(section) == 0 || schema.at(section).count(leaf) == 0 ||
        (section.empty() && schema.count(leaf))) {
      throw ConfigError("--set " + key, "", "expected a known key, found " + Quote(key));
    }
    YAML::Node value_node = ParseYaml(value, "--set " + key);
    if (!root.IsMap()) root = YAML::Node(YAML::NodeType::Map);
    if (section.empty()) {
      root[leaf] = value_node;
    } else {
      if (!root[section] || !root[section].IsMap()) root[section] = YAML::Node(YAML::NodeType::Map);
      root[section][leaf] = value_node;
    }
    loader.overrides.emplace_back(section.empty() ? leaf : section + "." + leaf, key);
  }
  MarsApproachConfig cfg = loader.Load(root);
  cfg.source_path = source_name;
  return cfg;
}

MarsApproachConfig LoadMarsApproachConfig(const std::string& path,
                                          const std::vector<std::string>& overrides) {
  std::ifstream in(path);
  if (!in) throw ConfigError(path, "", "expected a readable file, found none");
  std::stringstream ss;
  ss << in.rdbuf();
  return LoadMarsApproachConfigFromString(ss.str(), path, overrides);
}

}  // namespace lincov
