#include "lincov/scenario/scenario.h"

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

namespace lincov {

std::string_view RunOptionName(RunOption option) {
  switch (option) {
    case RunOption::kSeed:
      return "--seed";
    case RunOption::kCompare:
      return "--compare";
    case RunOption::kOem:
      return "--oem";
  }
  return "?";
}

void RequireSupportedOptions(const Scenario& scenario, const RunRequest& request) {
  const auto refuse = [&](RunOption option) {
    if (scenario.Supports(option)) return;
    throw BadRequest(fmt::format("{}: the {} scenario ({}) does not take {}", request.config.path,
                                 scenario.Kind(), scenario.Description(), RunOptionName(option)));
  };
  if (request.seed) refuse(RunOption::kSeed);
  if (!request.compare.empty()) refuse(RunOption::kCompare);
  if (!request.oem.path.empty()) refuse(RunOption::kOem);
}

std::string ScenarioKindOf(const ConfigInput& input) {
  try {
    const YAML::Node root = input.text ? YAML::Load(*input.text) : YAML::LoadFile(input.path);
    if (root.IsMap() && root["scenario"] && root["scenario"].IsScalar()) {
      return root["scenario"].as<std::string>();
    }
  } catch (const YAML::Exception&) {
  }
  return "lunar_return";
}

}  // namespace lincov
