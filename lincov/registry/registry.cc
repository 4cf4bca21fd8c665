#include "lincov/registry/registry.h"

#include <fmt/format.h>

#include <string>

#include "lincov/circumlunar/circumlunar_kind.h"
#include "lincov/config/config_error.h"
#include "lincov/lunar_return/lunar_return_kind.h"
#include "lincov/mars_approach/mars_approach_kind.h"

namespace lincov {

const std::vector<const Scenario*>& AllScenarios() {
  static const std::vector<const Scenario*> kAll = {&LunarReturnKind(), &CircumlunarKind(),
                                                    &MarsApproachKind()};
  return kAll;
}

const Scenario& FindScenario(std::string_view kind, const std::string& config_path) {
  std::string known;
  for (const Scenario* s : AllScenarios()) {
    if (s->Kind() == kind) return *s;
    known += (known.empty() ? "" : ", ") + std::string(s->Kind());
  }
  throw ConfigError(
      config_path, "scenario",
      fmt::format("expected one of {}, found '{}'", known, OneLine(std::string(kind))));
}

}  // namespace lincov
