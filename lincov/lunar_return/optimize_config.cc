#include "lincov/lunar_return/optimize_config.h"

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include <filesystem>
#include <limits>
#include <map>
#include <regex>
#include <stdexcept>

#include "lincov/config/schema.h"
#include "lincov/lunar_return/config_loader.h"

namespace lincov {
namespace {

using namespace config;  // the toolkit's schema readers (lincov/config/schema.h)

/// Largest enumerated observation count of one block (a typo guard, as the scenario's).
constexpr long long kMaxEnumeratedCount = 10000;
/// NLopt evaluations of one local run: at least this many (fewer cannot move 2+ variables).
constexpr long long kMinLocalEvaluations = 10;
constexpr long long kMaxLocalEvaluations = 100000;
/// Pareto points: the issue asks for at least 10; 1000 guards against a typo.
constexpr long long kMinParetoPoints = 2;
constexpr long long kMaxParetoPoints = 1000;

const KeyTable& OptimizeKeys() {
  static const KeyTable keys = {
      {"", {"optimize"}},
      {"optimize",
       {"scenario", "seeds", "law", "cases", "added_observations", "continuous", "discrete",
        "constraints", "pareto", "local"}},
      {"optimize.cases[]", {"id", "weight"}},
      {"optimize.added_observations", {"start_h", "step_h", "count", "body"}},
      {"optimize.continuous[]", {"key", "min", "max"}},
      {"optimize.discrete[]", {"key", "values"}},
      {"optimize.constraints",
       {"perigee_altitude_rms_km", "crossrange_rms_km", "landing_time_rms_s",
        "final_correction_before_entry_h"}},
      {"optimize.pareto", {"perigee_altitude_rms_km_min", "perigee_altitude_rms_km_max", "points"}},
      {"optimize.local", {"max_evaluations", "xtol_h"}},
  };
  return keys;
}

const std::vector<std::pair<std::string, ObservedBody>> kBodyNames = {
    {"earth", ObservedBody::kEarth},
    {"moon", ObservedBody::kMoon},
    {"larger", ObservedBody::kLarger}};
const std::vector<std::string> kLawNames = {"fta", "fls"};

bool IsDiscrete(ScheduleField f) {
  return f == ScheduleField::kBlockCount || f == ScheduleField::kBlockBody;
}

/// A path of `p` relative to the problem file's directory (absolute paths unchanged).
std::string Resolve(const std::string& problem_path, const std::string& p) {
  const std::filesystem::path q(p);
  if (q.is_absolute()) return p;
  return (std::filesystem::path(problem_path).parent_path() / q).lexically_normal().string();
}

/// Number of template entries a key's index ranges over.
int TemplateSize(const ScheduleConfig& s, const ScheduleKey& k) {
  return static_cast<int>(k.field == ScheduleField::kCorrectionTime ? s.corrections.size()
                                                                    : s.observations.size());
}

ScheduleKey ReadKey(const Context& c, const Section& item, const ScheduleConfig& tmpl,
                    bool discrete) {
  const YAML::Node n = Child(c, item, "key", true);
  const std::string path = Join(item.path, "key");
  const std::string text = String(c, n, path, "a schedule key string");
  ScheduleKey k;
  try {
    k = ParseScheduleKey(text);
  } catch (const std::invalid_argument& e) {
    c.Fail(path, n.Mark(), CheckFailureText("a schedule key", text, e.what()));
  }
  if (IsDiscrete(k.field) != discrete) {
    c.Fail(path, n.Mark(),
           fmt::format("expected a {} key ({}), found '{}'", discrete ? "discrete" : "continuous",
                       discrete ? "schedule.observations[I].count or .body"
                                : "schedule.corrections[I].time_h or schedule.observations[I]."
                                  "start_h or .step_h",
                       text));
  }
  const int size = TemplateSize(tmpl, k);
  if (k.index >= size) {
    c.Fail(
        path, n.Mark(),
        fmt::format(
            "expected an index below {} (the {} of the scenario{}), found {}", size,
            k.field == ScheduleField::kCorrectionTime ? "corrections" : "observation blocks",
            k.field == ScheduleField::kCorrectionTime ? "" : " and added_observations", k.index));
  }
  return k;
}

ObservationBlock ReadAddedBlock(const Context& c, const Section& sec) {
  ObservationBlock b;
  ReadNumber(c, sec, "start_h", Positive("h"), true, &b.start_h);
  ReadNumber(c, sec, "step_h", Positive("h"), true, &b.step_h);
  const YAML::Node count = Child(c, sec, "count", true);
  b.count =
      static_cast<int>(Integer(c, count, Join(sec.path, "count"), 1, kMaxEnumeratedCount, ""));
  const YAML::Node body = Child(c, sec, "body", false);
  if (body.IsDefined())
    b.body = Enum(c, body, Join(sec.path, "body"), kBodyNames, "a body, one of");
  return b;
}

OptimizeConfig Validate(const Context& c, const YAML::Node& root, const std::string& path,
                        const std::vector<std::string>& scenario_overrides) {
  const Section top = Root(c, root);
  bool present = false;
  const Section opt = SubSection(c, top, "optimize", true, &present);
  OptimizeConfig p;
  p.source_path = path;

  // The scenario and its template schedule.
  {
    const YAML::Node n = Child(c, opt, "scenario", true);
    const std::string file = String(c, n, "optimize.scenario", "a scenario config path");
    p.scenario_path = Resolve(path, file);
    try {
      p.scenario = LoadScenarioConfig(p.scenario_path, scenario_overrides);
    } catch (const ConfigError& e) {
      c.Fail("optimize.scenario", n.Mark(),
             fmt::format("expected a valid lunar_return config, found {} ({})", Quote(file),
                         e.what()));
    }
  }
  const Section added = SubSection(c, opt, "added_observations", false, &present);
  if (present) {
    const ObservationBlock b = ReadAddedBlock(c, added);
    const auto& obs = p.scenario.schedule.observations;
    const double last =
        obs.empty() ? 0.0 : obs.back().start_h + (obs.back().count - 1) * obs.back().step_h;
    if (!(b.start_h > last)) {
      c.Fail("optimize.added_observations.start_h", added.node["start_h"].Mark(),
             fmt::format("expected a start after the scenario's last observation at {} h, found "
                         "{} h",
                         Short(last), Short(b.start_h)));
    }
    p.scenario.schedule.observations.push_back(b);
    p.has_added_block = true;
  }
  const ScheduleConfig& tmpl = p.scenario.schedule;

  // Seeds (starts): their schedules.
  {
    const YAML::Node n = Child(c, opt, "seeds", false);
    if (n.IsDefined()) {
      const auto items =
          List(c, n, "optimize.seeds", KeyMark(opt.node, "seeds"), "scenario config paths", false);
      for (std::size_t i = 0; i < items.size(); ++i) {
        const std::string ipath = Indexed("optimize.seeds", i);
        const std::string file = String(c, items[i], ipath, "a scenario config path");
        const std::string resolved = Resolve(path, file);
        ScenarioConfig seed;
        try {
          seed = LoadScenarioConfig(resolved, scenario_overrides);
        } catch (const ConfigError& e) {
          c.Fail(ipath, items[i].Mark(),
                 fmt::format("expected a valid lunar_return config, found {} ({})", Quote(file),
                             e.what()));
        }
        const std::size_t nb = seed.schedule.observations.size();
        const std::size_t base_blocks = tmpl.observations.size() - (p.has_added_block ? 1 : 0);
        if (seed.schedule.corrections.size() != tmpl.corrections.size() ||
            !(nb == tmpl.observations.size() || nb == base_blocks)) {
          c.Fail(ipath, items[i].Mark(),
                 fmt::format("expected a schedule of {} corrections and {} observation blocks "
                             "(the template's{}), found {} and {} in {}",
                             tmpl.corrections.size(), tmpl.observations.size(),
                             p.has_added_block ? ", or one block fewer" : "",
                             seed.schedule.corrections.size(), nb, Quote(file)));
        }
        p.seed_paths.push_back(resolved);
        p.seed_schedules.push_back(seed.schedule);
      }
    }
  }

  ReadChoice(c, opt, "law", kLawNames, "a guidance law, one of", false, &p.law);

  // Objective cases.
  {
    const YAML::Node n = Child(c, opt, "cases", true);
    const auto items =
        List(c, n, "optimize.cases", KeyMark(opt.node, "cases"), "cases {id, weight}", true);
    for (std::size_t i = 0; i < items.size(); ++i) {
      const Section item = ListItem(c, items[i], Indexed("optimize.cases", i));
      WeightedCase wc;
      const YAML::Node id = Child(c, item, "id", true);
      const std::string id_path = Join(item.path, "id");
      wc.id = String(c, id, id_path, "a case id string");
      bool found = false;
      std::vector<std::string> ids;
      for (const CaseConfig& cs : p.scenario.cases) {
        found = found || cs.id == wc.id;
        ids.push_back(cs.id);
      }
      if (!found) {
        c.Fail(id_path, id.Mark(),
               fmt::format("expected a case id of the scenario ({}), found {}",
                           JoinNames(ids, ", "), Quote(wc.id)));
      }
      for (const WeightedCase& other : p.cases) {
        if (other.id == wc.id) {
          c.Fail(id_path, id.Mark(),
                 fmt::format("expected each case once, found {} again", Quote(wc.id)));
        }
      }
      ReadNumber(c, item, "weight", Positive(""), false, &wc.weight);
      p.cases.push_back(wc);
    }
  }

  // Variables.
  std::map<std::string, std::string> seen;  // canonical key -> path of its variable
  auto check_unique = [&](const ScheduleKey& k, const std::string& vpath, const YAML::Mark& m) {
    const std::string canon = fmt::format("{}:{}", static_cast<int>(k.field), k.index);
    const auto [it, inserted] = seen.emplace(canon, vpath);
    if (!inserted) {
      c.Fail(vpath, m,
             fmt::format("expected each schedule value in one variable, found {} "
                         "again (first in {})",
                         Quote(k.text), it->second));
    }
  };
  {
    const YAML::Node n = Child(c, opt, "continuous", true);
    const auto items = List(c, n, "optimize.continuous", KeyMark(opt.node, "continuous"),
                            "variables {key, min, max}", true);
    for (std::size_t i = 0; i < items.size(); ++i) {
      const Section item = ListItem(c, items[i], Indexed("optimize.continuous", i));
      ContinuousVariable v;
      v.key = ReadKey(c, item, tmpl, false);
      check_unique(v.key, item.path, item.mark);
      ReadNumber(c, item, "min", Positive("h"), true, &v.min);
      ReadNumber(c, item, "max", Positive("h"), true, &v.max);
      if (!(v.max > v.min)) {
        c.Fail(Join(item.path, "max"), item.node["max"].Mark(),
               fmt::format("expected max > min = {} h, found {} h", Short(v.min), Short(v.max)));
      }
      p.continuous.push_back(v);
    }
  }
  {
    const YAML::Node n = Child(c, opt, "discrete", false);
    std::size_t combos = 1;
    if (n.IsDefined()) {
      const auto items = List(c, n, "optimize.discrete", KeyMark(opt.node, "discrete"),
                              "variables {key, values}", false);
      for (std::size_t i = 0; i < items.size(); ++i) {
        const Section item = ListItem(c, items[i], Indexed("optimize.discrete", i));
        DiscreteVariable v;
        v.key = ReadKey(c, item, tmpl, true);
        check_unique(v.key, item.path, item.mark);
        const YAML::Node vals = Child(c, item, "values", true);
        const std::string vpath = Join(item.path, "values");
        const auto entries =
            List(c, vals, vpath, KeyMark(item.node, "values"),
                 v.key.field == ScheduleField::kBlockCount ? "observation counts (integers >= 0)"
                                                           : "bodies (earth, moon, larger)",
                 true);
        for (std::size_t k = 0; k < entries.size(); ++k) {
          if (v.key.field == ScheduleField::kBlockCount) {
            v.counts.push_back(static_cast<int>(
                Integer(c, entries[k], Indexed(vpath, k), 0, kMaxEnumeratedCount, "")));
          } else {
            v.bodies.push_back(
                Enum(c, entries[k], Indexed(vpath, k), kBodyNames, "a body, one of"));
          }
        }
        combos *= v.size();
        if (combos > kMaxDiscreteCombinations) {
          c.Fail(vpath, vals.Mark(),
                 fmt::format("expected at most {} combinations of the discrete values, found "
                             "more",
                             kMaxDiscreteCombinations));
        }
        p.discrete.push_back(v);
      }
    }
  }

  // Constraints.
  const Section con = SubSection(c, opt, "constraints", false, &present);
  if (present) {
    auto read_opt = [&](const char* key, const char* unit, std::optional<double>* out) {
      double v = 0.0;
      if (Child(c, con, key, false).IsDefined()) {
        ReadNumber(c, con, key, Positive(unit), true, &v);
        *out = v;
      }
    };
    read_opt("perigee_altitude_rms_km", "km", &p.constraints.perigee_altitude_rms_km);
    read_opt("crossrange_rms_km", "km", &p.constraints.crossrange_rms_km);
    read_opt("landing_time_rms_s", "s", &p.constraints.landing_time_rms_s);
    ReadNumber(c, con, "final_correction_before_entry_h",
               Between(0.0, false, p.scenario.reference.tei_to_entry_h, true, "h",
                       "below reference.tei_to_entry_h"),
               false, &p.constraints.final_correction_before_entry_h);
  }

  // Pareto front and local search.
  const Section par = SubSection(c, opt, "pareto", false, &present);
  if (present) {
    ReadNumber(c, par, "perigee_altitude_rms_km_min", Positive("km"), true, &p.pareto.min_km);
    ReadNumber(c, par, "perigee_altitude_rms_km_max", Positive("km"), true, &p.pareto.max_km);
    if (!(p.pareto.max_km > p.pareto.min_km)) {
      c.Fail("optimize.pareto.perigee_altitude_rms_km_max",
             par.node["perigee_altitude_rms_km_max"].Mark(),
             fmt::format("expected a maximum > the minimum {} km, found {} km",
                         Short(p.pareto.min_km), Short(p.pareto.max_km)));
    }
    ReadInteger(c, par, "points", kMinParetoPoints, kMaxParetoPoints, false, &p.pareto.points);
  }
  const Section loc = SubSection(c, opt, "local", false, &present);
  if (present) {
    ReadInteger(c, loc, "max_evaluations", kMinLocalEvaluations, kMaxLocalEvaluations, false,
                &p.local.max_evaluations);
    ReadNumber(c, loc, "xtol_h", Positive("h"), false, &p.local.xtol_h);
  }
  return p;
}

}  // namespace

std::string ObservedBodyName(ObservedBody b) {
  for (const auto& [name, v] : kBodyNames) {
    if (v == b) return name;
  }
  return "?";
}

ScheduleKey ParseScheduleKey(const std::string& text) {
  static const std::regex corr(R"(schedule\.corrections\[(\d{1,6})\]\.time_h)");
  static const std::regex block(
      R"(schedule\.observations\[(\d{1,6})\]\.(start_h|step_h|count|body))");
  std::smatch m;
  ScheduleKey k;
  k.text = text;
  if (std::regex_match(text, m, corr)) {
    k.field = ScheduleField::kCorrectionTime;
    k.index = std::stoi(m[1].str());
    return k;
  }
  if (std::regex_match(text, m, block)) {
    k.index = std::stoi(m[1].str());
    const std::string f = m[2].str();
    k.field = f == "start_h"  ? ScheduleField::kBlockStart
              : f == "step_h" ? ScheduleField::kBlockStep
              : f == "count"  ? ScheduleField::kBlockCount
                              : ScheduleField::kBlockBody;
    return k;
  }
  throw std::invalid_argument(
      "expected schedule.corrections[I].time_h or schedule.observations[I].start_h|step_h|"
      "count|body, found '" +
      text + "'");
}

OptimizeConfig LoadOptimizeConfig(const std::string& path,
                                  const std::vector<std::string>& overrides,
                                  const std::vector<std::string>& scenario_overrides) {
  return LoadConfigText(ReadConfigFile(path), path, overrides, OptimizeKeys(),
                        [&](const Context& c, const YAML::Node& root) {
                          return Validate(c, root, path, scenario_overrides);
                        });
}

}  // namespace lincov
